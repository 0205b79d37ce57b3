% Sequential STRIPS planning, multi-shot: one action per step, horizon grown
% by the caller one step at a time, so the first plan found is a shortest one.
%
% Input (from midca/logic/pl/ground.pl, actions and atoms numbered by the caller):
%   action(A).  pre(A,F).  pre_not(A,F).  del(A,F).  add(A,F).
%   init(F).  goal(F).  goal_not(F).
% Output:
%   occurs(A,T): action A is the T-th step of the plan.

% --- base: the initial state ------------------------------------------------
#program base.
holds(F,0) :- init(F).

% --- step(t): guess one action, check its preconditions, apply its effects -
#program step(t).
1 { occurs(A,t) : action(A) } 1.

:- occurs(A,t), pre(A,F), not holds(F,t-1).
:- occurs(A,t), pre_not(A,F), holds(F,t-1).

holds(F,t) :- occurs(A,t), add(A,F).
holds(F,t) :- holds(F,t-1), not deleted(F,t).
deleted(F,t) :- occurs(A,t), del(A,F), not add(A,F).

% --- check(t): the goal holds after step t (only while query(t) is true) ----
#program check(t).
#external query(t).
:- query(t), goal(F), not holds(F,t).
:- query(t), goal_not(F), holds(F,t).

% --- display -----------------------------------------------------------------
#show occurs/2.

% Planning with a domain's ground operators, multi-shot.
%
% The caller (planners/asp.py) grounds step(t) and check(t) for t = 1, 2, ...
% and asks for the goal at the last step with the external query(t), so the
% first plan found has the fewest steps; with costs, it goes on with higher
% horizons while a plan of that many steps could still be cheaper.
%
% A step is one action, or two done one after the other: an action that
% takes the hand (phase 1, opens/1) and the action that gives it back
% (phase 2), when planners/asp_analysis.py finds that every action goes
% through one such hand.  Without a hand every action is of phase 1.

% --- input --------------------------------------------------------------------
% From planners/asp.py, atoms and actions numbered:
%   action(A)          a ground action, with
%   pre(A,F)           F must hold before A,   pre_not(A,F)   F must not,
%   del(A,F)           A deletes F,             add(A,F)       A adds F
%                      (an add wins over a delete of the same atom);
%   cost(A,C)          what A costs (an integer);
%   phase(A,P)         A is done in phase P (1 or 2) of a step;
%   opens(A)           A, of phase 1, takes the hand: phase 2 of its step
%                      must give it back, unless the plan ends there;
%   unfinished_end     the plan may end with the hand taken;
%   init(F)            F holds initially;  goal(F), goal_not(F): the goal;
%   group(G), member(G,F)  at most one atom of G holds in any state;
%   optimize           steps may cost differently: minimize the plan's cost.

#program base.
holds(F,0) :- init(F).

% the atoms that some phase-2 action tests, in the state between the phases
tested(F) :- phase(A,2), pre(A,F).
tested(F) :- phase(A,2), pre_not(A,F).

% --- guess: at most one action of each phase, at least one action a step ------
#program step(t).
{ occurs(A,t) : phase(A,1) } 1.
{ occurs(A,t) : phase(A,2) } 1.
busy(t) :- occurs(A,t).
:- not busy(t).

% --- check: the phases go together ---------------------------------------------
opened(t) :- occurs(A,t), opens(A).
closed(t) :- occurs(A,t), phase(A,2).
% phase 2 follows an action that took the hand, or starts the plan (the hand
% may be taken initially)
:- closed(t), not opened(t), t > 1.
% the hand is taken at the end of a step only at the end of the plan, where
% the goal allows it (query(t) is declared in check(t), grounded with step(t))
:- opened(t), not closed(t), not query(t).
:- opened(t), not closed(t), not unfinished_end.

% --- check: preconditions, phase 1 in the state before the step ----------------
:- occurs(A,t), phase(A,1), pre(A,F), not holds(F,t-1).
:- occurs(A,t), phase(A,1), pre_not(A,F), holds(F,t-1).

% --- check: preconditions, phase 2 in the state between the phases -------------
lost(F,t,1) :- occurs(A,t), phase(A,1), del(A,F), not add(A,F).
between(F,t) :- occurs(A,t), phase(A,1), add(A,F), tested(F).
between(F,t) :- holds(F,t-1), not lost(F,t,1), tested(F).
:- occurs(A,t), phase(A,2), pre(A,F), not between(F,t).
:- occurs(A,t), phase(A,2), pre_not(A,F), between(F,t).

% --- effects and inertia ---------------------------------------------------------
lost(F,t,2) :- occurs(A,t), phase(A,2), del(A,F), not add(A,F).
holds(F,t) :- occurs(A,t), phase(A,2), add(A,F).
holds(F,t) :- occurs(A,t), phase(A,1), add(A,F), not lost(F,t,2).
holds(F,t) :- holds(F,t-1), not lost(F,t,1), not lost(F,t,2).

% --- redundant: what holds in every reachable state ----------------------------
:- group(G), #count{ F : member(G,F), holds(F,t) } > 1.

% --- optimize: the plan's cost ---------------------------------------------------
#minimize{ C,A,t : occurs(A,t), cost(A,C), optimize }.

% --- check(t): the goal holds after step t, while query(t) is true ---------------
#program check(t).
#external query(t).
:- query(t), goal(F), not holds(F,t).
:- query(t), goal_not(F), holds(F,t).

% --- length(t,n): a plan of t steps has at most n actions (grounded only where
% t two-phase steps could hold more) ----------------------------------------------
#program length(t,n).
:- query(t), #count{ A,S : occurs(A,S) } > n.

% --- bound(t,b): a plan of t steps must cost less than b, the best so far --------
#program bound(t,b).
:- query(t), #sum{ C,A,S : occurs(A,S), cost(A,C) } >= b.

% --- output ------------------------------------------------------------------------
#show occurs/2.

% Planning with a domain's ground operators, multi-shot.
%
% The caller (planners/asp.py) grounds step(t) and check(t) for t = 1, 2, ...
% and asks for the goal after the last step with the external query(t), so
% the first plan found has the fewest steps (it skips, grounding their steps
% alone, the horizons too short for any plan: query(t) of a step whose check(t)
% is never grounded is false); where steps may cost differently,
% it optimizes each horizon's plans and goes on to higher horizons while a plan
% of that many steps could still cost less than the best so far (bound(t,b)).
%
% A step is one action, or two done one after the other: an action that
% takes a resource (phase 1, of a class that opens/1) and the action that
% gives it back (phase 2), where planners/asp_analysis.py finds that every
% action goes through one such resource.  Without one every action is of phase 1 and a
% step is one action.
%
% The actions that take or give back the resource through the same token form
% a class, done in a step when one of them is; what all of a class's actions
% need and change is said once, of the class, and not again of each of them
% (what taking the resource through a token needs and does whatever else
% the action does), which leaves fewer rules to ground a step.

% ------------------------------------------------------------------------------
% Input (facts from planners/asp.py; atoms, actions and classes are numbers)
%
%   action(A,E)            a ground action, which may be done from step E on
%                          (none is given that never may)
%   class(C), in(A,C)      a class of actions, action A is one of it
%   pre(X,F), pre_not(X,F) F must hold (must not hold) before action or class X
%   del(X,F), add(X,F)     X deletes F (and does not add it), X adds F
%   cost(A,C)              what A costs, an integer (only where optimize)
%   phase(X,P)             action or class X is done in phase P, 1 or 2, of a step
%   opens(C)               class C (phase 1) takes the resource: phase 2 of its step
%                          gives it back, unless the plan ends there
%   unfinished_end         the goal allows the plan to end with it taken
%   init(F)                F holds initially
%   goal(F), goal_not(F)   F must hold (must not hold) at the end
%   group(G), member(G,F)  at most one atom of G holds in any reachable state
%   mutex(F,G)             F and G never hold together (a pair no group says)
%   optimize               steps may cost differently: minimize the cost
% ------------------------------------------------------------------------------

#program base.

#show.

% Define: the initial state, and the atoms that phase 2 tests
holds(F,0) :- init(F).
tested(F) :- phase(A,2), pre(A,F).
tested(F) :- phase(A,2), pre_not(A,F).
% an action of no class is a step of its own
alone(A) :- action(A,_), phase(A,1), not classed(A).
classed(A) :- in(A,_).

#program step(t).

% ------------------------------------------------------------------------------
% Output: occurs(A,t), action A in step t (a class is not shown)
% ------------------------------------------------------------------------------
#show occurs(A,t) : does(A,t), action(A,_).

% ------------------------------------------------------------------------------
% Guess: at most one action of each phase, at least one action a step
% ------------------------------------------------------------------------------
{ does(A,t) : action(A,E), E <= t, phase(A,1) } 1.
{ does(A,t) : action(A,E), E <= t, phase(A,2) } 1.
does(C,t) :- does(A,t), in(A,C).
busy(t) :- does(A,t), alone(A).
busy(t) :- opened(t).
busy(t) :- closed(t).
:- not busy(t).

% ------------------------------------------------------------------------------
% Check: the phases go together
% ------------------------------------------------------------------------------
opened(t) :- does(C,t), opens(C).
closed(t) :- does(C,t), class(C), phase(C,2).
% phase 2 follows an action that took the resource, or is the first step
% (the resource may be taken initially)
:- closed(t), not opened(t), t > 1.
% the resource stays taken after a step only at the end of the plan, and
% only if the goal allows it (query(t) is declared in check(t), grounded with step(t))
:- opened(t), not closed(t), not query(t).
:- opened(t), not closed(t), not unfinished_end.

% ------------------------------------------------------------------------------
% Check: preconditions (an action's own and its class's); of phase 1 in the
% state before the step, of phase 2 in the state between the phases
% ------------------------------------------------------------------------------
:- does(A,t), phase(A,1), pre(A,F), not holds(F,t-1).
:- does(A,t), phase(A,1), pre_not(A,F), holds(F,t-1).

lost(F,t,1) :- does(A,t), phase(A,1), del(A,F).
between(F,t) :- does(A,t), phase(A,1), add(A,F), tested(F).
between(F,t) :- holds(F,t-1), not lost(F,t,1), tested(F).
:- does(A,t), phase(A,2), pre(A,F), not between(F,t).
:- does(A,t), phase(A,2), pre_not(A,F), between(F,t).

% ------------------------------------------------------------------------------
% Define: effects (phase 2 after phase 1) and inertia
% ------------------------------------------------------------------------------
lost(F,t,2) :- does(A,t), phase(A,2), del(A,F).
holds(F,t) :- does(A,t), phase(A,2), add(A,F).
holds(F,t) :- does(A,t), phase(A,1), add(A,F), not lost(F,t,2).
holds(F,t) :- holds(F,t-1), not lost(F,t,1), not lost(F,t,2).

% ------------------------------------------------------------------------------
% Check (redundant): the invariants found from the operators; they prune no
% plan and spare the solver finding them again at every step
% ------------------------------------------------------------------------------
:- group(G), #count{ F : member(G,F), holds(F,t) } > 1.
:- mutex(F,G), holds(F,t), holds(G,t).

% ------------------------------------------------------------------------------
% Optimize: the plan's cost, where steps may cost differently
% ------------------------------------------------------------------------------
#minimize{ C,A,t : does(A,t), cost(A,C), optimize }.

#program check(t).

% ------------------------------------------------------------------------------
% Check: the goal holds after step t, while query(t) is true
% ------------------------------------------------------------------------------
#external query(t).
:- query(t), goal(F), not holds(F,t).
:- query(t), goal_not(F), holds(F,t).

#program length(t,n).

% ------------------------------------------------------------------------------
% Check: a plan of t steps has at most n actions (grounded only where t
% two-phase steps could hold more)
% ------------------------------------------------------------------------------
:- query(t), #count{ A,S : does(A,S), action(A,_) } > n.

#program bound(t,b).

% ------------------------------------------------------------------------------
% Check: a plan of t steps costs less than b, the best plan so far
% ------------------------------------------------------------------------------
:- query(t), #sum{ C,A,S : does(A,S), cost(A,C) } >= b.

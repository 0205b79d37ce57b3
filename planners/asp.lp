% Planning with a domain's ground operators, multi-shot.
%
% The caller (planners/asp.py) grounds step(t) and check(t) for t = 1, 2, ...
% and asks for the goal after the last step with the external query(t), so
% the first plan found has the fewest steps; where steps may cost differently,
% it optimizes each horizon's plans and goes on to higher horizons while a plan
% of that many steps could still cost less than the best so far (bound(t,b)).
%
% A step is one action, or two done one after the other: an action that
% takes a resource (phase 1, opens/1) and the action that gives it back
% (phase 2), where planners/asp_analysis.py finds that every action goes
% through one such resource.  Without one every action is of phase 1 and a
% step is one action.

% ------------------------------------------------------------------------------
% Input (facts from planners/asp.py; atoms and actions are numbers)
%
%   action(A)              a ground action
%   pre(A,F), pre_not(A,F) F must hold (must not hold) before A
%   del(A,F), add(A,F)     A deletes F (and does not add it), A adds F
%   cost(A,C)              what A costs, an integer
%   phase(A,P)             A is done in phase P, 1 or 2, of a step
%   opens(A)               A (phase 1) takes the resource: phase 2 of its step
%                          gives it back, unless the plan ends there
%   unfinished_end         the goal allows the plan to end with it taken
%   init(F)                F holds initially
%   goal(F), goal_not(F)   F must hold (must not hold) at the end
%   group(G), member(G,F)  at most one atom of G holds in any reachable state
%   optimize               steps may cost differently: minimize the cost
% ------------------------------------------------------------------------------

#program base.

% Define: the initial state, and the atoms that phase-2 actions test
holds(F,0) :- init(F).
tested(F) :- phase(A,2), pre(A,F).
tested(F) :- phase(A,2), pre_not(A,F).

#program step(t).

% ------------------------------------------------------------------------------
% Guess: at most one action of each phase, at least one action a step
% ------------------------------------------------------------------------------
{ occurs(A,t) : phase(A,1) } 1.
{ occurs(A,t) : phase(A,2) } 1.
busy(t) :- occurs(A,t).
:- not busy(t).

% ------------------------------------------------------------------------------
% Check: the phases go together
% ------------------------------------------------------------------------------
opened(t) :- occurs(A,t), opens(A).
closed(t) :- occurs(A,t), phase(A,2).
% phase 2 follows an action that took the resource, or is the first step
% (the resource may be taken initially)
:- closed(t), not opened(t), t > 1.
% the resource stays taken after a step only at the end of the plan, and
% only if the goal allows it (query(t) is declared in check(t), grounded with step(t))
:- opened(t), not closed(t), not query(t).
:- opened(t), not closed(t), not unfinished_end.

% ------------------------------------------------------------------------------
% Check: preconditions; of phase 1 in the state before the step, of phase 2
% in the state between the phases
% ------------------------------------------------------------------------------
:- occurs(A,t), phase(A,1), pre(A,F), not holds(F,t-1).
:- occurs(A,t), phase(A,1), pre_not(A,F), holds(F,t-1).

lost(F,t,1) :- occurs(A,t), phase(A,1), del(A,F).
between(F,t) :- occurs(A,t), phase(A,1), add(A,F), tested(F).
between(F,t) :- holds(F,t-1), not lost(F,t,1), tested(F).
:- occurs(A,t), phase(A,2), pre(A,F), not between(F,t).
:- occurs(A,t), phase(A,2), pre_not(A,F), between(F,t).

% ------------------------------------------------------------------------------
% Define: effects (phase 2 after phase 1) and inertia
% ------------------------------------------------------------------------------
lost(F,t,2) :- occurs(A,t), phase(A,2), del(A,F).
holds(F,t) :- occurs(A,t), phase(A,2), add(A,F).
holds(F,t) :- occurs(A,t), phase(A,1), add(A,F), not lost(F,t,2).
holds(F,t) :- holds(F,t-1), not lost(F,t,1), not lost(F,t,2).

% ------------------------------------------------------------------------------
% Check (redundant): the invariants found from the operators; they prune no
% plan and spare the solver finding them again at every step
% ------------------------------------------------------------------------------
:- group(G), #count{ F : member(G,F), holds(F,t) } > 1.

% ------------------------------------------------------------------------------
% Optimize: the plan's cost, where steps may cost differently
% ------------------------------------------------------------------------------
#minimize{ C,A,t : occurs(A,t), cost(A,C), optimize }.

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
:- query(t), #count{ A,S : occurs(A,S) } > n.

#program bound(t,b).

% ------------------------------------------------------------------------------
% Check: a plan of t steps costs less than b, the best plan so far
% ------------------------------------------------------------------------------
:- query(t), #sum{ C,A,S : occurs(A,S), cost(A,C) } >= b.

% ------------------------------------------------------------------------------
% Output: occurs(A,T), action A in step T
% ------------------------------------------------------------------------------
#show occurs/2.

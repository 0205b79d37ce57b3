% Explanation patterns of the meta level (MIDCA 1.3, Table 1, right column).
%
% Input: the type facts of the trace (planner/1); the engine's known/1, obs/1.
% Output: abducible/2, cause/2, if/2, requires/2, symptom/2 and counter/3.
%
% Expected a plan, observed none: an impasse, explained by the planner's
% flawed behaviour; by its slowness when it ran out of time.  A discrepancy
% that stayed unexplained is explained by missing knowledge.

% --- symptoms: names for what was observed -------------------------------------
symptom(impasse, neg(plan_found)).
symptom(unexplained, neg(discrepancy_explained)).

% --- abducibles -------------------------------------------------------------------
abducible(flawed_behavior(P), 2) :- planner(P).
requires(flawed_behavior(P), in_use(P)) :- planner(P).
abducible(too_slow(P), 1) :- planner(P).
requires(too_slow(P), timed_out(P)) :- planner(P).
abducible(missing_knowledge, 1).

% --- causal rules -------------------------------------------------------------------
cause(impasse(P), neg(plan_found)) :- planner(P).
if(impasse(P), flawed_behavior(P)) :- planner(P).

cause(time_out(P), neg(plan_found)) :- planner(P).
if(time_out(P), too_slow(P)) :- planner(P).

cause(knowledge_gap, neg(discrepancy_explained)).
if(knowledge_gap, missing_knowledge).

% --- goals ---------------------------------------------------------------------------
counter(neg(flawed_behavior(P)), flawed_behavior(P), 5) :- planner(P).   % replace the planner
counter(neg(too_slow(P)), too_slow(P), 5) :- planner(P).                 % a faster one, or more time
counter(neg(missing_knowledge), missing_knowledge, 4).                    % learn the missing cause

% --- a goal pursued too long without progress -----------------------------------------
symptom(stalled, neg(progress)).
abducible(unattainable, 2).
cause(stuck, neg(progress)).
if(stuck, unattainable).
counter(neg(unattainable), unattainable, 3).                              % give the goal up

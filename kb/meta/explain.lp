% Explanation patterns of the meta level (MIDCA 1.3, Table 1, right column).
%
% Input: the trace facts of the meta state (planner/1, in_use/1, timed_out/1,
% alternative_planner or no_planner_left: whether a planner other than the
% one in use has yet to fail on the current goal); the engine's before/2 and
% obs/2 (explain/abduce.lp).  The object level has no events the meta level
% sees: what causes what is said by causal rules.
% Output: abducible/2, requires/2, cause/2, if/2, symptom/2 and counter/3.
%
% Expected a plan, observed none: an impasse, explained by the planner's
% flawed behaviour while another planner has not failed on the same goal; by
% the goal's being out of reach once every planner has; by its slowness when
% it ran out of time.  A goal pursued too long without progress is out of
% reach.  A discrepancy that stayed unexplained is explained by missing
% knowledge.

% --- symptoms: names for what was observed ---------------------------------------
symptom(impasse, neg(plan_found)).
symptom(unexplained, neg(discrepancy_explained)).
symptom(stalled, neg(progress)).

% --- abducibles: hidden causes ------------------------------------------------------
abducible(flawed_behavior(P), 2) :- planner(P).
requires(flawed_behavior(P), in_use(P)) :- planner(P).
requires(flawed_behavior(P), alternative_planner) :- planner(P).
abducible(too_slow(P), 1) :- planner(P).
requires(too_slow(P), timed_out(P)) :- planner(P).
abducible(unattainable, 2).
abducible(missing_knowledge, 1).

% --- causal rules: cause(Rule, Effect) and one if(Rule, Antecedent) each --------------
cause(impasse(P), neg(plan_found)) :- planner(P).
if(impasse(P), flawed_behavior(P)) :- planner(P).

cause(time_out(P), neg(plan_found)) :- planner(P).
if(time_out(P), too_slow(P)) :- planner(P).

cause(dead_end, neg(plan_found)).
if(dead_end, unattainable).
if(dead_end, no_planner_left).

cause(stuck, neg(progress)).
if(stuck, unattainable).

cause(knowledge_gap, neg(discrepancy_explained)).
if(knowledge_gap, missing_knowledge).

% --- goals: counter(Goal, Literal, Priority) ------------------------------------------
counter(neg(flawed_behavior(P)), flawed_behavior(P), 5) :- planner(P).   % replace the planner
counter(neg(too_slow(P)), too_slow(P), 5) :- planner(P).                 % a faster one, or more time
counter(neg(missing_knowledge), missing_knowledge, 4).                    % set the observation aside
counter(neg(unattainable), unattainable, 3).                              % give the goal up

/** <module> The meta level's view of the object level

The state of the meta level is made of trace facts about the object level's
last phases (which planner is in use, whether Plan returned a plan, whether
it ran out of time, whether a discrepancy was explained), and the
hypotheses its explanations may assume about the object level's components.
Its operators change the object level (the Control phase carries them out,
one method of midca.cycle.meta.control.ObjectControl per operator).  Its
parameters are the meta level's limits; `midca run --set NAME=VALUE` sets them.
*/

% --- types and predicates -----------------------------------------------
type(planner).

predicate(in_use(planner)).            % the planner the Plan phase ran
predicate(plan_found).                 % the last Plan phase returned a plan
predicate(timed_out(planner)).         % ... or hit its time limit
predicate(discrepancy_explained).      % the last discrepancy was explained
predicate(flawed_behavior(planner)).   % a planner that fails where it should not
predicate(too_slow(planner)).          % a planner too slow for the problems it gets
predicate(missing_knowledge).          % the domain's patterns lack a cause
predicate(progress).                   % the current goal comes nearer
predicate(unattainable).               % the current goal cannot be achieved
predicate(weaker_known).               % the object domain knows a weaker goal for it
predicate(alternative_planner).        % a planner not in use has yet to fail on the current goal
predicate(no_planner_left).            % ... or every planner has

% --- parameters: the meta level's limits ------------------------------------
parameter(patience, positive_integer, 25,
          "cycles the current goal may go without progress (its plan advancing as predicted) before the meta level calls it stalled").
parameter(history, positive_integer, 10,
          "episodes of surprise the object level keeps, and explains together").

% --- operators ------------------------------------------------------------
operator(replace(Old, New),             % put another planner in the Plan phase
         [in_use(Old), planner(New), New \== Old],
         [in_use(Old), flawed_behavior(Old), too_slow(Old)],
         [in_use(New)]).

operator(transform_goal,                % replace the current goal by a weaker one
         [unattainable, weaker_known],
         [unattainable, weaker_known],
         []).
operator(drop_goal,                     % give up the object level's current goal
         [unattainable],
         [unattainable],
         []).
operator(set_aside,                     % record what the patterns cannot explain, and
         [missing_knowledge],           % explain the rest without it
         [missing_knowledge],
         []).

% --- methods ----------------------------------------------------------------
method(achieve(Goal), repair,
       [member(not(flawed_behavior(P)), Goal), flawed_behavior(P), in_use(P), planner(Q), Q \== P],
       [replace(P, Q), achieve(Goal)]).
method(achieve(Goal), repair,
       [member(not(too_slow(P)), Goal), too_slow(P), in_use(P), planner(Q), Q \== P],
       [replace(P, Q), achieve(Goal)]).
method(achieve(Goal), repair,
       [member(not(unattainable), Goal), unattainable, weaker_known],
       [transform_goal, achieve(Goal)]).
method(achieve(Goal), repair,
       [member(not(unattainable), Goal), unattainable],
       [drop_goal, achieve(Goal)]).
method(achieve(Goal), repair,
       [member(not(missing_knowledge), Goal), missing_knowledge],
       [set_aside, achieve(Goal)]).
method(achieve(Goal), repair,
       [\+ ( member(G, Goal), \+ G )],
       []).

% The trace of a Plan phase whose planner, the HTN planner, returned no plan;
% the ASP planner has not yet tried the goal.
init([planner(htn), planner(asp), in_use(htn), alternative_planner]).

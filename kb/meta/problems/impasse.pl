% The trace of a Plan phase whose planner, the HTN planner, returned no plan.
init([planner(htn), planner(asp), in_use(htn)]).

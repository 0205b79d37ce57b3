"""The HTN planner's Python side: hand the state, goal and tasks to planners/htn.pl."""
from __future__ import annotations

from typing import Iterable

from midca.logic import prolog
from midca.logic.domain import Domain
from midca.planners import Impasse, Limits, Plan, Tasks


def plan(domain: Domain, state: Iterable[str], goal_or_tasks, limits: Limits) -> Plan | Impasse:
    """Decompose `Tasks`, or the task achieve(Goal) for a goal, in `state`."""
    tasks = isinstance(goal_or_tasks, Tasks)
    goal = () if tasks else tuple(goal_or_tasks)
    domain.set_state(state, goal)
    query = ("htn_plan(M, Ts, [max_nodes(N), max_seconds(S)], R)" if tasks else
             "maplist(term_string, _G, Gs), htn_plan(M, [achieve(_G)], [max_nodes(N), max_seconds(S)], R)")
    r = prolog.once(query, M=domain.module, Ts=list(goal_or_tasks), Gs=list(goal),
                    N=limits.max_nodes, S=limits.max_seconds)["R"]
    stats = {"nodes": r["nodes"]}
    if r["status"] == "plan":
        return Plan(tuple(r["actions"]), r["cost"], stats=stats)
    return Impasse(r["reason"], stats=stats, timed_out=r.get("timed_out") == "true")

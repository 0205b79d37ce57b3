"""The HTN planner's Python side: hand the state, goal and tasks to planners/htn.pl."""
from __future__ import annotations

import time
from typing import Iterable

from midca import limits as guard
from midca.logic import prolog
from midca.logic.domain import Domain
from midca.planners import Impasse, Limits, Plan, Tasks


def plan(domain: Domain, state: Iterable[str], goal_or_tasks, limits: Limits,
         decomposition: bool = False, follow: Iterable[str] | None = None,
         tree: dict | None = None, deadline: float | None = None) -> Plan | Impasse:
    """Decompose `Tasks` (and reach their goal, if they have one), or the task achieve(Goal)
    for a goal, in `state`.  With `decomposition`, the plan's `decomposition` is a dict with
    `roots` (the ids of the tasks) and `steps` (in the order they were done, an action
    `{id, action}` or a method application `{id, task, method, children}`).  With `follow`,
    only a decomposition whose actions are exactly those is a plan; with `tree` too (a
    decomposition as `decomposition` gives it), only that decomposition.  `deadline` (a
    time.monotonic() value; default: `limits.max_seconds` from now) ends the whole call,
    reading the state included."""
    if deadline is None:
        deadline = time.monotonic() + limits.max_seconds
    tasks = isinstance(goal_or_tasks, Tasks)
    goal = goal_or_tasks.goal if tasks else tuple(goal_or_tasks)
    try:
        with guard.prolog_time_limit(deadline - time.monotonic(), limits.max_seconds, domain.module):
            domain.set_state(state, goal)
    except (prolog.QueryError, guard.LimitReached) as e:
        why = guard.limit_message(e)
        if why is None:
            raise
        return Impasse(f"search limit reached: {why}, while reading the state", stats={"nodes": 0},
                       timed_out=True)
    left = deadline - time.monotonic()
    if left <= 0:
        return Impasse(f"search limit reached: wall time ({limits.max_seconds:g} s), while reading "
                       "the state", stats={"nodes": 0}, timed_out=True)
    # keep_state(false): the module keeps the state just set (and its text, so that checking
    # the plan from the same state does not read it again)
    options = [f"max_nodes({int(limits.max_nodes)})", f"max_seconds({left!r})",
               f"limit_seconds({float(limits.max_seconds)!r})",
               f"max_stack({int(limits.max_stack_gb * 2**30)})", "keep_state(false)"]
    if decomposition:
        options.append("decomposition(true)")
    given = ("none", []) if tree is None else (
        tree["roots"], [[s["id"], "a", s["action"]] if "action" in s else
                        [s["id"], "m", s["task"], s["method"], s["children"]] for s in tree["steps"]])
    query = ("maplist(term_string, _Os, Os), "
             + ("htn_plan(M, Ts, [goal(Gs), follow(F), tree(Rs, Ss)|_Os], R)" if tasks else
                "maplist(term_string, _G, Gs), htn_plan(M, [achieve(_G)], [follow(F)|_Os], R)"))
    r = prolog.once(query, M=domain.module, Ts=list(goal_or_tasks), Gs=list(goal), Os=options,
                    F="free" if follow is None else list(follow), Rs=given[0], Ss=given[1])["R"]
    stats = {"nodes": r["nodes"]}
    if r["status"] == "plan":
        done = {"roots": list(r["roots"]), "steps": [dict(s) for s in r["steps"]]} if decomposition else None
        actions = r["actions"].split("\n")[:-1]     # one line an action (htn.pl's plan_result/5)
        return Plan(tuple(actions), r["cost"], stats=stats, decomposition=done)
    return Impasse(r["reason"], stats=stats, timed_out=r.get("timed_out") == "true")

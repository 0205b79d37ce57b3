"""Plan (φ): keep the plan while it still achieves the current goal, else plan anew."""
from __future__ import annotations

from midca.cycle.phase import Phase


class Plan(Phase):
    """φ(s, g', π_g) -> π_g': the stored plan if γ says it still reaches g' from s, else a new
    plan from the planner in use (which the meta level may replace).  Each action is then
    operationalised into the world's skills (a robot's; none for the built-in world)."""
    name = "plan"
    reads = ("current", "state", "plan", "plan_for", "planner", "acting", "performed")
    writes = ("plan", "plan_for", "last_plan", "skills", "performed")
    after = ("intend",)
    shown = ("current", "plan", "planner")

    def run(self, mem, ctx):
        from midca.cycle.goals import split
        from midca.planners import Impasse, Limits, Tasks, plan, validate
        goal = mem.get("current")
        if goal is None:
            mem.set("last_plan", "none")
            return {"goal": None}
        tasks, literals = split(goal)
        if tasks and goal in (mem.get("performed") or ()):
            mem.set("last_plan", "none")             # done: Evaluate credits it
            return {"goal": list(goal), "performed": True}
        state, stored = mem.get("state"), mem.get("plan") or []
        planner = mem.get("planner") or "htn"
        # While an action is under way its state is halfway, which no plan starts from: the
        # plan stands as long as its goal does.
        under_way = mem.get("acting") is not None and stored and stored[0] == mem.get("acting")
        if mem.get("plan_for") == goal and stored and (
                under_way or validate(ctx.domain, state, stored, literals).ok):
            mem.set("last_plan", "kept")
            return {"goal": list(goal), "kept": len(stored), "planner": planner}
        target = Tasks(tasks, goal=literals) if tasks else goal
        limits = ctx.planner_limits or Limits(max_seconds=10)
        use = "htn" if tasks else planner                          # only HTN decomposes tasks
        result = ctx.domain.recall(
            ("plan", use, frozenset(state), bool(tasks), tuple(target), literals, limits),
            lambda: plan(ctx.domain, state, target, limits, planner=use),
            keep=lambda r: not (isinstance(r, Impasse) and r.timed_out))
        if isinstance(result, Impasse):
            mem.set("plan", [])
            mem.set("skills", [])
            mem.set("plan_for", None)
            mem.set("last_plan", "timeout" if result.timed_out else "impasse")
            return {"goal": list(goal), "impasse": result.reason, "planner": planner,
                    "timed_out": result.timed_out}
        mem.set("plan", list(result.actions))
        mem.set("plan_for", goal)
        mem.set("last_plan", "plan")
        if tasks and not result.actions:                # nothing to do: done already
            mem.set("performed", (mem.get("performed") or ()) + (goal,))
        out = {"goal": list(goal), "plan": list(result.actions), "planner": planner}
        skills = [ctx.world.operationalise(a) for a in result.actions]
        mem.set("skills", skills)
        if any(skills):
            out["skills"] = skills
        return out

"""Plan (meta): a plan of the meta domain's operators for the meta goal."""
from __future__ import annotations

from midca.cycle.meta import STATE_KEYS, meta_state
from midca.cycle.phase import Phase


class Plan(Phase):
    """Plan for the current meta goal unless a meta plan is under way; a meta goal that has
    no plan is dropped."""
    name = "plan"
    reads = STATE_KEYS + ("meta_current", "meta_plan", "meta_goals")
    writes = ("meta_plan", "meta_goals")

    def run(self, mem, ctx):
        from midca.planners import plan
        goal = mem.get("meta_current")
        if goal is None or mem.get("meta_plan"):
            return None
        result = plan(ctx.domain, meta_state(mem, ctx), goal)
        if not result.ok:
            mem.get("meta_goals").drop(goal, ctx.cycle, f"no meta plan: {result.reason}")
            return {"goal": list(goal), "impasse": result.reason}
        mem.set("meta_plan", list(result.actions))
        return {"goal": list(goal), "plan": list(result.actions)}

"""Evaluate (meta): a meta goal is achieved once the object level no longer shows the fault."""
from __future__ import annotations

from midca.cycle.meta import STATE_KEYS, meta_state
from midca.cycle.phase import Phase


class Evaluate(Phase):
    """Mark the meta goals that hold in the meta state as achieved."""
    name = "evaluate"
    reads = STATE_KEYS + ("meta_goals",)
    writes = ("meta_goals",)

    def run(self, mem, ctx):
        state, graph = meta_state(mem, ctx), mem.get("meta_goals")
        achieved = [e.goal for e in graph.pending() if not ctx.domain.unmet(state, e.goal)]
        for goal in achieved:
            graph.achieve(goal, ctx.cycle, "the object level no longer shows the fault")
        return {"achieved": [list(g) for g in achieved]} if achieved else None

"""Intend: commit to the most urgent pending goal."""
from __future__ import annotations

from midca.cycle.phase import Phase


class Intend(Phase):
    """Select the goal of highest priority (the oldest among equals) as the current one."""
    name = "intend"
    reads = ("goals", "current")
    writes = ("goals", "current")
    after = ("evaluate",)

    def run(self, mem, ctx):
        entry = mem.get("goals").select(ctx.cycle)
        mem.set("current", entry.goal if entry else None)
        return {"selected": list(entry.goal) if entry else None,
                "priority": entry.priority if entry else None}

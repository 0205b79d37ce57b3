"""Intend (meta): commit to the most urgent meta goal."""
from __future__ import annotations

from midca.cycle.phase import Phase


class Intend(Phase):
    """Select the meta goal of highest priority, if there is one."""
    name = "intend"
    reads = ("meta_goals",)
    writes = ("meta_goals", "meta_current")

    def run(self, mem, ctx):
        entry = mem.get("meta_goals").select(ctx.cycle)
        mem.set("meta_current", entry.goal if entry else None)
        return None                      # the goal graph's log records the selection

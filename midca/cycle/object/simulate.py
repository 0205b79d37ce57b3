"""Simulate: the world's turn.  Its events happen between the agent's action and its next look."""
from __future__ import annotations

from midca.cycle.phase import Phase


class Simulate(Phase):
    """This cycle's events of the world (the original MIDCA's Simulate phase).

    It reads and writes no memory: the events are hidden from the agent, which
    sees only their effects.  The trace records them, for whoever scores a run."""
    name = "simulate"

    def run(self, mem, ctx):
        return {"events": [h.as_dict() for h in ctx.world.happen(ctx.cycle)]}

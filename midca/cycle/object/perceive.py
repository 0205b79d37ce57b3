"""Perceive: this cycle's messages into the inbox, and the state as the world shows it."""
from __future__ import annotations

from midca.cycle.phase import Phase


class Perceive(Phase):
    """Drain the messages that arrived into memory's inbox, then take the perceived state."""
    name = "perceive"
    reads = ("state",)
    writes = ("state", "cycle", "inbox")

    def run(self, mem, ctx):
        mem.set("cycle", ctx.cycle)
        inbox = ctx.world.receive()
        mem.set("inbox", inbox)
        state = frozenset(ctx.world.observe())
        mem.set("state", state)
        out = {"atoms": len(state)}
        if inbox:                 # counts for the trace, not the messages
            out["messages"] = {topic: len(messages) for topic, messages in inbox.items()}
        return out

"""What a phase is: a step of a cycle that meets the others only in memory.

A phase declares the memory keys it reads and writes (it sees memory through
a `View` that refuses any other key) and the phases it must come after;
`check_order` refuses a cycle that breaks one of those orders.  `run`
returns what the phase did, for the trace, or None when it had nothing to
do (then nothing is traced).
"""
from __future__ import annotations

from typing import Any

from midca.cycle.memory import View


class OrderError(Exception):
    """A cycle whose phases break an order one of them depends on."""


class Phase:
    """One step of a cycle; subclasses set the class attributes and `run`."""
    name = ""
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    after: tuple[str, ...] = ()      # phases that must run before this one in a cycle
    shown: tuple[str, ...] = ()      # of the keys it reads, those the trace records as inputs

    def run(self, mem: View, ctx: Any) -> dict | None:
        raise NotImplementedError


def check_order(phases: list[Phase]) -> None:
    """Raise OrderError unless each phase comes after the phases it names in `after`."""
    seen: list[str] = []
    for p in phases:
        missing = [a for a in p.after if a not in seen]
        if missing:
            raise OrderError(f"phase {p.name} must come after {', '.join(missing)} "
                             f"(the cycle is {' -> '.join(x.name for x in phases)})")
        seen.append(p.name)

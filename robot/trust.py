"""Whom the robot and the agent talk to: run ids, and logs of what they ignore.

Every `midca run --robot sim` draws a run id and gives it to the node it starts
(`midca robot sim --run ID`); the node puts it in every view, feedback and result, and
refuses the skills of another run.  The agent takes only what carries its own run, so
two runs on one ROS 2 domain do not mix their messages; what either ignores is logged,
at most a few lines a kind every few seconds (`Throttled`), so that a flood of messages
does not flood the log.

A run id tells runs apart; it is no secret (any participant on the domain can read it
in the views) and so no defence against a peer that copies it: the domain itself must
be trusted (midca's default keeps it on this machine, robot/README.md).
"""
from __future__ import annotations

import secrets
import sys
import time
from typing import Callable

BURST = 5              # lines of one kind said at once ...
EVERY = 5.0            # ... in each window of this many seconds; the rest are counted


def new_run() -> str:
    """A fresh run id: 12 hex digits, drawn from the system's secure random source."""
    return secrets.token_hex(6)


def short(text: str, n: int = 40) -> str:
    """`text` cut to n characters, for a log line (what a peer sends may be long)."""
    return text if len(text) <= n else text[:n] + "..."


class Throttled:
    """A log that says at most BURST lines of each kind every EVERY seconds; the lines it
    holds back are counted, and the next line of that kind (or `flush`) says how many."""

    def __init__(self, write: Callable[[str], None] | None = None, burst: int = BURST,
                 every: float = EVERY, clock: Callable[[], float] = time.monotonic):
        self.write = write or (lambda line: print(line, file=sys.stderr, flush=True))
        self.burst, self.every, self.clock = burst, every, clock
        self._windows: dict[str, list] = {}          # kind -> [window start, said, held back]

    def __call__(self, kind: str, line: str) -> bool:
        """Say `line` unless its kind has had its lines this window; whether it was said."""
        now = self.clock()
        window = self._windows.setdefault(kind, [now, 0, 0])
        if now - window[0] >= self.every:
            held = window[2]
            window[:] = [now, 0, 0]
            if held:
                line += f" ({held} more like it before, not shown)"
        if window[1] >= self.burst:
            window[2] += 1
            return False
        window[1] += 1
        self.write(line)
        return True

    def held(self) -> dict[str, int]:
        """How many lines of each kind are held back now."""
        return {kind: w[2] for kind, w in self._windows.items() if w[2]}

    def flush(self, prefix: str) -> None:
        """Say how many lines were held back, a line a kind, and forget them."""
        for kind, n in self.held().items():
            self.write(f"{prefix}{n} more lines of {kind} were not shown")
            self._windows[kind][2] = 0

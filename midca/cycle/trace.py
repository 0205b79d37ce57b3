"""The trace: one record per phase run, with what it read and wrote, linked in order.

Kept in memory up to a bound (the meta level reads its tail) and, with
`--trace FILE`, written as JSON lines as it grows.
"""
from __future__ import annotations

import json
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import IO, Any


@dataclass
class Record:
    index: int                # position in the whole run; the previous record is index - 1
    cycle: int
    level: str                # object or meta
    phase: str
    inputs: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)


def plain(value: Any) -> Any:
    """A JSON-friendly copy: sets become sorted lists."""
    if isinstance(value, (set, frozenset)):
        return sorted(plain(v) for v in value)
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    return value


class Trace:
    def __init__(self, bound: int = 10_000, out: IO[str] | None = None):
        self.records: deque[Record] = deque(maxlen=bound)
        self.count = 0
        self.out = out

    def add(self, cycle: int, level: str, phase: str, inputs: dict, outputs: dict) -> Record:
        r = Record(self.count, cycle, level, phase, plain(inputs), plain(outputs))
        self.count += 1
        self.records.append(r)
        if self.out is not None:
            self.out.write(json.dumps(asdict(r)) + "\n")
        return r

    def last(self, level: str = "object") -> Record | None:
        return next((r for r in reversed(self.records) if r.level == level), None)

    def tail(self, n: int) -> list[Record]:
        return list(self.records)[-n:]

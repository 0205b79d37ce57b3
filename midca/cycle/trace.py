"""The trace: one record per phase run, with what it read and wrote, linked in order.

Kept in memory up to a bound (the meta level reads its tail) and, with
`--trace FILE`, written as JSON lines as it grows.
"""
from __future__ import annotations

import json
from collections import deque
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import IO, Any

from midca.errors import UsageError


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
    """The records of the phases run, in order: kept up to `bound` in memory (the meta level
    reads the tail), and written as JSON lines to `out` as they come."""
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

    @classmethod
    def read(cls, path: str | Path) -> "Trace":
        """The whole trace a run wrote to `path` (`midca run --trace`), unbounded.

        A file that is not there, or a line that is no record, is a UsageError that
        names the file and the line."""
        path = Path(path)
        if not path.is_file():
            raise UsageError(f"no such trace file: {path}")
        trace = cls(bound=None)
        for n, line in enumerate(path.read_text().splitlines(), 1):
            record = _record(line)
            if record is None:
                raise UsageError(f"{path}:{n}: not a trace record "
                                 "(JSON lines written by midca run --trace)")
            trace.records.append(record)
        trace.count = len(trace.records)
        return trace


def _record(line: str) -> Record | None:
    """The record a line of a trace file holds, or None when it holds none."""
    try:
        r = json.loads(line)
    except json.JSONDecodeError:
        return None
    if not isinstance(r, dict) or set(r) != {f.name for f in fields(Record)}:
        return None
    return Record(**r)

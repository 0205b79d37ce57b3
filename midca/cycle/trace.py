"""The trace: one record per phase run, with what it read and wrote, linked in order.

Kept in memory up to a bound (the meta level reads its tail) and, with
`--trace FILE`, written as JSON lines as it grows.  A `TraceFile` may be
bounded: past `max_mb` it rotates, FILE becoming FILE.1, FILE.1 FILE.2 and so
on, and only `keep` older files are kept (the oldest one is deleted).
`Trace.read(FILE)` reads FILE's older files first, then FILE: a record's
index is its place in the whole run, so an older file belongs to FILE only
when its last record comes just before the first record of the file after it.
"""
from __future__ import annotations

import json
import math
import os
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


_SCALARS = frozenset({str, int, float, bool, type(None)})


def plain(value: Any) -> Any:
    """A JSON-friendly copy: sets become sorted lists."""
    kind = type(value)
    if kind in _SCALARS:                        # most of what a trace holds: at once
        return value
    if kind is dict:                            # and its scalars without a call each
        return {k if type(k) is str else str(k): v if type(v) in _SCALARS else plain(v)
                for k, v in value.items()}
    if kind is list or kind is tuple:
        return [v if type(v) in _SCALARS else plain(v) for v in value]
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
        self.files: list[Path] = []           # the files `read` read, oldest first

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
        """The whole trace a run wrote to `path` (`midca run --trace`), unbounded, with the
        older files of a rotated trace first (`files` says which were read, oldest first).

        A file that is not there, or a line of it that is no record, is a UsageError that
        names the file and the line; an older file that is not the part just before the next
        one (not records, or records of another run) is no part of the trace and is not read."""
        path = Path(path)
        if not path.is_file():
            raise UsageError(f"no such trace file: {path}")
        parts = [(path, _records(path, strict=True))]
        for older in rotated(path):
            records = _records(older, strict=False)
            first = parts[-1][1][0].index if parts[-1][1] else None
            if not records or first is None or records[-1].index + 1 != first:
                break
            parts.append((older, records))
        trace = cls(bound=None)
        for _, records in reversed(parts):
            trace.records.extend(records)
        trace.count = len(trace.records)
        trace.files = [p for p, _ in reversed(parts)]
        return trace


def rotated(path: Path):
    """FILE.1, FILE.2 ... for FILE, as long as they are there."""
    n = 1
    while (older := path.with_name(f"{path.name}.{n}")).is_file():
        yield older
        n += 1


def _records(path: Path, strict: bool) -> list[Record] | None:
    """The records of a trace file; a line that is none is a UsageError when `strict`, else
    the file's records are None."""
    records = []
    with path.open() as f:
        for n, line in enumerate(f, 1):
            record = _record(line)
            if record is None:
                if not strict:
                    return None
                raise UsageError(f"{path}:{n}: not a trace record "
                                 "(JSON lines written by midca run --trace)")
            records.append(record)
    return records


class TraceFile:
    """Where a run writes its trace: FILE, rotated past `max_mb` (None: never) into FILE.1,
    FILE.2 ... FILE.`keep`, newest first.  Each file holds whole records and at most
    `max_mb` MB, unless one record alone is larger.

    Nothing is overwritten unless `force`: without it, FILE there already, or (rotating)
    any of FILE.1 ... FILE.`keep`, is a UsageError, and so is a FILE that is a folder or
    cannot be written; with it, those older files are deleted first, so that no older run's
    are read as this one's."""

    def __init__(self, path: str | Path, max_mb: float | None = None, keep: int = 4,
                 force: bool = False):
        self.path, self.keep = Path(path), keep
        self.limit = None if max_mb is None else max(1, math.floor(max_mb * 1e6))
        self.rotations = 0
        if self.path.is_dir():
            raise UsageError(f"--trace {self.path}: is a folder; give a file to write the trace to")
        if not self.path.parent.is_dir():
            raise UsageError(f"--trace {self.path}: no folder {self.path.parent} to write it in")
        mine = [self.path] + (self.older() if self.limit is not None else [])
        there = [p for p in mine if p.exists() or p.is_symlink()]
        if there and not force:
            raise UsageError(f"{there[0]} exists; not overwriting it (use --force)")
        for p in there[1:]:
            if p.is_dir():
                raise UsageError(f"{p} is a folder; a rotated trace would be written there")
            p.unlink()
        try:
            self.out = self.path.open("w")
        except OSError as e:
            raise UsageError(f"--trace {self.path}: {e.strerror}") from None
        self.size = 0

    def older(self) -> list[Path]:
        """FILE.1 ... FILE.keep: where the older parts go."""
        return [self.path.with_name(f"{self.path.name}.{n}") for n in range(1, self.keep + 1)]

    def write(self, text: str) -> None:
        """Write whole records (lines); first rotate if they would take the file past its bound."""
        size = len(text) if text.isascii() else len(text.encode())
        if self.limit is not None and self.size and self.size + size > self.limit:
            self.rotate()
        self.out.write(text)
        self.size += size

    def rotate(self) -> None:
        """FILE becomes FILE.1, FILE.1 FILE.2 ...; the oldest beyond `keep` goes."""
        self.out.close()
        older = self.older()
        if older:
            for newer, elder in zip(reversed(older[:-1]), reversed(older[1:])):
                if newer.exists():
                    os.replace(newer, elder)
            os.replace(self.path, older[0])
        self.out = self.path.open("w")
        self.size = 0
        self.rotations += 1

    def files(self) -> list[Path]:
        """The files this trace has written and kept, oldest first."""
        return list(reversed(self.older()[:self.rotations])) + [self.path]

    def flush(self) -> None:
        self.out.flush()

    def close(self) -> None:
        self.out.close()

    def __enter__(self) -> "TraceFile":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _record(line: str) -> Record | None:
    """The record a line of a trace file holds, or None when it holds none."""
    try:
        r = json.loads(line)
    except json.JSONDecodeError:
        return None
    if not isinstance(r, dict) or set(r) != {f.name for f in fields(Record)}:
        return None
    return Record(**r)

"""ASP files through clingo's Python API: load them and report errors as `file:line: message`."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable

import clingo
import clingo.ast

from midca import limits
from midca.errors import Finding

LINT_SECONDS = 10.0          # for grounding files whose grounding may never end (limits.growing_rules)

# clingo's messages start "file:line:col-col: error: ..." (or "file:line:col: ...").
_LOCATED = re.compile(r"^(?P<file>.*?):(?P<line>\d+):\d+(?:-\d+(?::\d+)?)?: (?P<kind>error|warning|info|note): (?P<text>.*)$", re.S)


class Messages:
    """A clingo logger that keeps what clingo says, as findings."""

    def __init__(self) -> None:
        self.findings: list[Finding] = []

    def __call__(self, code: clingo.MessageCode, message: str) -> None:
        first, _, rest = message.strip().partition("\n")
        m = _LOCATED.match(first)
        if not m:
            self.findings.append(Finding("", 0, first, "error"))
            return
        text = m["text"]
        detail = " ".join(line.strip() for line in rest.splitlines()
                          if line.strip() and "note:" not in line)
        if detail:
            text = f"{text} {detail}"
        severity = "error" if m["kind"] == "error" else "warning"
        if code == clingo.MessageCode.AtomUndefined:
            severity = "warning"
        self.findings.append(Finding(m["file"], int(m["line"]), text, severity))


def program_parts(files: Iterable[Path]) -> list[tuple[str, list]]:
    """The `#program` parts the files declare, each with parameters set to 0 (for linting)."""
    parts: dict[str, int] = {"base": 0}

    def visit(stm):
        if stm.ast_type == clingo.ast.ASTType.Program:
            parts[stm.name] = len(stm.parameters)

    clingo.ast.parse_files([str(f) for f in files], visit)
    return [(name, [clingo.Number(0)] * n) for name, n in parts.items()]


_CHECKED: dict[tuple, list[Finding]] = {}     # (path, contents) of the files -> findings
CHECKED_KEPT = 256


def check_files(files: Iterable[Path]) -> list[Finding]:
    """Syntax errors and unsafe rules in ASP files, found by parsing and grounding them;
    remembered by the files' contents, as every run of an experiment loads its domain."""
    files = [Path(f) for f in files]
    if not files:
        return []
    try:
        key = tuple((str(f), f.read_bytes()) for f in files)
    except OSError:
        key = None                                # clingo names what it cannot read
    if key in _CHECKED:
        return list(_CHECKED[key])
    found = _check(files)
    if key is not None and not any(f.message.startswith("limit reached") for f in found):
        if len(_CHECKED) >= CHECKED_KEPT:
            _CHECKED.clear()
        _CHECKED[key] = list(found)
    return found


def _check(files: list[Path]) -> list[Finding]:
    log = Messages()
    ctl = clingo.Control(["--warn=none"], logger=log, message_limit=100)
    try:
        for f in files:
            ctl.load(str(f))
        parts = program_parts(files)
        growing = limits.growing_rules(files)     # grounding may never end: first elsewhere
        why = growing and limits.probe_grounding(files, parts=[(n, [0] * len(a)) for n, a in parts],
                                                 seconds=limits.time_left(LINT_SECONDS),
                                                 shown=limits.time_limit(LINT_SECONDS))
        if why:
            return [Finding(f.file, f.line, f"limit reached: {why}, grounding the file: {f.message}")
                    for f in growing]
        ctl.ground(parts)
    except RuntimeError:
        if not log.findings:
            log.findings.append(Finding(str(files[0]), 0, "clingo could not load the file"))
    return log.findings

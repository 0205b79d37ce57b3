"""ASP files through clingo's Python API: load them and report errors as `file:line: message`."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable

import clingo
import clingo.ast

from midca.errors import Finding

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


def check_files(files: Iterable[Path]) -> list[Finding]:
    """Syntax errors and unsafe rules in ASP files, found by parsing and grounding them."""
    files = [Path(f) for f in files]
    if not files:
        return []
    log = Messages()
    ctl = clingo.Control(["--warn=none"], logger=log, message_limit=100)
    try:
        for f in files:
            ctl.load(str(f))
        ctl.ground(program_parts(files))
    except RuntimeError:
        if not log.findings:
            log.findings.append(Finding(str(files[0]), 0, "clingo could not load the file"))
    return log.findings


# --- linting explanation patterns ---------------------------------------------------

def _signature(term) -> str | None:
    """name/arity of an AST term; neg(...) kept as a wrapper: neg(clear/1)."""
    if term.ast_type == clingo.ast.ASTType.Function:
        if term.name == "neg" and len(term.arguments) == 1:
            inner = _signature(term.arguments[0])
            return f"neg({inner})" if inner else None
        return f"{term.name}/{len(term.arguments)}"
    if term.ast_type == clingo.ast.ASTType.SymbolicTerm and term.symbol.type == clingo.SymbolType.Function:
        return f"{term.symbol.name}/{len(term.symbol.arguments)}"
    return None


def pattern_heads(files: Iterable[Path]) -> list[tuple[str, list, str, int]]:
    """(predicate, argument terms, file, line) of every rule head in the files."""
    heads = []

    def visit(stm):
        if stm.ast_type != clingo.ast.ASTType.Rule:
            return
        symbol = getattr(getattr(stm.head, "atom", None), "symbol", None)
        if symbol is not None and symbol.ast_type == clingo.ast.ASTType.Function:
            loc = stm.location.begin
            heads.append((symbol.name, list(symbol.arguments), loc.filename, loc.line))

    clingo.ast.parse_files([str(f) for f in files], visit)
    return heads


def lint_patterns(files: Iterable[Path]) -> list[Finding]:
    """Abducibles that no rule uses, and symptoms or observables that no rule can cause."""
    files = list(files)
    if not files:
        return []
    try:
        heads = pattern_heads(files)
    except RuntimeError:
        return []                      # check_files reports the syntax error
    antecedents = {_signature(args[1]) for name, args, _, _ in heads if name == "if" and len(args) == 2}
    required = {_signature(args[1]) for name, args, _, _ in heads if name == "requires" and len(args) == 2}
    effects = {_signature(args[1]) for name, args, _, _ in heads if name == "cause" and len(args) == 2}
    findings = []
    for name, args, file, line in heads:
        if name == "abducible" and len(args) in (1, 2):
            sig = _signature(args[0])
            if sig and sig not in antecedents:
                findings.append(Finding(file, line, f"abducible {sig} is used by no rule "
                                                    "(no if/2 has it as an antecedent)", "warning"))
        elif (name, len(args)) in (("symptom", 2), ("observable", 1)):
            sig = _signature(args[-1])
            if sig and sig not in effects and sig not in required | antecedents:
                findings.append(Finding(file, line, f"no rule can explain an observation of {sig} "
                                                    "(no cause/2 has it as its effect)", "warning"))
    return findings

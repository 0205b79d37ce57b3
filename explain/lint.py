"""`midca check` on explanation patterns: what the patterns say against what the domain does.

The causes of the world's changes are the domain's events (event/4); the
patterns say what may be assumed and at what cost.  So a pattern is suspect
when it assumes something no rule or event uses, when it names a symptom
nothing can cause, when a causal rule claims an effect on the world's state
that no event of the domain brings about (the patterns would disagree with
the world), or when an event of the domain is abducible nowhere (what it
does could never be explained).  All are warnings, at the pattern's line.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

import clingo
import clingo.ast

from midca.errors import Finding
from midca.logic import prolog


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


def _not_a_number(term) -> bool:
    """A constant that is no integer (a name, a string): never a cost.  Variables and
    arithmetic are left to grounding."""
    return (term.ast_type == clingo.ast.ASTType.SymbolicTerm
            and term.symbol.type != clingo.SymbolType.Number)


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


def lint_patterns(domain) -> list[Finding]:
    """Findings about a domain's pattern files (explain*.lp), each at its file and line:
    warnings, and an error for a cost that is not a number."""
    from midca.explain.abduce import pattern_files
    files = pattern_files(domain)
    events = prolog.once("kb_events(M, Es)", M=domain.module)["Es"] if domain.module else []
    if not files:
        return []
    try:
        heads = pattern_heads(files)
    except RuntimeError:
        return []                      # the syntax check reports it
    by = lambda kind: {_signature(args[1]) for name, args, _, _ in heads if name == kind and len(args) == 2}
    antecedents, required, effects = by("if"), by("requires"), by("cause")
    event_names = {e["name"] for e in events}
    event_effects = {a for e in events for a in e["adds"]} | {f"neg({d})" for e in events for d in e["dels"]}
    declared = domain.declared()
    abducible = set()
    findings = []
    for name, args, file, line in heads:
        if name == "abducible" and len(args) in (1, 2):
            sig = _signature(args[0])
            abducible.add(sig)
            if len(args) == 2 and _not_a_number(args[1]):
                findings.append(Finding(file, line, f"the cost of abducible {sig} is {args[1]}, "
                                                    "not a number: a cost is an integer", "error"))
            if sig and sig not in antecedents | required | event_names:
                findings.append(Finding(file, line, f"abducible {sig} is used by no rule and is no "
                                                    "event of the domain (no if/2 or requires/2 "
                                                    "names it)", "warning"))
        elif (name, len(args)) in (("symptom", 2), ("observable", 1)):
            sig = _signature(args[-1])
            if sig and sig not in effects | required | antecedents | event_effects:
                findings.append(Finding(file, line, f"no rule or event can explain an observation "
                                                    f"of {sig} (no cause/2 or event has it as its "
                                                    "effect)", "warning"))
        elif name == "cause" and len(args) == 2 and events:
            sig = _signature(args[1])
            atom = sig[4:-1] if sig and sig.startswith("neg(") else sig
            if atom in declared and sig not in event_effects:
                findings.append(Finding(file, line, f"cause/2 claims {sig}, which no event of the "
                                                    "domain brings about: the domain's events say "
                                                    "what changes the world", "warning"))
    for e in events:
        if e["name"] not in abducible:
            findings.append(Finding(e["file"], e["line"], f"event {e['name']} is abducible in no "
                                                          "pattern file: what it does can never be "
                                                          "explained", "warning"))
    return findings

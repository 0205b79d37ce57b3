"""Explanation by abduction: `explain(domain, history) -> Explanations`, best first.

The engine is `explain.abduce` (the clingo encoding is explain/abduce.lp);
`explain.text` renders explanations for people; `explain.lint` checks a
domain's pattern files.  An `Explainer` keeps a domain's grounded programs;
`explain()` keeps one per domain object, so it lives as long as the domain.
"""
from __future__ import annotations

from typing import Iterable, Sequence

from midca.explain.abduce import (Episode, Explainer, Explanation, Explanations, Goal, Step,
                                  pattern_files, to_symbol, to_text)

__all__ = ["Episode", "Explainer", "Explanation", "Explanations", "Goal", "Step", "explain",
           "explain_now", "history", "pattern_files", "patterns", "to_symbol", "to_text"]


def explainer_for(domain, slots: int = 10) -> Explainer:
    """The domain's explainer for histories of up to `slots` episodes, made once."""
    cache = domain.cache.setdefault("explainers", {})
    if slots not in cache:
        cache[slots] = Explainer(domain, slots)
    return cache[slots]


def explain(domain, history: Sequence[Episode], limit: int = 5) -> Explanations:
    """Ranked explanations of a history of episodes (oldest first)."""
    return explainer_for(domain, max(10, len(history))).explain(history, limit)


def explain_now(domain, state: Iterable[str], expected: Iterable[str] = (),
                observed: Iterable[str] = (), limit: int = 5) -> Explanations:
    """Ranked explanations of what was just observed in a state."""
    return explain(domain, [Episode.of(state, expected, observed)], limit)


def history(state: Iterable[str], expected: Iterable[str] = (), observed: Iterable[str] = (),
            earlier: Sequence[tuple] = ()) -> list[Episode]:
    """The episodes of a question put by hand (`midca explain`, its shell): the `earlier`
    discrepancies of a history file, (cycle or None, expected, observed) oldest first, then
    what is observed now.  Each episode's state is `state` with its expected literals made to
    hold (they held before the surprise); a cycle left out follows the one before."""
    from midca.logic.literals import Literal
    episodes, cycle = [], 0
    for c, e, o in [*earlier, (None, tuple(expected), tuple(observed))]:
        cycle = c if c is not None else cycle + 1
        before = set(state)
        for lit in map(Literal, e):
            (before.add if lit.positive else before.discard)(lit.atom)
        episodes.append(Episode(cycle, frozenset(before), tuple(o), tuple(e)))
    if not earlier:
        episodes[-1] = Episode(0, episodes[-1].before, episodes[-1].observed, episodes[-1].expected)
    return [ep for ep in episodes if ep.observed]


def patterns(domain, kinds: Sequence[str]) -> list[tuple[str, str]]:
    """(file:line, rule text) for each rule of the pattern files whose head is one of `kinds`."""
    import clingo.ast
    from pathlib import Path
    rows: list[tuple[str, str]] = []

    def visit(stm):
        if stm.ast_type != clingo.ast.ASTType.Rule:
            return
        symbol = getattr(getattr(stm.head, "atom", None), "symbol", None)
        if getattr(symbol, "name", None) in kinds:
            where = f"{Path(stm.location.begin.filename).name}:{stm.location.begin.line}"
            rows.append((where, str(stm).rstrip(".")))

    clingo.ast.parse_files([str(f) for f in pattern_files(domain)], visit)
    return rows

"""Literals: an atom, or its negation `not(Atom)`, in midca's one text syntax.

States are sets of atom texts and goals are tuples of literal texts, as they
cross to Prolog, clingo, the trace and JSON.  `Literal` is such a text that
knows its parts, so no other module slices `not(` by hand.
"""
from __future__ import annotations

import functools
from typing import Iterable

import clingo


class Literal(str):
    """A literal's text, `p(a,b)` or `not(p(a,b))`, with its atom and sign."""

    __slots__ = ()

    @classmethod
    def of(cls, atom: str, positive: bool = True) -> "Literal":
        return cls(atom if positive else f"not({atom})")

    @property
    def positive(self) -> bool:
        return not (self.startswith("not(") and self.endswith(")"))

    @property
    def atom(self) -> str:
        """The atom the literal is about."""
        return str(self) if self.positive else self[4:-1].strip()

    def negated(self) -> "Literal":
        return Literal.of(self.atom, not self.positive)

    def holds_in(self, state: Iterable[str]) -> bool:
        """Whether the literal is true in a state (a set of atom texts, closed world)."""
        return (self.atom in state) == self.positive


def differences(expected: frozenset, seen: frozenset) -> tuple[list[Literal], list[Literal]]:
    """(what was expected, what was seen instead) between two states: the literals that
    disagree, atoms first in each, sorted."""
    gone, new = sorted(expected - seen), sorted(seen - expected)
    return ([*map(Literal, gone), *(Literal.of(a, False) for a in new)],
            [*(Literal.of(a, False) for a in gone), *map(Literal, new)])


@functools.lru_cache(maxsize=65536)
def indicator(atom: str) -> str:
    """name/arity of an atom's text, e.g. on/2; the text itself when it is no atom."""
    try:
        symbol = clingo.parse_term(atom)
    except RuntimeError:
        return atom
    if symbol.type != clingo.SymbolType.Function:
        return atom
    return f"{symbol.name}/{len(symbol.arguments)}"

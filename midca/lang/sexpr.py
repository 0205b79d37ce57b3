"""Lisp-style s-expressions, as PDDL and HDDL write them: lists that know their line.

`read(text, file)` gives the top-level forms of a text.  A form is an atom (a `str`,
lowercased: PDDL and HDDL are case-insensitive) or an `SList`, a Python list that also
keeps the line its `(` is on, so that whatever is wrong in it can be reported at
`file:line`.  `;` starts a comment that runs to the end of its line.

The reader is one loop over the tokens with an explicit stack, never a recursion: a
problem of 142,000 facts reads in time linear in its size, and no nesting is too deep.
An unbalanced parenthesis is a `KbError` that names the line to look at.

```python
>>> read("(define (domain d)) ; a comment")
[['define', ['domain', 'd']]]
```
"""
from __future__ import annotations

import contextlib
import gc
import re
from typing import Iterable

from midca.errors import Finding, KbError

TOKEN = re.compile(r"[()]|[^\s();]+")


class SList(list):
    """A parenthesised list of forms, with the line its `(` is on."""

    __slots__ = ("line",)

    def __init__(self, line: int, items: Iterable = ()):
        super().__init__(items)
        self.line = line

    @property
    def head(self) -> str | None:
        """The first element when it is an atom (the keyword of `(:action ...)`), else None."""
        return self[0] if self and isinstance(self[0], str) else None


def read(text: str, file: str = "", sections: Iterable[str] = (),
         spellings: dict[str, str] | None = None) -> list:
    """The top-level forms of `text`.

    `sections` are the heads of lists that belong at the top of a definition (`:action`,
    `:method`, ...): when one opens inside another such list and a `)` turns out to be
    missing at the end, the error names the list that was left open rather than the
    file's first line.  `spellings`, when given, receives the first spelling of every atom
    that is written with capitals (`towerTop` for `towertop`), for messages and names
    shown to people."""
    with gc_paused():
        return _read(text, file, frozenset(sections), spellings)


@contextlib.contextmanager
def gc_paused():
    """Python's cyclic garbage collector off for a while: a large problem is a million small
    objects, none of them garbage, and collecting among them while they are built makes
    reading it take time that grows faster than its size."""
    paused = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if paused:
            gc.enable()


def _read(text: str, file: str, sections: frozenset, spellings) -> list:
    forms: list = []
    stack: list[SList] = []
    misplaced: tuple[SList, int, str] | None = None   # the first section opened inside another
    closed_at = 0                                      # where the first top-level list closed
    for number, line in enumerate(text.split("\n"), 1):
        cut = line.find(";")
        if cut >= 0:
            line = line[:cut]
        lowered = line.lower()
        if spellings is not None and lowered != line:
            for token in TOKEN.findall(line):
                word = token.lower()
                if word != token:
                    spellings.setdefault(word, token)
        for token in TOKEN.findall(lowered):
            if token == "(":
                new = SList(number)
                (stack[-1] if stack else forms).append(new)
                stack.append(new)
            elif token == ")":
                if not stack:
                    raise KbError([_too_many(file, number, forms, closed_at)])
                stack.pop()
                if not stack and not closed_at:
                    closed_at = number
            elif stack:
                current = stack[-1]
                if (not current and token in sections and len(stack) > 2 and misplaced is None
                        and stack[1].head in sections):
                    misplaced = (stack[1], number, token)
                current.append(token)
            else:
                forms.append(token)
    if stack:
        raise KbError([_never_closed(file, stack, misplaced)])
    return forms


def _too_many(file: str, line: int, forms: list, closed_at: int) -> Finding:
    first = next((f for f in forms if isinstance(f, SList)), None)
    if first is None or not closed_at:
        return Finding(file, line, "unbalanced parentheses: this ')' closes nothing")
    # The list that was closed too early is where a ')' is likely to be one too many.
    return Finding(file, closed_at,
                   f"unbalanced parentheses: the list opened at line {first.line} ends here, and "
                   f"the ')' at line {line} closes nothing: is there one ')' too many here, or "
                   "before?")


def _never_closed(file: str, stack: list[SList], misplaced) -> Finding:
    missing = len(stack)
    plural = "s" if missing > 1 else ""
    if misplaced is not None:
        open_list, line, section = misplaced
        return Finding(file, open_list.line,
                       f"unbalanced parentheses: the ({open_list.head} ...) opened here is not "
                       f"closed before ({section} ...) at line {line} ({missing} ')'{plural} "
                       "missing in all)")
    outer, inner = stack[0], stack[-1]
    where = f"; the innermost list left open starts at line {inner.line}" if inner is not outer else ""
    return Finding(file, outer.line,
                   f"unbalanced parentheses: the '(' here is never closed ({missing} ')'{plural} "
                   f"missing{where})")

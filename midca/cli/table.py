"""Tables for people, drawn by rich: with rules and a bold header on a terminal, plain
columns (no colour, no box drawing, no trailing blanks) through a pipe, so that a
program or a test reads them as easily as a person."""
from __future__ import annotations

import sys
from typing import Iterable

from rich import box
from rich.console import Console
from rich.table import Table


def show(header: Iterable[str], rows: Iterable[Iterable[str]], right: Iterable[int] = ()) -> None:
    """Print rows of texts under a header (empty: none) on standard output; the columns
    numbered in `right` (from 0) are aligned to the right, as numbers are."""
    terminal = sys.stdout.isatty()
    header, rows, right = list(header), [list(r) for r in rows], set(right)
    table = Table(box=box.SIMPLE_HEAD if terminal else None, show_header=bool(header),
                  header_style="bold" if terminal else None)
    for i, name in enumerate(header or [""] * max(map(len, rows), default=0)):
        table.add_column(name, justify="right" if i in right else "left")
    for row in rows:
        table.add_row(*row)
    console = Console(file=sys.stdout, markup=False, highlight=False, emoji=False,
                      color_system="auto" if terminal else None,
                      width=None if terminal else 10_000)       # through a pipe: never wrap
    if terminal:
        console.print(table)
        return
    with console.capture() as captured:
        console.print(table)
    sys.stdout.write("".join(line.rstrip() + "\n" for line in captured.get().splitlines()))

"""The engine knows no domain: no Python module of midca names a domain's predicate or object."""
from __future__ import annotations

import re

from conftest import ROOT

# The words of the arsonist world and of the blocks world that the engine must never need.
WORDS = re.compile(r"(?<![a-z])(towers?|fires?|arsonists?|pyramids?)(?![a-z])"
                   r"|(?<![\w.])(on|ontable|clear)\(", re.I)
PACKAGE = ["midca", "planners", "explain", "robot"]      # what installs as midca.*


def test_no_python_module_of_midca_names_a_domain():
    found = []
    for folder in PACKAGE:
        for path in sorted((ROOT / folder).rglob("*.py")):
            for n, line in enumerate(path.read_text().splitlines(), 1):
                if WORDS.search(line):
                    found.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert found == [], "\n".join(found)


def test_the_check_itself_catches_them():
    assert WORDS.search('rest = [a for a in world if not a.startswith(("on(", "clear("))]')
    assert WORDS.search("the arsonist's fires") and WORDS.search("draw_towers(t)")
    assert not WORDS.search("partition(name) location(x) version()")

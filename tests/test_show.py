"""States drawn as the domain says: stacks on a table, or a picture of the domain's own."""
from __future__ import annotations

from midca.logic.domain import Domain, Problem, domains_root
from midca.ui.console import picture
from midca.ui.show import draw_stacks, side_by_side


def test_the_start_state_is_drawn_as_its_stacks(arsonist):
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    assert sorted(arsonist.stacks(start)) == [["a", "b", "d"], ["c"]]
    assert draw_stacks(arsonist.stacks(start)) == [
        "[d]",
        "[b]",
        "[a]  [c]",
        "==========",
    ]


def test_before_and_after_stand_side_by_side():
    lines = side_by_side(draw_stacks([["a", "b"]]), draw_stacks([["a"], ["b"]]))
    assert lines == [
        "[b]",
        "[a]          [a]  [b]",
        "=====   ->   ==========",
    ]


def test_a_domain_without_stacks_draws_nothing(domain_copy):
    folder = domain_copy("blocksworld")
    text = (folder / "domain.pl").read_text()
    (folder / "domain.pl").write_text(text[:text.index("% --- display")])
    d = Domain.load(folder)
    assert d.stacks(["handempty"]) is None
    assert picture(d, ["handempty", "block(a)"]) == ["also: block(a), handempty"]


def test_what_the_drawing_shows_is_not_listed_again(arsonist):
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    lines = picture(arsonist, start)
    assert lines[:4] == ["[d]", "[b]", "[a]  [c]", "=========="]
    assert lines[4].startswith("also: arsonist(arsonist), block(a)")
    assert not any(a.startswith(("on(", "ontable(", "clear(")) for a in lines[4][6:].split(", "))


def test_a_domain_may_draw_its_own_picture():
    grid = Domain.load("gridworld")
    start = Problem.load(domains_root() / "gridworld" / "problems" / "start.pl").init
    lines, rest = grid.picture(start)
    assert len(lines) == 6 and lines[-1].startswith("W") and "~" in "".join(lines)
    assert rest == []                 # the picture shows everything
    assert picture(grid, start) == lines

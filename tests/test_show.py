"""States drawn as towers."""
from __future__ import annotations

from midca.domain import Problem, domains_root
from midca.ui.show import draw_towers, side_by_side


def test_the_start_state_is_drawn_as_its_towers(arsonist):
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    assert sorted(arsonist.towers(start)) == [["a", "b", "d"], ["c"]]
    assert draw_towers(arsonist.towers(start)) == [
        "[d]",
        "[b]",
        "[a]  [c]",
        "==========",
    ]


def test_before_and_after_stand_side_by_side():
    lines = side_by_side(draw_towers([["a", "b"]]), draw_towers([["a"], ["b"]]))
    assert lines == [
        "[b]",
        "[a]          [a]  [b]",
        "=====   ->   ==========",
    ]


def test_a_domain_without_towers_draws_nothing(domain_copy):
    from midca.domain import Domain
    folder = domain_copy("blocksworld")
    text = (folder / "domain.pl").read_text()
    (folder / "domain.pl").write_text(text[:text.index("% --- display")])
    assert Domain.load(folder).towers(["handempty"]) is None

"""Grounding for ASP: which predicates change, and the events reachable from a state."""
from __future__ import annotations

import pytest

from midca.logic import prolog
from midca.logic.domain import Domain, Problem, domains_root

START = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
PIECES = ("a", "b", "c", "d")            # blocks a, b, c and the pyramid d


def changing(domain: Domain) -> list[str]:
    return prolog.once("changing_predicates(M, _PIs), maplist(term_text, _PIs, Ps)",
                       M=domain.module)["Ps"]


def events(domain: Domain, state) -> dict[str, dict]:
    """The grounded events by name; an error(Message) result fails the test with its message."""
    domain.set_state(state)
    r = prolog.once("ground_events(M, _R), (_R = events(Es) -> E = [] ; _R = error(E), Es = [])",
                    M=domain.module)
    assert r["E"] == [], r["E"]
    return {e["name"]: e for e in r["Es"]}


def test_changing_predicates_are_what_operators_and_events_add_or_delete(arsonist):
    pis = changing(arsonist)
    assert pis == sorted(pis)
    assert {"onfire/1", "on/2", "free/1", "holding/1"} <= set(pis)   # events, the blocks, apprehend
    assert not {"block/1", "location/1", "hides/2", "pyramid/1"} & set(pis)


def test_the_fire_events_are_grounded_for_every_piece(arsonist):
    found = events(arsonist, START)
    assert set(found) == ({f"catchfire({x})" for x in PIECES}
                          | {f"lightonfire(arsonist,{x})" for x in PIECES})
    for x in PIECES:
        assert found[f"catchfire({x})"] == {"name": f"catchfire({x})", "pre": [],
                                            "pre_not": [f"onfire({x})"], "del": [],
                                            "add": [f"onfire({x})"]}
        assert found[f"lightonfire(arsonist,{x})"] == {"name": f"lightonfire(arsonist,{x})",
                                                       "pre": ["free(arsonist)"],
                                                       "pre_not": [f"onfire({x})"], "del": [],
                                                       "add": [f"onfire({x})"]}


def test_an_event_nothing_can_enable_is_not_grounded(arsonist):
    caught = START - {"free(arsonist)"}              # nothing sets the arsonist free again
    assert set(events(arsonist, caught)) == {f"catchfire({x})" for x in PIECES}


def test_an_event_that_an_action_enables_is_grounded(domain_copy):
    folder = domain_copy("arsonist")
    (folder / "drop.pl").write_text(
        "% A burning piece in the hand is dropped on the table.\n"
        "event(drop_burning(X), [holding(X), onfire(X)], [holding(X)], [ontable(X), clear(X)]).\n")
    found = events(Domain.load(folder), START)        # nothing is held at the start
    assert found["drop_burning(c)"] == {"name": "drop_burning(c)",
                                        "pre": ["holding(c)", "onfire(c)"], "pre_not": [],
                                        "del": ["holding(c)"], "add": ["ontable(c)", "clear(c)"]}
    assert "drop_burning(d)" in found                 # d is unstacked from b first


@pytest.mark.parametrize("body", ["onfire(X)", "once(onfire(X))", "\\+ \\+ call(onfire(X))"])
def test_an_event_over_an_axiom_of_changing_facts_is_reported(domain_copy, body):
    # The goal walker follows meta-predicates into the axiom, however it calls onfire/1.
    folder = domain_copy("arsonist")
    (folder / "spread.pl").write_text(
        f"burning(X) :- {body}.\n"
        "event(spread(X, Y), [on(Y, X), burning(X)], [], [onfire(Y)]).\n")
    domain = Domain.load(folder)
    domain.set_state(START)
    r = prolog.once("ground_events(M, _R), _R = error(E)", M=domain.module)
    assert r["E"] == ("event spread/2: precondition burning(a) is an axiom over changing facts, "
                      "which cannot be grounded in advance")


def test_a_negated_formula_over_changing_facts_is_refused_not_grounded_once(domain_copy):
    # \+ (on(Y, X), onfire(Y)) cannot be asked of one atom: deciding it against the relaxed
    # state once gave plans whose first step could not be done.
    folder = domain_copy("arsonist")
    (folder / "careful.pl").write_text(
        "event(smoulder(X), [block(X), \\+ (on(Y, X), onfire(Y))], [], [onfire(X)]).\n")
    domain = Domain.load(folder)
    domain.set_state(START)
    r = prolog.once("ground_events(M, _R), _R = error(E)", M=domain.module)
    assert r["E"] == ("event smoulder/1: negated precondition \\+ (on(A,a),onfire(A)) is a formula "
                      "over changing facts, which cannot be grounded in advance")

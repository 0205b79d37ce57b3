"""The learner: FOIL-style goal rules from labelled example states."""
from __future__ import annotations

from midca.logic import prolog
from midca.cycle.agent import Agent
from midca.logic.domain import domains_root

from conftest import midca

EXAMPLES = domains_root() / "arsonist" / "examples" / "fires.pl"
FIRE_RULE = "learned_goal(not(onfire(A))) :-\n    onfire(A)."      # as portray_clause/1 lays it out


def learn(*files):
    return prolog.once("learn_goal_rules(Fs, R)", Fs=[str(f) for f in files])["R"]


def test_the_fire_rule_is_learned_from_four_examples():
    assert learn(EXAMPLES) == [FIRE_RULE]


def test_other_objects_become_anonymous(tmp_path):
    examples = tmp_path / "ex.pl"
    examples.write_text(
        "example(pos, clear_off(a), [block(a), block(b), on(b, a)]).\n"
        "example(pos, clear_off(c), [block(c), block(d), on(d, c)]).\n"
        "example(neg, clear_off(e), [block(e)]).\n"                        # nothing on it
        "example(neg, clear_off(g), [block(g), block(h), on(g, h)]).\n")  # it is on something
    assert learn(examples) == ["learned_goal(clear_off(A)) :-\n    on(_, A)."]


def test_no_rule_when_nothing_separates_the_examples(tmp_path):
    examples = tmp_path / "ex.pl"
    examples.write_text("example(pos, fix(a), [block(a)]).\nexample(neg, fix(b), [block(b)]).\n")
    assert learn(examples) == []


def test_midca_learn_writes_the_rules_the_agent_uses(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    (folder / "learned.pl").unlink()
    r = midca("learn", str(folder), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == FIRE_RULE
    text = (folder / "learned.pl").read_text()
    assert text.startswith("% Written by `midca learn`") and FIRE_RULE in text


def test_midca_learn_never_overwrites_a_hand_written_file(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    (folder / "learned.pl").write_text("% mine\nlearned_goal(not(onfire(X))) :- onfire(X), block(X).\n")
    r = midca("learn", str(folder), cwd=tmp_path)
    assert r.returncode == 2 and "not written by midca learn" in r.stderr
    assert (folder / "learned.pl").read_text().startswith("% mine")

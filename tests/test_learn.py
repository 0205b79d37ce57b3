"""The learner: FOIL-style goal rules from labelled example states."""
from __future__ import annotations

from midca.logic import prolog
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


def test_a_goal_without_objects_is_learned():
    examples = domains_root() / "gridworld" / "examples" / "trapped.pl"
    assert learn(examples) == ["learned_goal(not(trapped)) :-\n    trapped."]


def test_midca_learn_says_why_it_learns_nothing(domain_copy, tmp_path):
    folder = domain_copy("gridworld")
    (folder / "learned.pl").unlink(missing_ok=True)
    (folder / "examples" / "trapped.pl").write_text(
        "example(pos, not(trapped), [at(c(1,1))]).\nexample(neg, not(trapped), [at(c(1,1))]).\n"
        "example(neg, at(c(2,2)), [at(c(1,1))]).\n")
    r = midca("learn", str(folder), cwd=tmp_path)
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.splitlines()[:2] == [
        "midca learn: no rule for at(A): no positive example to learn from",
        "midca learn: no rule for not(trapped): no atom of the examples' states tells the "
        "positive examples from the negative ones"]
    (folder / "examples" / "trapped.pl").write_text("% nothing yet\n")
    r = midca("learn", str(folder), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.splitlines()[0] == ("midca learn: no rule: the example files hold no "
                                        "example(Label, Goal, State) fact")

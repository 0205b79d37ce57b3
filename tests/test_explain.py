"""Explanation by abduction: Table 1 of the paper, ranking over cycles, meta-level symptoms."""
from __future__ import annotations

import json

import pytest

from midca.domain import Domain, Problem, domains_root
from midca.explain import _CACHE, explain
from midca.planners import plan, validate

# A clear block a expected to stay clear; an arsonist, free or not.
WORLD = ["block(a)", "block(b)", "block(c)", "ontable(a)", "ontable(b)", "ontable(c)",
         "handempty", "arsonist(firebug)", "location(barn)", "hides(firebug,barn)"]
AT_LARGE = WORLD + ["free(firebug)"]


@pytest.fixture(scope="module")
def meta() -> Domain:
    return Domain.load("meta")


def test_table_1_object_level(arsonist):
    # Expects clear(A); observes not clear(A); symptom: contradiction.
    result = explain(arsonist, WORLD, expected=["clear(a)"], observed=["not(clear(a))"])
    assert result.symptoms == {"not(clear(a))": "contradiction"}
    [best] = result                     # the arsonist is not free: only an accident will do
    # Explanation: on-fire(A) -> not clear(A).
    step = best.step_for("not(clear(a))")
    assert (step.rule, step.sources) == ("fire_blocks(a)", ("onfire(a)",))
    assert best.tree("not(clear(a))") == ["not(clear(a))   by fire_blocks(a)",
                                          "  onfire(a)   by accidental_fire(a)",
                                          "    accident(a)   hypothesis, cost 2"]
    # Goal: not on-fire(A).  Plan: extinguish(A).
    assert [(g.goal, g.counters) for g in best.goals] == [("not(onfire(a))", "onfire(a)")]
    burning = WORLD + ["onfire(a)"]
    result = plan(arsonist, burning, [best.goals[0].goal])
    assert list(result.actions) == ["putoutfire(a)"]
    assert validate(arsonist, burning, result.actions, [best.goals[0].goal]).ok


def test_table_1_meta_level(meta):
    trace = Problem.load(domains_root().parent / "meta" / "problems" / "impasse.pl").init
    # Expects a plan; observes none; symptom: impasse.
    result = explain(meta, trace, expected=["plan_found"], observed=["not(plan_found)"])
    assert result.symptoms == {"not(plan_found)": "impasse"}
    best = result[0]
    # Explanation: flawed-behavior(planner) -> impasse.
    assert best.hypotheses == (("flawed_behavior(htn)", 2),)
    assert best.step_for("not(plan_found)").sources == ("flawed_behavior(htn)",)
    # Goal: not flawed-behavior(planner).  Plan: replace the planner.
    [goal] = best.goals
    assert goal.goal == "not(flawed_behavior(htn))"
    believed = trace | {"flawed_behavior(htn)"}
    fix = plan(meta, believed, [goal.goal])
    assert list(fix.actions) == ["replace(htn,asp)"]
    assert "in_use(asp)" in validate(meta, believed, fix.actions, [goal.goal]).transition.state


def test_once_every_planner_has_failed_on_a_goal_the_goal_is_out_of_reach(meta):
    trace = ["planner(htn)", "planner(asp)", "in_use(asp)", "no_planner_left"]
    result = explain(meta, trace, expected=["plan_found"], observed=["not(plan_found)"], limit=5)
    assert [e.hypotheses for e in result] == [(("unattainable", 2),)]   # no planner to blame
    assert result[0].step_for("not(plan_found)").rule == "dead_end"
    [goal] = result[0].goals
    fix = plan(meta, frozenset(trace) | {"unattainable"}, [goal.goal])
    assert list(fix.actions) == ["drop_goal"]


def test_one_fire_an_accident_ranks_first_an_arsonist_second(arsonist):
    result = explain(arsonist, AT_LARGE, ["clear(a)"], ["not(clear(a))"])
    assert [e.hypotheses for e in result] == [
        (("accident(a)", 2),),
        (("at_work(firebug)", 3), ("lit(firebug,a)", 0))]
    assert [[g.goal for g in e.goals] for e in result] == [["not(onfire(a))"], ["not(free(firebug))"]]
    arson = result[1]
    assert arson.tree("not(clear(a))") == ["not(clear(a))   by fire_blocks(a)",
                                           "  onfire(a)   by arson(firebug,a)",
                                           "    at_work(firebug)   hypothesis, cost 3",
                                           "    lit(firebug,a)   hypothesis, cost 0"]


def test_fires_over_several_cycles_are_explained_by_one_arsonist(arsonist):
    history = [(["clear(b)"], ["not(clear(b))"]), (["clear(c)"], ["not(clear(c))"])]
    result = explain(arsonist, AT_LARGE, ["clear(a)"], ["not(clear(a))"], history=history)
    best, second = result[0], result[1]
    assert best.hypotheses == (("at_work(firebug)", 3), ("lit(firebug,a)", 0),
                               ("lit(firebug,b)", 0), ("lit(firebug,c)", 0))
    assert set(best.observations) == {"not(clear(a))", "not(clear(b))", "not(clear(c))"}
    assert [g.goal for g in best.goals] == ["not(free(firebug))"]
    assert best.cost == 3 < second.cost
    accidents = [e for e in result if all(h.startswith("accident") for h, _ in e.hypotheses)]
    assert accidents and accidents[0].cost == 6


def test_an_arsonist_in_custody_explains_no_fire(arsonist):
    history = [(["clear(b)"], ["not(clear(b))"])]
    result = explain(arsonist, WORLD, ["clear(a)"], ["not(clear(a))"], history=history)
    assert [e.hypotheses for e in result] == [(("accident(a)", 2), ("accident(b)", 2))]


def test_nothing_can_cause_it_no_explanation(arsonist):
    result = explain(arsonist, WORLD, ["handempty"], ["holding(a)"])
    assert list(result) == [] and result.unexplained == ["holding(a)"]


def test_an_observation_overrides_what_the_state_said(arsonist):
    # The start state has c clear; then c is seen not to be.
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    assert "clear(c)" in start
    result = explain(arsonist, start, ["clear(c)"], ["not(clear(c))"])
    assert [e.hypotheses[0][0] for e in result] == ["accident(c)", "at_work(arsonist)"]


RAIN = """
abducible(rain).
cause(rain_douses(X), neg(onfire(X))) :- block(X).
if(rain_douses(X), rain) :- block(X).
"""


def test_an_explanation_may_contradict_no_observation(domain_copy):
    folder = domain_copy("arsonist")
    (folder / "explain_rain.lp").write_text(RAIN)
    d = Domain.load(folder)
    # a is seen not burning, so no fire explains why it is not clear.
    result = explain(d, WORLD, ["clear(a)"], ["not(clear(a))", "not(onfire(a))"])
    assert list(result) == []
    assert result.unexplained == ["not(clear(a))", "not(onfire(a))"]
    assert [e.hypotheses for e in explain(d, WORLD, [], ["not(onfire(a))"])] == [(("rain", 1),)]


def test_a_planner_that_ran_out_of_time_is_too_slow(meta):
    trace = ["planner(htn)", "planner(asp)", "in_use(htn)", "timed_out(htn)", "alternative_planner"]
    result = explain(meta, trace, ["plan_found"], ["not(plan_found)"])
    assert [e.hypotheses for e in result] == [(("too_slow(htn)", 1),), (("flawed_behavior(htn)", 2),)]
    assert [g.goal for g in result[0].goals] == ["not(too_slow(htn))"]


def test_an_unexplained_discrepancy_is_missing_knowledge(meta):
    result = explain(meta, ["planner(htn)", "in_use(htn)"], ["discrepancy_explained"],
                     ["not(discrepancy_explained)"])
    assert result.symptoms == {"not(discrepancy_explained)": "unexplained"}
    assert [g.goal for g in result[0].goals] == ["not(missing_knowledge)"]


def test_goals_carry_the_priorities_the_agent_orders_by(arsonist):
    history = [([], ["not(clear(b))"])]
    result = explain(arsonist, AT_LARGE, [], ["not(clear(a))"], history=history, limit=10)
    mixed = next(e for e in result if len({g.priority for g in e.goals}) == 2)
    assert [(g.goal, g.priority) for g in mixed.goals][0] == ("not(free(firebug))", 3)
    assert mixed.goals[1].priority == 2 and mixed.goals[1].goal.startswith("not(onfire(")


def test_the_program_is_grounded_once_per_set_of_objects(arsonist):
    explain(arsonist, AT_LARGE, [], ["not(clear(a))"])
    size = len(_CACHE)
    for observed in (["not(clear(b))"], ["not(clear(c))"], ["not(clear(a))", "not(clear(b))"]):
        explain(arsonist, AT_LARGE + ["onfire(c)"], [], observed)
    assert len(_CACHE) == size
    explain(arsonist, AT_LARGE + ["block(d)", "ontable(d)"], [], ["not(clear(d))"])
    assert len(_CACHE) == size + 1


def test_same_question_same_answer(arsonist):
    first = explain(arsonist, AT_LARGE, ["clear(a)"], ["not(clear(a))"], limit=10)
    again = explain(arsonist, AT_LARGE, ["clear(a)"], ["not(clear(a))"], limit=10)
    assert [e.as_dict() for e in first] == [e.as_dict() for e in again]


# --- the command line ---------------------------------------------------------------

from conftest import midca   # noqa: E402

START = str(domains_root() / "arsonist" / "problems" / "start.pl")


def test_explain_prints_ranked_trees_and_goals(tmp_path):
    r = midca("explain", "arsonist", "--state", START, "--expect", "clear(c)",
              "--observe", "not(clear(c))", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[:7] == [
        "observed not(clear(c)): contradiction", "",
        "1. cost 2: accident(c)",
        "   not(clear(c))   by fire_blocks(c)",
        "     onfire(c)   by accidental_fire(c)",
        "       accident(c)   hypothesis, cost 2",
        "   goal not(onfire(c))   priority 2, counters onfire(c)"]


def test_explain_json_with_a_history(tmp_path):
    history = tmp_path / "history.pl"
    history.write_text("% earlier cycles, oldest first\n"
                       "discrepancy([clear(a)], [not(clear(a))]).\n")
    r = midca("explain", "arsonist", "--observe", "not(clear(c))", "--history", str(history),
              "--json", cwd=tmp_path)
    out = json.loads(r.stdout)
    assert set(out) == {"explanations", "unexplained", "symptoms"}
    best = out["explanations"][0]
    assert best["hypotheses"] == ["at_work(arsonist)", "lit(arsonist,a)", "lit(arsonist,c)"]
    assert best["cost"] == 3 and best["goals"][0]["goal"] == "not(free(arsonist))"
    assert {"literal": "onfire(c)", "rule": "arson(arsonist,c)",
            "from": ["at_work(arsonist)", "lit(arsonist,c)"]} in best["derivation"]


def test_explain_with_nothing_to_cause_it_exits_1(tmp_path):
    r = midca("explain", "arsonist", "--observe", "holding(a)", "--json", cwd=tmp_path)
    assert r.returncode == 1
    assert json.loads(r.stdout)["explanations"] == [] and json.loads(r.stdout)["unexplained"] == ["holding(a)"]


def test_explain_bad_input_is_one_line(tmp_path):
    r = midca("explain", "arsonist", "--observe", "not(clear(c)", cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1 and "cannot be read" in r.stderr
    r = midca("explain", "arsonist", cwd=tmp_path)
    assert r.returncode == 2 and "nothing to explain" in r.stderr


def test_check_lints_explanation_patterns(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    (folder / "extra.lp").write_text("abducible(meteor, 9).\n"
                                     "symptom(crater, neg(flat(X))) :- block(X).\n"
                                     "hit(X) :- not block(X).\n")
    r = midca("check", str(folder), cwd=tmp_path)
    lines = r.stdout.splitlines()
    assert r.returncode == 1
    assert "arsonist/extra.lp:1: warning: abducible meteor/0 is used by no rule (no if/2 has it as an antecedent)" in lines
    assert ("arsonist/extra.lp:2: warning: no rule can explain an observation of neg(flat/1) "
            "(no cause/2 has it as its effect)") in lines
    assert any(line.startswith("arsonist/extra.lp:3: unsafe variables") for line in lines), lines

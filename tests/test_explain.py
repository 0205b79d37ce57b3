"""Explanation by abduction: Table 1 of the paper, histories explained in time, meta-level symptoms."""
from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from midca.explain import Episode, Explainer, explain, explain_now
from midca.logic.domain import Domain, Problem, domains_root
from midca.planners import plan, validate

# Clear blocks a, b, c on the table, expected not to burn; an arsonist, free or not.
WORLD = ["block(a)", "block(b)", "block(c)", "ontable(a)", "ontable(b)", "ontable(c)",
         "clear(a)", "clear(b)", "clear(c)", "handempty",
         "arsonist(firebug)", "location(barn)", "hides(firebug,barn)"]
AT_LARGE = WORLD + ["free(firebug)"]


@pytest.fixture(scope="module")
def meta() -> Domain:
    return Domain.load("meta")


@pytest.fixture(scope="module")
def grid() -> Domain:
    return Domain.load("gridworld")


def fire(cycle: int, block: str, before=AT_LARGE) -> Episode:
    """An episode in which `block` was seen burning against expectation."""
    return Episode(cycle, frozenset(before), (f"onfire({block})",), (f"not(onfire({block}))",))


def test_table_1_object_level(arsonist):
    # Expects a not burning; observes it burning; symptom: contradiction.
    result = explain_now(arsonist, WORLD, ["not(onfire(a))"], ["onfire(a)"])
    assert result.symptoms == {(0, "onfire(a)"): "contradiction"}
    [best] = result                     # the arsonist is not free: only an accident will do
    # Explanation: an accident, the world's catchfire event, made a burn.
    assert best.events == ((0, "catchfire(a)", 2),)
    assert best.tree("onfire(a)") == ["onfire(a)   by the event catchfire(a), cost 2"]
    # Goal: not on-fire(A).  Plan: extinguish(A).
    assert [(g.goal, g.counters) for g in best.goals] == [("not(onfire(a))", "onfire(a)")]
    burning = WORLD + ["onfire(a)"]
    result = plan(arsonist, burning, [best.goals[0].goal])
    assert list(result.actions) == ["putoutfire(a)"]
    assert validate(arsonist, burning, result.actions, [best.goals[0].goal]).ok


def test_a_fire_seen_on_a_clear_block_is_explained(arsonist):
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    assert "clear(c)" in start
    result = explain_now(arsonist, start, ["not(onfire(c))"], ["onfire(c)"])
    assert result.complete
    assert [e.assumptions() for e in result] == [["catchfire(c)@0"],
                                                 ["at_work(arsonist)", "lightonfire(arsonist,c)@0"]]


def test_table_1_meta_level(meta):
    trace = Problem.load(domains_root().parent / "meta" / "problems" / "impasse.pl").init
    # Expects a plan; observes none; symptom: impasse.
    result = explain_now(meta, trace, ["plan_found"], ["not(plan_found)"])
    assert result.symptoms == {(0, "not(plan_found)"): "impasse"}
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
    result = explain_now(meta, trace, ["plan_found"], ["not(plan_found)"], limit=5)
    assert [e.hypotheses for e in result] == [(("unattainable", 2),)]   # no planner to blame
    assert result[0].step_for("not(plan_found)").by == "dead_end"
    [goal] = result[0].goals
    fix = plan(meta, frozenset(trace) | {"unattainable"}, [goal.goal])
    assert list(fix.actions) == ["drop_goal"]


def test_one_fire_an_accident_ranks_first_an_arsonist_second(arsonist):
    result = explain(arsonist, [fire(0, "a")])
    assert [(e.assumptions(), e.cost) for e in result] == [
        (["catchfire(a)@0"], 2), (["at_work(firebug)", "lightonfire(firebug,a)@0"], 3)]
    assert [[g.goal for g in e.goals] for e in result] == [["not(onfire(a))"], ["not(free(firebug))"]]
    assert result[1].tree("onfire(a)") == ["onfire(a)   by the event lightonfire(firebug,a), cost 0",
                                           "  at_work(firebug)   hypothesis, cost 3"]


def test_fires_over_several_cycles_are_explained_by_one_arsonist(arsonist):
    result = explain(arsonist, [fire(3, "b"), fire(5, "c", AT_LARGE + ["onfire(b)"]), fire(8, "a")])
    best = result[0]
    assert best.hypotheses == (("at_work(firebug)", 3),)
    assert best.events == ((3, "lightonfire(firebug,b)", 0), (5, "lightonfire(firebug,c)", 0),
                           (8, "lightonfire(firebug,a)", 0))
    assert set(best.observations) == {(3, "onfire(b)"), (5, "onfire(c)"), (8, "onfire(a)")}
    assert [g.goal for g in best.goals] == ["not(free(firebug))"]
    assert best.cost == 3 < result[1].cost
    accidents = [e for e in result if not e.hypotheses]
    assert [e.cost for e in accidents] == [6]


def test_each_observation_is_explained_at_its_own_time(grid):
    """The walker is blown off c(2,1) in cycle 2 and back onto it in cycle 6: an old
    not(at(c(2,1))) and a new at(c(2,1)) are both explained, each by the state of its cycle."""
    statics = grid_statics(grid)
    history = [Episode(2, statics | {"at(c(2,1))"}, ("not(at(c(2,1)))", "at(c(2,2))")),
               Episode(6, statics | {"at(c(3,1))"}, ("not(at(c(3,1)))", "at(c(2,1))"))]
    result = explain(grid, history)
    assert result.complete
    assert result[0].events == ((2, "gust(c(2,1),c(2,2))", 1), (6, "gust(c(3,1),c(2,1))", 1))


def test_an_event_that_would_change_what_was_seen_unchanged_is_ruled_out(grid):
    statics = grid_statics(grid)
    # The walker is seen in c(2,2) as well as where it was: no gust moved it there.
    result = explain(grid, [Episode(4, statics | {"at(c(2,1))"}, ("at(c(2,2))",))])
    assert list(result) == [] and result.unexplained == [(4, "at(c(2,2))")]


def test_an_arsonist_in_custody_explains_no_fire(arsonist):
    result = explain(arsonist, [fire(1, "b", WORLD), fire(2, "a", WORLD)])
    assert [e.assumptions() for e in result] == [["catchfire(b)@1", "catchfire(a)@2"]]


def test_what_nothing_can_cause_is_named_and_the_rest_still_explained(arsonist):
    result = explain_now(arsonist, WORLD, [], ["holding(a)"])
    assert list(result) == [] and result.unexplained == [(0, "holding(a)")]
    result = explain_now(arsonist, WORLD, [], ["onfire(a)", "holding(b)"])
    assert result.unexplained == [(0, "holding(b)")] and not result.complete
    assert result[0].assumptions() == ["catchfire(a)@0"]
    assert result[0].observations == ((0, "onfire(a)"),)


RAIN = """
abducible(rain).
cause(rain_douses(X), neg(onfire(X))) :- block(X).
if(rain_douses(X), rain) :- block(X).
"""


def test_causal_rules_may_explain_too(domain_copy):
    folder = domain_copy("arsonist")
    (folder / "explain_rain.lp").write_text(RAIN)
    d = Domain.load(folder)
    [rain] = explain_now(d, WORLD + ["onfire(a)"], ["onfire(a)"], ["not(onfire(a))"])
    assert rain.hypotheses == (("rain", 1),)
    assert rain.step_for("not(onfire(a))").by == "rain_douses(a)"
    # Rain would douse b as well, which is still seen burning: it explains nothing here.
    result = explain_now(d, WORLD + ["onfire(a)", "onfire(b)"], [], ["not(onfire(a))"])
    assert list(result) == [] and result.unexplained == [(0, "not(onfire(a))")]


def test_a_planner_that_ran_out_of_time_is_too_slow(meta):
    trace = ["planner(htn)", "planner(asp)", "in_use(htn)", "timed_out(htn)", "alternative_planner"]
    result = explain_now(meta, trace, ["plan_found"], ["not(plan_found)"])
    assert [e.hypotheses for e in result] == [(("too_slow(htn)", 1),), (("flawed_behavior(htn)", 2),)]
    assert [g.goal for g in result[0].goals] == ["not(too_slow(htn))"]


def test_an_unexplained_discrepancy_is_missing_knowledge(meta):
    result = explain_now(meta, ["planner(htn)", "in_use(htn)"], ["discrepancy_explained"],
                         ["not(discrepancy_explained)"])
    assert result.symptoms == {(0, "not(discrepancy_explained)"): "unexplained"}
    assert [g.goal for g in result[0].goals] == ["not(missing_knowledge)"]


def test_goals_carry_the_priorities_the_agent_orders_by(arsonist):
    result = explain(arsonist, [fire(1, "b"), fire(2, "a")], limit=10)
    mixed = next(e for e in result if len({g.priority for g in e.goals}) == 2)
    assert [(g.goal, g.priority) for g in mixed.goals][0] == ("not(free(firebug))", 3)
    assert mixed.goals[1].priority == 2 and mixed.goals[1].goal.startswith("not(onfire(")


def test_what_is_grounded_is_what_was_seen_can_reach_and_it_is_kept(arsonist):
    # A fire on a grounds the events that could set it, not every block's; asked again,
    # or among a thousand more blocks, the program is the one already grounded.
    explainer = Explainer(arsonist)
    best = explainer.explain([fire(1, "a")])[0]
    [program] = explainer.programs()
    assert sorted(map(str, program.events)) == ["catchfire(a)", "lightonfire(firebug,a)"]
    many = AT_LARGE + [f"{p}(x{i})" for i in range(1000) for p in ("block", "ontable", "clear")]
    statics_grown = explainer.explain([fire(1, "a", many)])[0]
    assert sorted(map(str, explainer.programs()[-1].events)) == sorted(map(str, program.events))
    assert statics_grown.as_dict() == best.as_dict()
    explainer.explain([fire(1, "a")])
    assert len(explainer.programs()) == 2                  # both kept, none grounded again
    explainer.explain([fire(2, "b", AT_LARGE + ["onfire(a)"])])
    assert len(explainer.programs()) == 3


def test_explainers_of_a_remembering_domain_share_its_programs_whatever_its_parameters():
    """An experiment's runs each make an explainer: of the same files, the second grounds
    nothing, with other parameters too (a program is its facts grounded with the patterns,
    which read no parameter); a domain that does not remember does."""
    first, second, other = (Domain.load("arsonist") for _ in range(3))
    try:
        for d in (first, second, other):
            d.remember = True
        other.settings["fire_probability"] = 0.9
        question = [fire(1, "a"), fire(3, "b", AT_LARGE + ["onfire(a)"])]
        answers = [Explainer(d).explain(question) for d in (first, second, other)]
        assert answers[0] and all([e.as_dict() for e in a] == [e.as_dict() for e in answers[0]]
                                  for a in answers)
        one, two, three = (Explainer(d) for d in (first, second, other))
        assert [id(p) for p in one.programs()] == [id(p) for p in two.programs()] != []
        assert [id(p) for p in three.programs()] == [id(p) for p in one.programs()]
        first.remember = False
        assert Explainer(first).programs() == []
    finally:
        for d in (first, second, other):
            d.unload()


def test_same_question_same_answer(arsonist):
    first = explain(arsonist, [fire(1, "a"), fire(4, "b")], limit=10)
    again = explain(arsonist, [fire(1, "a"), fire(4, "b")], limit=10)
    assert [e.as_dict() for e in first] == [e.as_dict() for e in again]


# --- every event the world can apply, observed alone, is explained ------------------------

def grid_statics(grid) -> frozenset:
    start = Problem.load(domains_root() / "gridworld" / "problems" / "start.pl").init
    return frozenset(a for a in start if not a.startswith(("at(", "trapped")))


def applicable_events(domain, state) -> list[tuple[str, frozenset]]:
    """(event, state after it) for each ground event of the domain whose preconditions hold."""
    out = []
    for e in domain.ground_events(state):
        t = domain.apply_event(state, e["name"])
        if t.ok:
            out.append((e["name"], t.state))
    return out


def check_every_event_is_explained(domain, state: frozenset) -> int:
    explainer = Explainer(domain, 1)
    checked = 0
    for event, after in applicable_events(domain, state):
        gone, new = sorted(state - after), sorted(after - state)
        observed = tuple([f"not({a})" for a in gone] + new)
        result = explainer.explain([Episode(7, state, observed)], limit=5)
        assert result.complete, (event, observed, result.unexplained)
        assert any(e.events_at(7) == [event] or
                   apply_all(domain, state, e.events_at(7)) == after for e in result), event
        checked += 1
    return checked


def apply_all(domain, state, events):
    for e in events:
        state = domain.apply_event(state, e).state
    return state


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(burning=st.sets(st.sampled_from("abcd")), free=st.booleans(),
       stacked=st.sampled_from(["start", "flat"]))
def test_every_fire_the_world_can_set_is_explained(arsonist, burning, free, stacked):
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    state = set(start) - {"free(arsonist)"} | ({"free(arsonist)"} if free else set())
    if stacked == "flat":
        state -= {"on(b,a)", "on(d,b)", "clear(a)", "clear(b)"}
        state |= {"ontable(b)", "ontable(d)", "clear(a)", "clear(b)"}
    state |= {f"onfire({x})" for x in burning}
    assert check_every_event_is_explained(arsonist, frozenset(state)) == 2 * (4 - len(burning)) * free \
        + (4 - len(burning)) * (not free)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(x=st.integers(1, 6), y=st.integers(1, 6), trapped=st.booleans())
def test_every_gust_and_sinking_is_explained(grid, x, y, trapped):
    state = grid_statics(grid) | {f"at(c({x},{y}))"} | ({"trapped"} if trapped else set())
    assert check_every_event_is_explained(grid, frozenset(state)) >= (0 if trapped else 2)


# --- the command line ---------------------------------------------------------------

from conftest import midca   # noqa: E402

START = str(domains_root() / "arsonist" / "problems" / "start.pl")


def test_explain_prints_ranked_trees_and_goals(tmp_path):
    r = midca("explain", "arsonist", "--state", START, "--expect", "not(onfire(c))",
              "--observe", "onfire(c)", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[:10] == [
        "observed onfire(c): contradiction", "",
        "1. cost 2: catchfire(c)",
        "   onfire(c)   by the event catchfire(c), cost 2",
        "   goal not(onfire(c))   priority 2, counters onfire(c)", "",
        "2. cost 3: at_work(arsonist), lightonfire(arsonist,c)",
        "   onfire(c)   by the event lightonfire(arsonist,c), cost 0",
        "     at_work(arsonist)   hypothesis, cost 3",
        "   goal not(free(arsonist))   priority 3, counters at_work(arsonist)"]


def test_explain_json_with_a_history(tmp_path):
    history = tmp_path / "history.pl"
    history.write_text("% earlier cycles, oldest first: discrepancy(Cycle, Expected, Observed)\n"
                       "discrepancy(4, [not(onfire(a))], [onfire(a)]).\n")
    r = midca("explain", "arsonist", "--observe", "onfire(c)", "--history", str(history),
              "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert set(out) == {"explanations", "unexplained", "symptoms"}
    best = out["explanations"][0]
    assert best["hypotheses"] == ["at_work(arsonist)"]
    assert [(e["cycle"], e["event"]) for e in best["events"]] == [(4, "lightonfire(arsonist,a)"),
                                                                  (5, "lightonfire(arsonist,c)")]
    assert best["cost"] == 3 and best["goals"][0]["goal"] == "not(free(arsonist))"
    assert {"cycle": 5, "literal": "onfire(c)", "by": "lightonfire(arsonist,c)", "kind": "event",
            "from": ["at_work(arsonist)"]} in best["derivation"]


def test_explain_with_nothing_to_cause_it_exits_1(tmp_path):
    r = midca("explain", "arsonist", "--observe", "holding(a)", "--json", cwd=tmp_path)
    assert r.returncode == 1
    out = json.loads(r.stdout)
    assert out["explanations"] == [] and out["unexplained"] == [{"cycle": 0, "literal": "holding(a)"}]


def test_explain_bad_input_is_one_line(tmp_path):
    r = midca("explain", "arsonist", "--observe", "not(clear(c)", cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1 and "cannot be read" in r.stderr
    r = midca("explain", "arsonist", cwd=tmp_path)
    assert r.returncode == 2 and "nothing to explain" in r.stderr


def test_check_lints_explanation_patterns(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    (folder / "explain_extra.lp").write_text("abducible(meteor, 9).\n"
                                     "symptom(crater, neg(flat(X))) :- block(X).\n"
                                     "hit(X) :- not block(X).\n"
                                     "cause(fire_blocks(X), neg(clear(X))) :- block(X).\n"
                                     "if(fire_blocks(X), onfire(X)) :- block(X).\n")
    r = midca("check", str(folder), cwd=tmp_path)
    lines = r.stdout.splitlines()
    assert r.returncode == 1
    assert ("arsonist/explain_extra.lp:1: warning: abducible meteor/0 is used by no rule and is no event "
            "of the domain (no if/2 or requires/2 names it)") in lines
    assert ("arsonist/explain_extra.lp:2: warning: no rule or event can explain an observation of "
            "neg(flat/1) (no cause/2 or event has it as its effect)") in lines
    assert any(line.startswith("arsonist/explain_extra.lp:3: unsafe variables") for line in lines), lines
    assert ("arsonist/explain_extra.lp:4: warning: cause/2 claims neg(clear/1), which no event of the "
            "domain brings about: the domain's events say what changes the world") in lines


def test_check_names_an_event_no_pattern_can_assume(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    text = (folder / "explain.lp").read_text()
    (folder / "explain.lp").write_text(text.replace("abducible(catchfire(X), 2)", "% no accidents\nnone(X)"))
    r = midca("check", str(folder), cwd=tmp_path)
    assert any(line.startswith("arsonist/domain.pl:") and "event catchfire/1 is abducible in no "
               "pattern file" in line for line in r.stdout.splitlines()), r.stdout


def test_an_integrity_constraint_of_the_patterns_rules_explanations_out(domain_copy):
    folder = domain_copy("gridworld")
    d = Domain.load(folder)
    statics = grid_statics(d)
    trapped_at_3_2 = [Episode(3, statics | {"at(c(3,2))"}, ("trapped",))]
    assert explain(d, trapped_at_3_2)[0].events == ((3, "sink(c(3,2))", 1),)
    (folder / "explain_dry.lp").write_text("% c(3,2) is dry ground after all\n"
                                           "incompatible(trapped, at(c(3,2))).\n")
    d = Domain.load(folder)
    result = explain(d, trapped_at_3_2)
    assert list(result) == [] and result.unexplained == [(3, "trapped")]

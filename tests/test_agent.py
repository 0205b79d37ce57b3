"""The dual-cycle agent in the arsonist experiment, and its meta level."""
from __future__ import annotations

import json

import pytest

from midca.agent import Agent
from midca.memory import Memory
from midca.phases import Drop, OrderError, Score, check_order, object_phases

from conftest import midca

TOWER_PLANS = [["unstack(d,b)", "putdown(d)", "pickup(c)", "stack(c,b)"],
               ["pickup(d)", "stack(d,c)"],
               ["unstack(d,c)", "putdown(d)", "unstack(c,b)", "putdown(c)", "pickup(d)", "stack(d,b)"]]


def plans(agent):
    return [r.outputs["plan"] for r in agent.trace.records if r.phase == "plan" and "plan" in r.outputs]


@pytest.mark.parametrize("strategy", ["exogenous", "statistical", "gda"])
def test_without_fire_every_strategy_scores_the_best_possible(strategy):
    agent = Agent.for_scenario("arsonist", strategy=strategy, fire_prob=0.0, seed=0)
    summary = agent.run(75)
    assert (summary["score"], summary["towers"], summary["fires"]) == (35, 10, 0)
    assert plans(agent)[:3] == TOWER_PLANS
    assert summary["meta_actions"] == []


def test_statistical_goals_put_fires_out():
    agent = Agent.for_scenario("arsonist", strategy="statistical", fire_prob=0.5, seed=0)
    agent.run(20)
    formulated = [g for g in agent.memory.get("goals").log if g["op"] == "formulate"]
    fire = next(g for g in formulated if g["goal"][0].startswith("not(onfire("))
    assert "learned rule" in fire["reason"]
    burning = fire["goal"][0][len("not(onfire("):-2]
    assert [f"putoutfire({burning})"] in plans(agent)


def test_gda_catches_the_arsonist_first_and_the_fires_stop():
    agent = Agent.for_scenario("arsonist", strategy="gda", fire_prob=0.5, seed=0)
    summary = agent.run(75)
    log = agent.memory.get("goals").log
    catch = next(g for g in log if g["op"] == "formulate" and g["goal"] == ["not(free(arsonist))"])
    assert "at_work(arsonist)" in catch["reason"]
    selected = next(g for g in log if g["op"] == "select" and g["cycle"] >= catch["cycle"])
    assert selected["goal"] == ["not(free(arsonist))"]                       # before any tower
    caught = next(g for g in log if g["op"] == "achieve" and g["goal"] == ["not(free(arsonist))"])
    assert ["searchfor(arsonist,attic)", "searchfor(arsonist,barn)", "searchfor(arsonist,cellar)",
            "searchfor(arsonist,shed)", "apprehend(arsonist)"] in plans(agent)
    assert all(cycle <= caught["cycle"] for cycle, _ in agent.world.events)    # no fire after
    ignoring = Agent.for_scenario("arsonist", strategy="exogenous", fire_prob=0.5, seed=0).run(75)
    assert summary["score"] > ignoring["score"] + 5


def test_the_strategies_rank_as_in_the_paper():
    scores = {s: sum(Agent.for_scenario("arsonist", strategy=s, fire_prob=0.5, seed=seed, meta=False)
                     .run(75)["score"] for seed in range(3))
              for s in ("exogenous", "statistical", "gda")}
    assert scores["exogenous"] < scores["statistical"] < scores["gda"]


def test_the_same_seed_gives_the_same_trace(tmp_path):
    def trace(seed):
        path = tmp_path / f"t{seed}.jsonl"
        with path.open("w") as out:
            Agent.for_scenario("arsonist", fire_prob=0.4, seed=seed, trace_out=out).run(40)
        return path.read_text()
    first = trace(7)
    assert first == trace(7)
    assert first != trace(8)
    records = [json.loads(line) for line in first.splitlines()]
    assert [r["index"] for r in records] == list(range(len(records)))
    assert {r["level"] for r in records} == {"object", "meta"}


def test_the_broken_planner_is_replaced_and_the_agent_goes_on():
    agent = Agent.for_scenario("broken-planner", strategy="gda", fire_prob=0.0, seed=0)
    summary = agent.run(75)
    impasse = next(r for r in agent.trace.records if r.phase == "plan" and "impasse" in r.outputs)
    assert impasse.outputs["planner"] == "htn" and impasse.cycle == 1
    meta = [r for r in agent.trace.records if r.level == "meta" and r.phase == "interpret"]
    assert meta[0].outputs["anomalies"] == ["not(plan_found)"]
    assert meta[0].outputs["explanation"] == ["flawed_behavior(htn)"]
    assert summary["meta_actions"] == [{"cycle": 1, "action": "replace(htn,asp)",
                                        "for": ["not(flawed_behavior(htn))"]}]
    assert summary["planner"] == "asp" and summary["cycles"] == 75
    assert summary["towers"] >= 8 and summary["score"] >= 25                 # it kept running


def test_without_the_meta_level_the_broken_planner_stays_stuck():
    summary = Agent.for_scenario("broken-planner", fire_prob=0.0, seed=0, meta=False).run(30)
    assert (summary["score"], summary["towers"], summary["meta_actions"]) == (0, 0, [])


def test_an_order_a_phase_depends_on_is_checked():
    phases = object_phases()
    check_order(phases)
    i, j = next(i for i, p in enumerate(phases) if isinstance(p, Score)), \
        next(j for j, p in enumerate(phases) if isinstance(p, Drop))
    phases[i], phases[j] = phases[j], phases[i]
    with pytest.raises(OrderError, match="phase drop must come after score"):
        check_order(phases)


def test_a_phase_sees_only_the_keys_it_declared():
    memory = Memory()
    view = memory.view(reads=["state"], writes=["plan"])
    view.set("plan", ["pickup(a)"])
    with pytest.raises(PermissionError, match="'score'"):
        view.get("score")
    with pytest.raises(PermissionError, match="'state'"):
        view.set("state", frozenset())
    with pytest.raises(KeyError, match="unknown memory key 'stat'"):
        memory.get("stat")


def test_run_json_summary(tmp_path):
    r = midca("run", "--strategy", "exogenous", "--fire-prob", "0", "--cycles", "20", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert {"score", "towers", "fires", "cycles", "goals", "meta_actions"} <= set(out)
    assert (out["score"], out["cycles"]) == (7, 20)


def test_run_default_prints_a_summary_and_writes_a_trace(tmp_path):
    r = midca("run", "--trace", "run.jsonl", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("arsonist: 75 cycles, strategy gda, fire probability 0.3, seed 0, meta level on")
    assert "formulate not(" in r.stdout
    assert (tmp_path / "run.jsonl").read_text().count("\n") > 75
    again = midca("run", "--trace", "run.jsonl", cwd=tmp_path)
    assert again.returncode == 2 and "exists" in again.stderr


def test_scenario_is_another_name_for_domain(tmp_path):
    runs = [midca("run", option, "broken-planner", "--cycles", "12", "--fire-prob", "0", "--json", cwd=tmp_path)
            for option in ("--scenario", "--domain")]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert json.loads(runs[0].stdout) == json.loads(runs[1].stdout)
    assert json.loads(runs[0].stdout)["meta_actions"]          # the scenario's own behaviour


def test_run_bad_options_are_one_line(tmp_path):
    r = midca("run", "--fire-prob", "2", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.strip() == "midca run: --fire-prob must be between 0 and 1"
    r = midca("run", "--scenario", "nosuch", cwd=tmp_path)
    assert r.returncode == 2 and "unknown domain 'nosuch'" in r.stderr


def test_a_planner_out_of_time_is_found_too_slow_and_replaced():
    from midca.planners import Limits
    agent = Agent.for_scenario("arsonist", strategy="gda", fire_prob=0.0, seed=0)
    agent.ctx.planner_limits = Limits(max_nodes=3)          # far too few for any tower
    summary = agent.run(10)
    meta = next(r for r in agent.trace.records if r.level == "meta" and r.phase == "interpret")
    assert meta.outputs["explanation"] == ["too_slow(htn)"]
    assert summary["meta_actions"][0]["action"] == "replace(htn,asp)"
    assert summary["meta_actions"][0]["for"] == ["not(too_slow(htn))"]
    assert summary["score"] == 4                            # two towers by cycle 10, as always


def test_a_discrepancy_nothing_explains_is_noticed_by_the_meta_level():
    agent = Agent.for_scenario("arsonist", strategy="gda", fire_prob=0.0, seed=0)
    agent.run(2)
    agent.world.change(add=["searched(arsonist,barn)"])      # nothing in the patterns causes it
    agent.run(1)
    meta = [r for r in agent.trace.records if r.level == "meta" and r.phase == "interpret"]
    assert meta[-1].outputs["anomalies"] == ["not(discrepancy_explained)"]
    assert meta[-1].outputs["explanation"] == ["missing_knowledge"]
    assert meta[-1].outputs["goals"] == ["not(missing_knowledge)"]


def stall_on_an_unreachable_goal(agent):
    """Select on(a,d), which no plan reaches, in Intend records for longer than the meta
    level lets a goal go without progress; the goal graph."""
    from midca.meta import PURSUED_TOO_LONG
    from midca.trace import Record
    graph = agent.memory.get("goals")
    graph.formulate(("on(a,d)",), 1, "exogenous", "a roofed base", 0)
    agent.memory.set("current", ("on(a,d)",))
    for cycle in range(1, PURSUED_TOO_LONG + 3):
        agent.metalevel.after_phase(Record(cycle, cycle, "object", "intend", {}, {"selected": ["on(a,d)"]}))
    return graph


def test_a_goal_pursued_too_long_is_given_up():
    agent = Agent.for_scenario("arsonist", fire_prob=0.0, seed=0)
    graph = stall_on_an_unreachable_goal(agent)
    assert agent.metalevel.actions[-1]["action"] == "drop_goal"
    dropped = [g for g in graph.log if g["op"] == "drop"]
    assert dropped[-1]["goal"] == ["on(a,d)"] and "unattainable" in dropped[-1]["reason"]


def test_a_stalled_goal_with_a_weaker_one_is_transformed(domain_copy):
    folder = domain_copy("arsonist")
    (folder / "weaker.pl").write_text("% a roof on a block will do when the roof cannot go on a roof\n"
                                      "weaker_goal([on(a,d)], [on(d,a)]).\n")
    from midca.domain import Domain, Problem
    from midca.world import SimWorld
    d = Domain.load(folder)
    agent = Agent(d, SimWorld(d, Problem.load(folder / "problems" / "start.pl").init, 0))
    graph = stall_on_an_unreachable_goal(agent)
    assert agent.metalevel.actions[-1]["action"] == "transform_goal"
    change = [g for g in graph.log if g["op"] == "change"][-1]
    assert change["goal"] == ["on(d,a)"] and change["reason"].startswith("from on(a,d):")
    assert agent.memory.get("current") == ("on(d,a)",)


def test_a_goal_no_planner_reaches_is_given_up_after_each_planner_tried_once():
    agent = Agent.for_scenario("arsonist", strategy="exogenous", fire_prob=0.0, seed=0)
    agent.memory.get("goals").formulate(("on(a,d)",), 9, "exogenous", "a block on the roof", 0)
    agent.run(3)
    actions = [(m["cycle"], m["action"]) for m in agent.metalevel.actions]
    # The HTN planner is blamed first; when the ASP planner fails too, the goal is.
    assert actions == [(1, "replace(htn,asp)"), (2, "drop_goal")]
    dropped = [g for g in agent.memory.get("goals").log if g["op"] == "drop"]
    assert dropped[0]["goal"] == ["on(a,d)"] and dropped[0]["cycle"] == 2


def test_a_user_adds_a_phase_of_their_own():
    from midca.phases import Phase

    class Count(Phase):
        """Counts the actions sent so far; must come after Act."""
        name, reads, writes, after = "count", ("actions",), (), ("act",)

        def run(self, mem, ctx):
            return {"sent": len(mem.get("actions") or [])}

    from midca.domain import Domain, Problem, domains_root
    from midca.world import SimWorld
    d = Domain.load("arsonist")
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    agent = Agent(d, SimWorld(d, start, 0), phases=object_phases() + [Count()])
    agent.run(5)
    counts = [r.outputs["sent"] for r in agent.trace.records if r.phase == "count"]
    assert counts == [1, 2, 3, 4, 4]                 # cycle 5 only notices the tower
    with pytest.raises(OrderError, match="phase count must come after act"):
        Agent(d, SimWorld(d, start, 0), phases=[Count()] + object_phases())

"""The dual-cycle agent: the arsonist experiment, a windy grid, and the meta level."""
from __future__ import annotations

import json

import pytest

from midca.cycle.agent import Agent
from midca.cycle.memory import Memory
from midca.cycle.object import object_phases
from midca.cycle.object.evaluate import Evaluate
from midca.cycle.object.intend import Intend
from midca.cycle.phase import OrderError, Phase, check_order
from midca.errors import UnknownName, UsageError
from midca.logic.domain import Domain, Problem, domains_root
from midca.logic.vocabulary import Vocabulary

from conftest import edit, line_of, midca

TOWER_PLANS = [["unstack(d,b)", "putdown(d)", "pickup(c)", "stack(c,b)"],
               ["pickup(d)", "stack(d,c)"],
               ["unstack(d,c)", "putdown(d)", "unstack(c,b)", "putdown(c)", "pickup(d)", "stack(d,b)"]]
NO_FIRE = {"fire_probability": 0}


def plans(agent):
    return [r.outputs["plan"] for r in agent.trace.records if r.phase == "plan" and "plan" in r.outputs]


def arsonist(strategy=None, p=0.0, seed=0, **kw) -> Agent:
    return Agent.for_domain("arsonist", strategy, seed, settings={"fire_probability": p}, **kw)


@pytest.mark.parametrize("strategy", ["exogenous", "statistical", "gda"])
def test_without_fire_every_strategy_scores_the_best_possible(strategy):
    agent = arsonist(strategy)
    summary = agent.run(75)
    assert (summary["score"], summary["towers"], summary["fires"]) == (35, 10, 0)
    assert plans(agent)[:3] == TOWER_PLANS
    assert summary["meta_actions"] == [] and summary["events"] == []


def test_statistical_goals_put_fires_out():
    agent = arsonist("statistical", 0.5)
    agent.run(20)
    formulated = [g for g in agent.memory.get("goals").log if g["op"] == "formulate"]
    put_out = next(g for g in formulated if g["goal"][0].startswith("not(onfire("))
    assert "learned rule" in put_out["reason"]
    burning = put_out["goal"][0][len("not(onfire("):-2]
    assert [f"putoutfire({burning})"] in plans(agent)


def test_gda_catches_the_arsonist_first_and_the_fires_stop():
    agent = arsonist("gda", 0.5)
    summary = agent.run(75)
    log = agent.memory.get("goals").log
    catch = next(g for g in log if g["op"] == "formulate" and g["goal"] == ["not(free(arsonist))"])
    assert "at_work(arsonist)" in catch["reason"]
    selected = next(g for g in log if g["op"] == "select" and g["cycle"] >= catch["cycle"])
    assert selected["goal"] == ["not(free(arsonist))"]                       # before any tower
    caught = next(g for g in log if g["op"] == "achieve" and g["goal"] == ["not(free(arsonist))"])
    assert ["searchfor(arsonist,attic)", "searchfor(arsonist,barn)", "searchfor(arsonist,cellar)",
            "searchfor(arsonist,shed)", "apprehend(arsonist)"] in plans(agent)
    assert all(e["cycle"] <= caught["cycle"] for e in summary["events"])     # no fire after
    ignoring = arsonist("exogenous", 0.5).run(75)
    assert summary["score"] > ignoring["score"] + 5


def test_the_strategies_rank_as_in_the_paper():
    scores = {s: sum(arsonist(s, 0.5, seed, meta=False).run(75)["score"] for seed in range(3))
              for s in ("exogenous", "statistical", "gda")}
    assert scores["exogenous"] < scores["statistical"] < scores["gda"]


def test_the_world_s_events_are_recorded_with_their_effects():
    agent = arsonist("exogenous", 0.5)
    summary = agent.run(30)
    assert summary["events"] and summary["fires"] == len(summary["events"])
    first = summary["events"][0]
    assert first["event"].startswith("lightonfire(arsonist,") and first["del"] == []
    assert first["add"] == [f"onfire({first['event'][len('lightonfire(arsonist,'):-1]})"]
    simulated = [e for r in agent.trace.records if r.phase == "simulate" for e in r.outputs["events"]]
    assert simulated == summary["events"]


def test_fires_first_explained_as_accidents_are_seen_as_arson_once_they_repeat():
    agent = arsonist("gda", 0.5)
    agent.run(40)
    fires = [e for e in agent.world.events]
    interprets = [r.outputs for r in agent.trace.records if r.phase == "interpret"
                  and r.level == "object" and r.outputs.get("explanation")]
    assert interprets[0]["explanation"]["events"] == [[fires[0].cycle, f"catchfire({fires[0].event[-2]})"]]
    later = interprets[1]["explanation"]
    assert later["hypotheses"] == ["at_work(arsonist)"]
    assert later["events"] == [[h.cycle, h.event] for h in fires[:2]]


def test_the_same_seed_gives_the_same_trace(tmp_path):
    def trace(seed):
        path = tmp_path / f"t{seed}.jsonl"
        with path.open("w") as out:
            arsonist(p=0.4, seed=seed, trace_out=out).run(40)
        return path.read_text()
    first = trace(7)
    assert first == trace(7)
    assert first != trace(8)
    records = [json.loads(line) for line in first.splitlines()]
    assert [r["index"] for r in records] == list(range(len(records)))
    assert {r["level"] for r in records} == {"object", "meta"}
    assert {r["phase"] for r in records if r["level"] == "meta"} >= {"monitor"}


def test_the_broken_planner_is_replaced_and_the_agent_goes_on():
    agent = Agent.for_domain("broken-planner", "gda", settings=NO_FIRE)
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
    summary = Agent.for_domain("broken-planner", meta=False, settings=NO_FIRE).run(30)
    assert (summary["score"], summary["towers"], summary["meta_actions"]) == (0, 0, [])


def test_an_order_a_phase_depends_on_is_checked():
    phases = object_phases()
    check_order(phases)
    i, j = next(i for i, p in enumerate(phases) if isinstance(p, Evaluate)), \
        next(j for j, p in enumerate(phases) if isinstance(p, Intend))
    phases[i], phases[j] = phases[j], phases[i]
    with pytest.raises(OrderError, match="phase intend must come after evaluate"):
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


def test_parameters_are_set_by_name_and_checked_against_their_type():
    agent = arsonist(p=0.5)
    assert agent.params["fire_probability"] == 0.5 and agent.params["patience"] == 25
    with pytest.raises(UsageError, match=r"unknown parameter 'fire_prob'; known: fire_probability, history, patience"):
        Agent.for_domain("arsonist", settings={"fire_prob": 0.5})
    with pytest.raises(UsageError, match=r"fire_probability=2: Type error: `between\(0.0,1.0\)' expected"):
        Agent.for_domain("arsonist", settings={"fire_probability": "2"})
    with pytest.raises(UnknownName, match="unknown strategy 'greedy'; known: exogenous, statistical, gda"):
        Agent.for_domain("arsonist", "greedy")


def test_the_run_summary_has_the_domain_s_counters_and_the_world_s_events(tmp_path):
    r = midca("run", "--strategy", "exogenous", "--set", "fire_probability=0", "--cycles", "20",
              "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert {"score", "towers", "fires", "cycles", "goals", "meta_actions", "events"} <= set(out)
    assert (out["score"], out["cycles"], out["counters"]) == (7, 20, ["towers", "fires"])
    grid = json.loads(midca("run", "--domain", "gridworld", "--cycles", "30", "--json", cwd=tmp_path).stdout)
    assert grid["counters"] == ["visits", "gusts", "sinkings"] and "towers" not in grid
    assert grid["gusts"] == sum(e["event"].startswith("gust(") for e in grid["events"]) > 0


def test_run_default_prints_a_summary_and_writes_a_trace(tmp_path):
    r = midca("run", "--trace", "run.jsonl", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "arsonist: 75 cycles, strategy gda, seed 0, meta level on"
    assert lines[1] == "parameters: fire_probability=0.3, patience=25, history=10"
    assert "formulate not(" in r.stdout
    assert (tmp_path / "run.jsonl").read_text().count("\n") > 75
    again = midca("run", "--trace", "run.jsonl", cwd=tmp_path)
    assert again.returncode == 2 and "exists" in again.stderr


def test_scenario_is_another_name_for_domain(tmp_path):
    runs = [midca("run", option, "broken-planner", "--cycles", "12", "--set", "fire_probability=0",
                  "--json", cwd=tmp_path) for option in ("--domain", "--scenario")]
    assert all(r.returncode == 0 for r in runs), [r.stderr for r in runs]
    assert runs[0].stdout == runs[1].stdout


def test_run_bad_options_are_one_line(tmp_path):
    r = midca("run", "--set", "fire_probability=2", cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1
    assert r.stderr.startswith("midca run: fire_probability=2: Type error: `between(0.0,1.0)' expected")
    r = midca("run", "--set", "fire_prob=0.5", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.strip() == ("midca run: unknown parameter 'fire_prob'; "
                                                      "known: fire_probability, history, patience")
    r = midca("run", "--set", "fire_probability", cwd=tmp_path)
    assert r.returncode == 2 and "write NAME=VALUE" in r.stderr
    r = midca("run", "--domain", "nosuch", cwd=tmp_path)
    assert r.returncode == 2 and "unknown domain 'nosuch'" in r.stderr


def test_a_planner_out_of_search_nodes_is_found_too_slow_and_replaced():
    from midca.planners import Limits
    agent = arsonist("gda")
    agent.ctx.planner_limits = Limits(max_nodes=3)          # far too few for any tower
    summary = agent.run(10)
    meta = next(r for r in agent.trace.records if r.level == "meta" and r.phase == "interpret")
    assert meta.outputs["explanation"] == ["too_slow(htn)"]
    assert summary["meta_actions"][0]["action"] == "replace(htn,asp)"
    assert summary["meta_actions"][0]["for"] == ["not(too_slow(htn))"]
    assert summary["score"] == 4                            # two towers by cycle 10, as always


def test_what_no_pattern_explains_is_set_aside_and_the_rest_still_answered():
    agent = arsonist("gda")
    agent.run(2)
    # Nothing in the patterns causes searched(...); a fire is explained as ever.
    agent.world.change(add=["searched(arsonist,barn)", "onfire(c)"])
    agent.run(1)
    interpret = [r for r in agent.trace.records if r.level == "object" and r.phase == "interpret"][-1]
    assert interpret.outputs["unexplained"] == [[3, "searched(arsonist,barn)"]]
    assert any(f["goal"] == ["not(onfire(c))"] for f in interpret.outputs["formulated"])
    meta = [r for r in agent.trace.records if r.level == "meta" and r.phase == "interpret"]
    assert meta[-1].outputs["anomalies"] == ["not(discrepancy_explained)"]
    assert meta[-1].outputs["explanation"] == ["missing_knowledge"]
    summary = agent.summary()
    assert summary["meta_actions"][-1]["action"] == "set_aside"
    assert summary["unexplained"] == [[3, "searched(arsonist,barn)"]]
    assert all("searched(arsonist,barn)" not in e.observed for e in agent.memory.get("history"))


def test_a_goal_that_makes_no_progress_is_given_up():
    # A gust every cycle: the walker's plan never goes as planned.
    agent = Agent.for_domain("gridworld", "gda", settings={"wind_probability": 1.0, "patience": 5})
    summary = agent.run(12)
    [drop] = [m for m in summary["meta_actions"] if m["action"] == "drop_goal"][:1]
    assert drop["for"] == ["not(unattainable)"]
    dropped = next(g for g in summary["goals"] if g["op"] == "drop")
    assert dropped["goal"] == ["at(c(6,6))"] and "unattainable" in dropped["reason"]
    assert dropped["cycle"] == drop["cycle"] >= 5


def test_a_long_plan_that_goes_as_planned_is_never_stalled():
    # Ten moves to the far corner, with a patience of three cycles: progress is the plan
    # advancing, not a count of cycles.
    agent = Agent.for_domain("gridworld", "gda", settings={"wind_probability": 0, "patience": 3,
                                                           "quicksand_probability": 0})
    summary = agent.run(12)
    assert summary["meta_actions"] == []
    assert next(g for g in summary["goals"] if g["op"] == "achieve")["goal"] == ["at(c(6,6))"]


def test_a_goal_that_stalls_with_a_weaker_one_is_transformed(domain_copy):
    folder = domain_copy("gridworld")
    (folder / "weaker.pl").write_text("% next to the corner will do, when the corner cannot be had\n"
                                      "weaker_goal([at(c(6,6))], [at(c(5,5))]).\n")
    agent = Agent.for_domain(folder, "gda", settings={"wind_probability": 1.0, "patience": 5})
    summary = agent.run(12)
    assert summary["meta_actions"][0]["action"] == "transform_goal"
    change = next(g for g in summary["goals"] if g["op"] == "change")
    assert change["goal"] == ["at(c(5,5))"] and change["reason"].startswith("from at(c(6,6)):")


def test_a_weaker_goal_rule_that_raises_is_one_line_naming_it(domain_copy, tmp_path):
    folder = domain_copy("gridworld")
    (folder / "weaker.pl").write_text("% a rule that raises when the meta level asks it\n"
                                      "weaker_goal(_, W) :- W is foo + 1.\n")
    r = midca("run", "--domain", str(folder), "--cycles", "12", "--set", "wind_probability=1.0",
              "--set", "patience=5", cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    [line] = r.stderr.splitlines()
    assert line.startswith(f"domain gridworld: weaker_goal/2 at {folder / 'weaker.pl'}:2 raised an error: ")


def test_a_goal_no_planner_reaches_is_given_up_after_each_planner_tried_once():
    agent = arsonist("exogenous")
    agent.memory.get("goals").formulate(("on(a,d)",), 9, "exogenous", "a block on the roof", 0)
    agent.run(3)
    actions = [(m["cycle"], m["action"]) for m in agent.summary()["meta_actions"]]
    # The HTN planner is blamed first; when the ASP planner fails too, the goal is.
    assert actions == [(1, "replace(htn,asp)"), (2, "drop_goal")]
    dropped = [g for g in agent.memory.get("goals").log if g["op"] == "drop"]
    assert dropped[0]["goal"] == ["on(a,d)"] and dropped[0]["cycle"] == 2


def test_a_user_adds_a_phase_of_their_own():
    class Count(Phase):
        """Counts the actions sent so far; must come after Act."""
        name, reads, writes, after = "count", ("actions",), (), ("act",)

        def run(self, mem, ctx):
            return {"sent": len(mem.get("actions") or [])}

    from midca.cycle.world import SimWorld
    d = Domain.load("arsonist")
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    agent = Agent(d, SimWorld(d, start, 0), phases=object_phases() + [Count()])
    agent.run(5)
    counts = [r.outputs["sent"] for r in agent.trace.records if r.phase == "count"]
    assert counts == [1, 2, 3, 4, 4]                 # cycle 5 only notices the tower
    with pytest.raises(OrderError, match="phase count must come after act"):
        Agent(d, SimWorld(d, start, 0), phases=[Count()] + object_phases())


def test_a_user_replaces_a_meta_phase():
    from midca.cycle.meta import meta_phases
    from midca.cycle.meta.control import Control

    class Veto(Control):
        """Carries out no meta plan: the meta level only watches."""
        def run(self, mem, ctx):
            return {"vetoed": list(mem.get("meta_plan") or [])} if mem.get("meta_plan") else None

    phases = [p if p.name != "control" else Veto() for p in meta_phases()]
    agent = Agent.for_domain("broken-planner", settings=NO_FIRE)
    agent.meta_phases = phases
    summary = agent.run(2)
    assert summary["meta_actions"] == [] and summary["planner"] == "htn"
    assert any(r.outputs.get("vetoed") == ["replace(htn,asp)"] for r in agent.trace.records
               if r.phase == "control")


def test_with_no_history_each_fire_is_taken_for_an_accident():
    agent = Agent.for_domain("arsonist", "gda", settings={"fire_probability": 0.5, "history": 1})
    agent.run(30)
    explanations = [r.outputs["explanation"] for r in agent.trace.records
                    if r.phase == "interpret" and r.level == "object" and "explanation" in r.outputs]
    assert len(explanations) >= 2
    assert all(e["hypotheses"] == [] and len(e["cycles"]) == 1 for e in explanations)
    assert all(event.startswith("catchfire(") for e in explanations for _, event in e["events"])


def test_an_error_in_a_domain_s_own_rule_is_one_line_naming_the_rule(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    (folder / "aa_bad.pl").write_text("% read first: a value that raises\n"
                                   "goal_value(_, V) :- V is 1 / 0.\n")
    r = midca("run", "--domain", str(folder), "--cycles", "10", cwd=tmp_path)
    assert r.returncode == 1 and len(r.stderr.splitlines()) == 1, r.stderr
    assert r.stderr.startswith(f"domain arsonist: goal_value/2 at {folder / 'aa_bad.pl'}:2 raised an error: ")
    assert "zero_divisor" in r.stderr


@pytest.mark.parametrize("file, old, new, says", [
    ("agent.pl", "goal_priority(_, 1).", "goal_priority(_, high).",
     "goal_priority/2 at {file}:{line} answered high where an integer was expected"),
    ("agent.pl", "    ;   Points = 0\n", "    ;   Points = lots\n",
     "goal_value/2 at {file}:{line} answered lots where a number was expected"),
    ("agent.pl", "scheduled_goal(1, [on(c, b)]).", "scheduled_goal(1, on(c, b)).",
     "scheduled_goal/2 at {file}:{line} answered on(c,b) where a list of literals was expected"),
    ("agent.pl", "goal_priority(_, 1).", "goal_priority(G, P) :- goal_priority(G, P).",
     "goal_priority/2 at {file}:{line} did not answer within 10,000,000 inferences"),
])
def test_a_bad_answer_or_an_endless_rule_of_a_domain_names_the_rule_and_its_line(
        domain_copy, tmp_path, file, old, new, says):
    """What the cycle asks a domain is checked: the wrong kind of answer, or a rule that
    never ends, is one line naming the rule's file and line (exit 1), not a raw error or a hang."""
    folder = domain_copy("arsonist")
    edit(folder / file, (old, new))
    name = says.split("/")[0]
    line = line_of(folder / file, rf"^{name}\(")
    r = midca("run", "--domain", str(folder), "--cycles", "20", "--set", "fire_probability=0.9",
              cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    assert r.stderr.splitlines() == [f"domain arsonist: " + says.format(file=folder / file, line=line)
                                     + ("" if "inferences" not in says else " (a rule that never ends?)")]


def test_a_goal_or_a_drawing_whose_rule_never_ends_is_one_line_not_a_hang(domain_copy, tmp_path):
    """The state's questions (does a goal's literal hold?) and its drawing (stacks/1) run a
    domain's rules as the cycle's own questions do: bounded, named, one line (exit 1)."""
    folder = domain_copy("arsonist")
    edit(folder / "agent.pl", ("scheduled_goal(1, [on(c, b)]).", "scheduled_goal(1, [on(c, b), ready])."))
    with open(folder / "agent.pl", "a") as f:
        f.write("ready :- ready.\n")
    r = midca("run", "--domain", str(folder), "--cycles", "5", cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    assert r.stderr.splitlines() == [
        "domain arsonist: the rules asked whether ready holds did not answer within "
        "10,000,000 inferences (a rule that never ends?)"]
    folder = domain_copy("blocksworld")
    edit(folder / "domain.pl", ("stacks(Stacks) :-\n", "stacks(Stacks) :- stacks(Stacks).\nold_stacks(Stacks) :-\n"))
    r = midca("plan", str(folder), str(folder / "problems" / "sussman.pl"), cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    line = line_of(folder / "domain.pl", r"^stacks\(")
    assert r.stderr.splitlines() == [
        f"domain blocksworld: stacks/1 at {folder / 'domain.pl'}:{line} did not answer within "
        "10,000,000 inferences (a rule that never ends?)"]


def test_agents_closed_one_after_another_leave_no_prolog_modules_piling_up():
    # A closed agent's modules are kept, emptied, for the next load of the same files
    # (midca/logic/domain.py): one after another, agents take them back.
    from midca.logic import prolog
    count = "aggregate_all(count, (current_module(_M), sub_atom(_M, 0, _, _, midca_domain_)), N)"
    with arsonist(seed=0) as agent:
        agent.run(2)
    after_one = prolog.once(count)["N"]
    for seed in range(1, 4):
        with arsonist(seed=seed) as agent:
            agent.run(2)
    assert prolog.once(count)["N"] == after_one


def test_a_domain_declares_a_strategy_of_its_own(domain_copy):
    folder = domain_copy("gridworld")
    (folder / "strategies.pl").write_text("strategy(cautious, [exogenous, learned, explanation]).\n"
                                          "default_strategy(cautious).\n")
    calm = {"wind_probability": 0, "quicksand_probability": 0}

    def sources_after_a_trap(strategy):
        agent = Agent.for_domain(folder, strategy, settings=calm)
        agent.run(2)
        agent.world.change(add=["trapped"])               # the walker is stuck, somehow
        agent.run(1)
        return agent.strategy, {g["source"] for r in agent.trace.records
                                if r.phase == "interpret" and r.level == "object"
                                for g in r.outputs["formulated"] if g["goal"] == ["not(trapped)"]}
    assert sources_after_a_trap(None) == ("cautious", {"learned rule"})   # the domain's default
    assert sources_after_a_trap("gda") == ("gda", set())                 # no learned rules in gda
    with pytest.raises(UnknownName, match="known: exogenous, statistical, gda, cautious"):
        Agent.for_domain(folder, "greedy")


def test_the_problem_picks_the_start_and_its_goal_is_given_when_nothing_is_scheduled(domain_copy, tmp_path):
    folder = domain_copy("gridworld")
    edit(folder / "agent.pl", ("scheduled_goal(N, [at(C)]) :- corner(N, C).", ""))
    start = (folder / "problems" / "start.pl").read_text()
    near = tmp_path / "near.pl"
    near.write_text(start.replace("at(c(1,1))", "at(c(5,6))").replace("goal([at(c(6,6))]).",
                                                                      "goal([at(c(6,5))])."))
    agent = Agent.for_domain(folder, settings={"wind_probability": 0, "quicksand_probability": 0},
                             problem=near)
    summary = agent.run(5)
    first = summary["goals"][0]
    assert (first["op"], first["goal"], first["reason"]) == ("formulate", ["at(c(6,5))"],
                                                             "schedule: scheduled goal 1")
    assert [g["goal"] for g in summary["goals"] if g["op"] == "achieve"] == [["at(c(6,5))"]]
    assert summary["score"] == 1 and summary["visits"] == 1


def test_the_events_of_a_cycle_happen_together_from_the_state_it_began_in():
    from midca.cycle.world import SimWorld
    grid = Domain.load("gridworld")
    start = Problem.load(domains_root() / "gridworld" / "problems" / "start.pl").init
    on_sand = (start - {"at(c(1,1))"}) | {"at(c(3,2))"}              # c(3,2) is quicksand
    world = SimWorld(grid, on_sand, seed=0)
    Vocabulary(grid).set_parameter("wind_probability", 1.0)
    Vocabulary(grid).set_parameter("quicksand_probability", 1.0)
    happened = world.happen(1)
    assert [h.event.split("(")[0] for h in happened] == ["sink", "gust"]
    gust = happened[1]
    assert gust.deletes == ("at(c(3,2))",)        # the gust saw the walker free: the sinking had not yet
    assert "trapped" in world.state and gust.adds[0] in world.state and "at(c(3,2))" not in world.state


def test_remembered_answers_give_the_same_runs_as_asking_prolog_every_time(tmp_path):
    # The agent remembers γ, unmet goals, the world's chances and plans by state, across
    # runs in one process; a run with other parameters must not be given their answers.
    import io

    def trace(p, seed, remember):
        out = io.StringIO()
        agent = arsonist(p=p, seed=seed, trace_out=out)
        agent.domain.remember = remember
        agent.run(40)
        return out.getvalue()
    asked = {(p, seed): trace(p, seed, False) for p, seed in ((0.9, 3), (0.1, 3), (0.5, 4))}
    for (p, seed), text in asked.items():
        assert trace(p, seed, True) == text
    assert trace(0.1, 3, True) == asked[0.1, 3]          # answered from what was remembered
    assert asked[0.9, 3] != asked[0.1, 3]

"""The `midca` command as a user runs it: from any folder, with exit codes that mean something."""
from __future__ import annotations

import json
import os
import re
import subprocess

import pytest

from midca.logic.domain import domains_root

from conftest import MIDCA, edit, line_of, midca

SUSSMAN = str(domains_root() / "blocksworld" / "problems" / "sussman.pl")


def test_version_and_help_name_every_verb_with_an_example(tmp_path):
    r = midca("--version", cwd=tmp_path)
    assert r.returncode == 0 and re.fullmatch(r"midca \d+\.\d+\.\d+\n", r.stdout)
    top = midca("--help", cwd=tmp_path).stdout
    for verb in ("run", "plan", "check", "explain", "gen", "doctor"):
        assert verb in top
        h = midca(verb, "--help", cwd=tmp_path)
        assert h.returncode == 0 and f"midca {verb}" in h.stdout.split("examples:")[1], verb


def test_plan_draws_the_state_before_and_after(tmp_path):
    start = str(domains_root() / "arsonist" / "problems" / "start.pl")
    r = midca("plan", "arsonist", start, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    steps = re.findall(r"^\s+\d+\s+(\S+)$", r.stdout, re.M)
    assert steps == ["unstack(d,b)", "putdown(d)", "pickup(c)", "stack(c,b)"]
    assert "checked by simulation" in r.stdout
    picture = [line.strip() for line in r.stdout.splitlines() if "[" in line or "==" in line]
    assert picture == ["[d]               [c]",          # before -> after
                       "[b]               [b]",
                       "[a]  [c]          [a]  [d]",
                       "==========   ->   =========="]


def test_plan_json_output(tmp_path):
    r = midca("plan", "blocksworld", SUSSMAN, "--planner", "asp", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["status"] == "plan" and out["reason"] is None and out["valid"] is True
    assert out["plan"] == ["unstack(c,a)", "putdown(c)", "pickup(b)", "stack(b,c)", "pickup(a)", "stack(a,b)"]
    assert isinstance(out["seconds"], float) and out["seconds"] > 0


def test_plan_impasse_exits_1_with_the_reason(tmp_path):
    problem = tmp_path / "roof.pl"
    problem.write_text("init([block(a), pyramid(d), ontable(a), ontable(d), clear(a), clear(d), handempty]).\n"
                       "goal([on(a, d)]).\n")
    r = midca("plan", "arsonist", str(problem), "--json", cwd=tmp_path)
    assert r.returncode == 1
    out = json.loads(r.stdout)
    assert out["status"] == "impasse" and out["plan"] is None
    assert out["reason"] == "operator stack(a,d) is not applicable after 1 actions"


def test_bad_usage_exits_2_and_says_what_is_known(tmp_path):
    r = midca("plan", "blockworld", SUSSMAN, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip() == "unknown domain 'blockworld': not a folder, and not one of arsonist, blocksworld, broken-planner, gridworld, meta"
    assert "Traceback" not in r.stderr
    r = midca("plan", "blocksworld", "nosuch.pl", cwd=tmp_path)
    assert r.returncode == 2 and "no such problem file: nosuch.pl" in r.stderr
    r = midca("plan", "blocksworld", SUSSMAN, "--planner", "pddl", cwd=tmp_path)
    assert r.returncode == 2 and "invalid choice: 'pddl'" in r.stderr
    r = midca("plan", "blocksworld", SUSSMAN, "--max-stack", "0", cwd=tmp_path)
    assert r.returncode == 2 and "--max-stack must be above 0" in r.stderr


def test_unknown_names_are_bad_usage_and_still_knowledge_base_errors(blocksworld):
    from midca.logic.domain import Domain
    from midca.errors import KbError, UnknownDomain, UnknownPlanner
    from midca.planners import plan
    with pytest.raises(KbError) as e:
        Domain.load("blockworld")
    assert isinstance(e.value, UnknownDomain) and e.value.exit_code == 2
    with pytest.raises(KbError) as e:
        plan(blocksworld, ["ontable(a)", "clear(a)", "handempty"], ["ontable(a)"], planner="pddl")
    assert isinstance(e.value, UnknownPlanner) and e.value.exit_code == 2
    assert str(e.value) == "unknown planner 'pddl'; known: htn, asp"


def test_bad_atom_in_a_problem_is_one_clear_line(tmp_path):
    problem = tmp_path / "p.pl"
    problem.write_text("init([ontable(a), handempty, flying(a)]).\ngoal([ontable(a)]).\n")
    r = midca("plan", "blocksworld", str(problem), cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "bad atom flying(a): unknown predicate flying/1 (declared: block/1," in r.stderr


def test_check_finds_planted_errors_at_their_file_and_line(domain_copy, tmp_path):
    folder = domain_copy("blocksworld")
    domain, methods = folder / "domain.pl", folder / "methods.pl"
    edit(domain, ("[ontable(X), clear(X), handempty]).",            # putdown: typo in an effect
                  "[ontable(X), clear(X), handempty, clera(X)])."),
         ("[holding(X), clear(Y)]).", "[holding(X), clear(Z)]).")) # unstack: unbound variable
    domain.write_text(domain.read_text() + "\noperator(drop(X), [holding(X)], [], [ontable(X)]\n")  # syntax
    edit(methods, ("[unstack(X, Y), putdown(X)]).", "[unstack(X, Y), put_down(X)])."),
         ("    (   on(X, Y) -> Where = Y", "    (   above(X, Y) -> Where = Y"))
    r = midca("check", str(folder), cwd=tmp_path)
    assert r.returncode == 1
    found = r.stdout.splitlines()
    d, m = "blocksworld/domain.pl", "blocksworld/methods.pl"      # shown relative to the folder it runs in
    # A finding names the line where the clause starts (a syntax error: where it was found).
    putdown, unstack = line_of(domain, r"^operator\(putdown"), line_of(domain, r"^operator\(unstack")
    drop = line_of(domain, r"^operator\(drop")
    position = line_of(methods, r"^position\(X, Where\)")
    expected = [
        f"{d}:{putdown}: operator putdown/1: effect clera(X) is not a declared predicate",
        f"{d}:{unstack}: operator unstack/2: variable Z in its effects "
        "is bound by neither its head nor its preconditions",
        f"{d}:{drop}: syntax error: end of file",
        f"{m}:{line_of(methods, r'^method[(]move[(]X, table')}: method for move/2: unknown task put_down/1",
        f"{m}:{position}: rule position/2: call to undefined predicate above/2",
    ]
    for e in expected:
        assert any(line.startswith(e) for line in found), (e, found)
    assert len(found) == len(expected) and f"{len(expected)} errors" in r.stderr


def test_check_of_a_clean_domain_exits_0(tmp_path):
    for name in ("blocksworld", "arsonist"):
        r = midca("check", str(domains_root() / name), cwd=tmp_path)
        assert (r.returncode, r.stdout) == (0, ""), r.stdout
        assert "clean" in r.stderr


def test_gen_writes_a_problem_and_never_overwrites(tmp_path):
    out = tmp_path / "bw.pl"
    r = midca("gen", "blocksworld", "--blocks", "50", "--seed", "3", "-o", str(out), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    first = out.read_text()
    assert first.count("block(b") == 50 and "goal([" in first
    again = midca("gen", "blocksworld", "--blocks", "50", "--seed", "3", "-o", "-", cwd=tmp_path)
    assert again.stdout == first                       # the same seed, the same problem
    default = midca("gen", "blocksworld", "--blocks", "50", "--seed", "4", cwd=tmp_path)
    assert default.returncode == 0 and (tmp_path / "blocksworld-50-s4.pl").read_text() != first
    refused = midca("gen", "blocksworld", "--blocks", "5", "-o", str(out), cwd=tmp_path)
    assert refused.returncode == 2 and "exists" in refused.stderr
    assert out.read_text() == first
    plan = midca("plan", "blocksworld", str(out), "--json", cwd=tmp_path)
    assert json.loads(plan.stdout)["valid"] is True


def test_gen_without_a_generator_says_so(tmp_path):
    r = midca("gen", "arsonist", "--blocks", "3", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == ("domain arsonist: Unknown procedure: generate/3 "
                                "(define generate(+Size, -Init, -Goal))")


def test_doctor_reports_every_part(tmp_path):
    r = midca("doctor", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    for part in ("SWI-Prolog", "janus-swi", "clingo", "pybullet", "cyclonedds", "rclpy"):
        assert part in r.stdout
    assert re.search(r"SWI-Prolog\s+9\.(1\.1[2-9]|[2-9])", r.stdout)
    # The optional parts say whether they are there and what they are for.
    assert re.search(r"meshes\s+present \(Baxter for --model full, example-robot-data 6\.0\.0\)", r.stdout)
    assert re.search(r"display\s+(present \(--gui\)|absent \(optional, for --gui\): )", r.stdout)
    # ROS 2: rclpy, a middleware that starts, and midca's interfaces, built with their libraries.
    assert re.search(r"rclpy\s+\d+\.\d+\.\d+", r.stdout)
    assert re.search(r"middleware\s+rmw_fastrtps_cpp \(starts\)", r.stdout)
    assert re.search(r"baxter_core_msgs\s+built: msg/JointCommand$", r.stdout, re.M)
    assert re.search(r"midca_msgs\s+built: action/Skill, msg/ObjectsSeen$", r.stdout, re.M)


def test_doctor_says_when_the_middleware_asked_for_is_not_there(tmp_path):
    # rcl ends a process that asks for a middleware it does not have; doctor says so and goes on.
    r = subprocess.run([str(MIDCA), "doctor"], capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"})
    assert r.returncode == 1
    assert re.search(r"middleware\s+MISSING  ROS 2 does not start: Expected RMW implementation "
                     r"identifier of 'rmw_cyclonedds_cpp'.*; unset RMW_IMPLEMENTATION=rmw_cyclonedds_cpp",
                     r.stdout)
    assert re.search(r"display\s+", r.stdout)             # the parts after it are still reported


def test_doctor_says_how_to_build_a_missing_interface_package():
    from midca.cli import doctor
    part, version, fix = doctor.interface("no_such_msgs", ["msg.Nothing"])
    assert (part, version) == ("no_such_msgs", "")
    assert fix == ("cannot use no_such_msgs.msg.Nothing (ModuleNotFoundError: No module named "
                   "'no_such_msgs'); run scripts/setup.sh in the midca repository")


def test_doctor_says_how_to_fix_a_missing_prolog(tmp_path):
    env_home = tmp_path / "nowhere"
    r = subprocess.run([str(MIDCA), "doctor"], capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "MIDCA_SWI_HOME": str(env_home)})
    assert r.returncode == 1
    assert re.search(r"SWI-Prolog\s+MISSING .*nowhere is missing; run scripts/setup.sh", r.stdout)


def test_check_reports_what_the_agent_needs_at_its_file_and_line(domain_copy, tmp_path):
    folder = domain_copy("gridworld")
    agent = folder / "agent.pl"
    edit(agent, ("parameter(wind_probability, between(0.0, 1.0), 0.3,",
                 "parameter(wind_probability, between(0.0, 1.0), 3,"),
         ("tally(gusts, event(gust(_, _))).", "tally(gusts, gust(_, _)).\ntally(score, event(sink(_)))."))
    (folder / "mine.pl").write_text("strategy(lazy, [exogenous, dreams]).\nschedule(sometimes).\n"
                                    "goal_value(a, b, c).\n")
    r = midca("check", str(folder), cwd=tmp_path)
    assert r.returncode == 1
    lines = r.stdout.splitlines()
    line = line_of(agent, "^parameter[(]wind")
    assert (f"gridworld/agent.pl:{line}: parameter wind_probability: its default 3 is not of its "
            "type between(0.0,1.0)") in lines
    tally = line_of(agent, "^tally[(]gusts")
    assert (f"gridworld/agent.pl:{tally}: tally gusts: it counts achieved(Goal) or event(Event), "
            "not gust(_,_)") in lines
    assert any(l.startswith(f"gridworld/agent.pl:{tally + 1}: tally score: a run's summary has a field")
               for l in lines)
    assert ("gridworld/mine.pl:1: strategy lazy: unknown goal source dreams (known: exogenous, "
            "learned, explanation)") in lines
    assert "gridworld/mine.pl:2: schedule/1 is schedule(repeat) or schedule(once), not sometimes" in lines
    assert "gridworld/mine.pl:3: goal_value/3: goal_value takes 2 arguments" in lines


def test_check_says_when_nothing_gives_the_agent_a_goal(domain_copy, tmp_path):
    folder = domain_copy("gridworld")
    edit(folder / "agent.pl", ("scheduled_goal(N, [at(C)]) :- corner(N, C).", ""))
    edit(folder / "problems" / "start.pl", ("goal([at(c(6,6))]).", ""))
    r = midca("check", str(folder), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stdout.splitlines() == ["gridworld: nothing gives the agent a goal: declare "
                                     "scheduled_goal/2 or exogenous_goal/2, or give "
                                     "problems/start.pl a goal/1"]


def test_an_experiment_a_domain_declares_runs_its_grid(tmp_path):
    r = midca("experiment", "gridworld", "wind", "--seeds", "1", "--cycles", "6", "--jobs", "2",
              "--out", "out", cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "out" / "runs.csv").read_text().splitlines()
    assert rows[0] == "strategy,wind_probability,seed,score,visits,gusts,sinkings,cycles,seconds"
    assert len(rows) == 1 + 6 * 3                       # 6 values, 3 strategies, 1 seed
    assert (tmp_path / "out" / "wind.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (tmp_path / "out" / "report.html").read_text()    # drawn and checked in test_view.py
    assert report.startswith("<!DOCTYPE html>") and report.count("±") >= 6 * 3
    lines = r.stdout.splitlines()
    assert lines[0].startswith("Visits to the corners as a function of the wind: mean visits")
    assert lines[1].split() == ["wind_probability", "exogenous", "statistical", "gda"]
    assert [line.split()[0] for line in lines[2:8]] == ["0", "0.1", "0.2", "0.3", "0.4", "0.5"]
    again = midca("experiment", "gridworld", "wind", "--out", "out", cwd=tmp_path)
    assert again.returncode == 2 and "exists; not overwriting it" in again.stderr
    unknown = midca("experiment", "gridworld", "rain", cwd=tmp_path)
    assert unknown.returncode == 2 and "unknown experiment 'rain' of gridworld; known: wind" in unknown.stderr

"""Every limit holds: wall time, search nodes and memory, for both planners and the explainer.

Each case runs `midca` in a process of its own with a short limit and a generous bound (the
subprocess's timeout): a limit that does not hold hangs, and the timeout fails the test;
none depends on the machine's speed beyond the bound.  Each checks the message (the limit,
and the domain's rule or file that was at work), the exit code, and that no traceback
reached stderr."""
from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BOUND = 30                               # seconds: a limit of 1 or 2 s that holds ends long before
SUSSMAN = ROOT / "kb" / "domains" / "blocksworld" / "problems" / "sussman.pl"


def midca(*args, cwd=None, timeout=BOUND) -> tuple[subprocess.CompletedProcess, float]:
    started = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "midca", *map(str, args)], capture_output=True, text=True,
                       cwd=cwd, timeout=timeout)
    assert "Traceback" not in r.stderr, r.stderr
    return r, time.monotonic() - started


@pytest.fixture(scope="module")
def spinning(tmp_path_factory) -> Path:
    """A domain whose operator's precondition calls an axiom that never ends."""
    folder = tmp_path_factory.mktemp("spinning")
    (folder / "problems").mkdir()
    (folder / "domain.pl").write_text(textwrap.dedent("""\
        type(thing).
        predicate(at(thing)).
        predicate(done(thing)).

        operator(finish(X),
                 [at(X), spins(X)],
                 [at(X)],
                 [done(X)]).

        spins(X) :- spins(X).

        method(achieve(_), go, [at(X)], [finish(X)]).
        """))
    (folder / "problems" / "p.pl").write_text("init([thing(a), at(a)]).\ngoal([done(a)]).\n")
    return folder


@pytest.mark.parametrize("planner", ["htn", "asp"])
def test_an_axiom_that_never_ends_stops_at_the_limit_and_is_named(spinning, planner):
    r, took = midca("plan", spinning, spinning / "problems" / "p.pl", "--planner", planner,
                    "--max-seconds", "1")
    assert r.returncode == 1, r.stderr
    assert "search limit reached: wall time (1 s), in spins/1 (domain.pl:10)" in r.stdout, r.stdout
    assert took < BOUND


def test_the_asp_planner_deadline_covers_grounding(tmp_path):
    problem = tmp_path / "b300.pl"
    r, _ = midca("gen", "blocksworld", "--blocks", "300", "--seed", "1", "-o", problem)
    assert r.returncode == 0, r.stderr
    r, _ = midca("plan", "blocksworld", problem, "--planner", "asp", "--max-seconds", "1", "--json")
    assert r.returncode == 1, r.stderr
    assert '"status": "impasse"' in r.stdout and "search limit reached: wall time (1 s)" in r.stdout


def test_the_asp_planner_memory_limit_holds(tmp_path):
    problem = tmp_path / "b40.pl"
    midca("gen", "blocksworld", "--blocks", "40", "--seed", "1", "-o", problem)
    r, _ = midca("plan", "blocksworld", problem, "--planner", "asp", "--max-memory", "0.1",
                 "--max-horizon", "200", "--max-seconds", "120", timeout=120)
    assert r.returncode == 1, r.stderr
    assert "search limit reached: memory (0.1 GB)" in r.stdout, r.stdout


def test_a_plan_is_still_found_and_checked_within_the_limits():
    for planner in ("htn", "asp"):
        r, _ = midca("plan", "blocksworld", SUSSMAN, "--planner", planner, "--max-seconds", "20")
        assert r.returncode == 0 and "checked by simulation" in r.stdout, r.stdout + r.stderr


def _with_pattern(tmp_path, rules: str) -> Path:
    folder = tmp_path / "grid"
    shutil.copytree(ROOT / "kb" / "domains" / "gridworld", folder)
    with open(folder / "explain.lp", "a") as f:
        f.write(rules)
    return folder


def test_a_pattern_that_grounds_for_ever_is_an_error_at_its_line(tmp_path):
    # endless even without facts: found when the domain's patterns are checked on loading
    folder = _with_pattern(tmp_path, "p(0).\np(X+1) :- p(X).\n")
    lines = (folder / "explain.lp").read_text().splitlines()
    r, took = midca("explain", "grid", "--observe", "trapped", "--max-seconds", "2", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.startswith(f"grid/explain.lp:{len(lines)}: limit reached: wall time (2 s)"), r.stderr
    assert "p((X+1)) :- p(X)" in r.stderr and len(r.stderr.splitlines()) == 1


def test_a_pattern_that_grounds_for_ever_on_the_events_is_an_error_at_its_line(tmp_path):
    # endless only with the events of a question: found when explaining
    folder = _with_pattern(tmp_path, "grow(0) :- event(_).\ngrow(X+1) :- grow(X).\n")
    r, _ = midca("explain", folder, "--expect", "at(c(1,1))", "--observe", "not(at(c(1,1)))",
                 "at(c(2,1))", "--max-seconds", "2")
    assert r.returncode == 1
    assert "explain.lp:" in r.stderr and "limit reached: wall time (2 s), grounding the explanation " \
                                           "patterns of grid" in r.stderr, r.stderr


def test_a_bounded_recursion_in_the_patterns_explains_as_before(tmp_path):
    folder = _with_pattern(tmp_path, "grow(0) :- event(_).\ngrow(X+1) :- grow(X), X < 5.\n")
    r, _ = midca("explain", folder, "--expect", "at(c(1,1))", "--observe", "not(at(c(1,1)))",
                 "at(c(2,1))", "--max-seconds", "20")
    assert r.returncode == 0, r.stderr
    assert "gust(c(1,1),c(2,1))" in r.stdout


def test_the_watchdog_ends_a_clingo_call_that_outlives_the_deadline():
    code = ("import clingo\nfrom midca.limits import Watchdog, doing\n"
            "ctl = clingo.Control(['--warn=none'])\nctl.add('base', [], 'p(0). p(X+1) :- p(X).')\n"
            "with Watchdog('test', 1, grace=0.5), doing('while grounding for ever'):\n"
            "    ctl.ground([('base', [])])\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=BOUND)
    assert r.returncode == 1
    assert r.stderr == ("midca test: limit reached: wall time (1 s), while grounding for ever; "
                        "stopped 0.5 s after the limit\n")


@pytest.mark.parametrize("option, value", [
    ("--max-seconds", "-1"), ("--max-seconds", "nan"), ("--max-seconds", "inf"), ("--max-seconds", "0"),
    ("--max-seconds", "1e300"), ("--max-nodes", "0"), ("--max-stack", "-1"), ("--max-stack", "1e-12"),
    ("--max-stack", "inf"), ("--max-memory", "-1"), ("--max-memory", "0.01"), ("--max-horizon", "-1")])
def test_plan_rejects_an_option_out_of_range(option, value, capsys):
    from midca.cli import main
    assert main(["plan", "blocksworld", str(SUSSMAN), option, value]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"midca plan: {option} must be ") and err.count("\n") == 1, err


@pytest.mark.parametrize("option, value", [
    ("--max-seconds", "-1"), ("--max-seconds", "nan"), ("--max-seconds", "inf"), ("--max-memory", "0"),
    ("--max-memory", "-2")])
def test_explain_rejects_an_option_out_of_range(option, value, capsys):
    from midca.cli import main
    assert main(["explain", "gridworld", "--observe", "trapped", option, value]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"midca explain: {option} must be ") and err.count("\n") == 1, err


def test_limits_out_of_range_are_refused_by_the_library():
    from midca.errors import UsageError
    from midca.planners import Limits
    for bad in ({"max_seconds": float("nan")}, {"max_seconds": -1}, {"max_nodes": 0},
                {"max_stack_gb": 0}, {"max_memory_gb": float("inf")}, {"max_horizon": -1}):
        with pytest.raises(UsageError):
            Limits(**bad)

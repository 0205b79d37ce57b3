"""The floors benchmarks/blocks_floor.py measures midca against find midca's very plans.

The benchmark's ratios mean something only if its plain-Python and bare-Prolog floors
run the same methods as kb/domains/blocksworld/methods.pl: same plan, action for action,
and a plan that holds when simulated.  No time is measured here."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

from midca.planners import plan

from conftest import random_problem

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
import blocks_floor  # noqa: E402


@pytest.mark.parametrize("blocks,seed", [(1, 1), (12, 2), (150, 3), (400, 4)])
def test_both_floors_find_midcas_plan_and_it_holds(blocksworld, blocks, seed):
    init, goal = random_problem(blocksworld, blocks, seed)
    init = sorted(init)                        # the order midca stores a state in
    midca = plan(blocksworld, init, goal)
    python = blocks_floor.floor_plan(init, goal)
    prolog = blocks_floor.prolog_floor_plan(init, goal)
    assert python == list(midca.actions)
    assert prolog is not None and prolog.splitlines() == python
    assert blocks_floor.floor_check(init, python, goal)
    assert blocks_floor.prolog_floor_check(init, prolog, goal)


def test_the_floor_checks_refuse_a_plan_that_does_not_hold(blocksworld):
    init, goal = random_problem(blocksworld, 20, 5)
    init = sorted(init)
    actions = blocks_floor.floor_plan(init, goal)
    assert actions and blocks_floor.floor_check(init, actions, goal)
    assert not blocks_floor.floor_check(init, actions[1:], goal)
    assert not blocks_floor.floor_check(init, actions[:-1], goal)

    def text(plan):
        return "".join(a + "\n" for a in plan)
    assert blocks_floor.prolog_floor_check(init, text(actions), goal)
    assert not blocks_floor.prolog_floor_check(init, text(actions[1:]), goal)     # a precondition fails
    assert not blocks_floor.prolog_floor_check(init, text(actions[:-1]), goal)    # the goal is unmet
    assert not blocks_floor.prolog_floor_check(init, text(actions)[:-1], goal)    # not a plan's text


def test_the_prolog_floor_keeps_no_state_between_calls(blocksworld):
    # its state lives in a thread's global variables: a second problem over the same blocks
    # must not see the first one's
    first, second = (sorted(random_problem(blocksworld, 30, s)[0]) for s in (6, 7))
    goal2 = random_problem(blocksworld, 30, 7)[1]
    assert blocks_floor.prolog_floor_plan(first, random_problem(blocksworld, 30, 6)[1])
    again = blocks_floor.prolog_floor_plan(second, goal2)
    assert again.splitlines() == blocks_floor.floor_plan(second, goal2)


@pytest.mark.parametrize("args,tables", [(["--blocks", "300"], 2), (["--planner", "asp", "--blocks", "4", "--problems", "2"], 1)])
def test_the_profile_of_planning_shows_where_the_planner_spends_its_time(args, tables):
    # benchmarks/profile_plan.py: each table must be the planner's own calls, not empty
    import subprocess
    script = Path(__file__).resolve().parent.parent / "benchmarks" / "profile_plan.py"
    r = subprocess.run([sys.executable, str(script), *args, "--top", "1000"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    if "asp" in args:
        assert "2 problems of 4 blocks" in r.stdout
        assert "clingo_control_ground" in r.stdout and "clingo_control_solve" in r.stdout
    else:
        assert r.stdout.count("Total time:") == tables
        search, check = r.stdout.split("# checking the plan by simulation")
        assert "midca_htn:decompose/11" in search and "midca_gamma:apply_terms" not in search
        assert "midca_gamma:apply_terms/5" in check and "midca_htn:" not in check

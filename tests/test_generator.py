"""The blocks-world generator: valid states, uniform over all states, reproducible by seed."""
from __future__ import annotations

import re
from collections import Counter

from hypothesis import given, settings, strategies as st

from midca.logic import prolog

from conftest import random_problem


def towers(atoms, with_clear: bool = True) -> frozenset:
    """The state as a set of towers (tuples, bottom first); asserts that it is a valid state."""
    on = dict(re.fullmatch(r"on\((\w+),(\w+)\)", a).groups() for a in atoms if a.startswith("on("))
    table = {a[8:-1] for a in atoms if a.startswith("ontable(")}
    clear = {a[6:-1] for a in atoms if a.startswith("clear(")}
    blocks = {a[6:-1] for a in atoms if a.startswith("block(")} or set(on) | table
    assert set(on) | table == blocks and not set(on) & table       # one place each
    assert len(set(on.values())) == len(on)                          # one block on a block at most
    assert clear == blocks - set(on.values()) or not with_clear
    above = {below: top for top, below in on.items()}
    result = []
    for bottom in table:
        tower = [bottom]
        while tower[-1] in above:
            tower.append(above[tower[-1]])
        result.append(tuple(tower))
    assert sum(map(len, result)) == len(blocks)                      # no cycles
    return frozenset(result)


@settings(max_examples=30, deadline=None)
@given(blocks=st.integers(1, 200), seed=st.integers(0, 10**9))
def test_generated_states_and_goals_are_valid(blocksworld, blocks, seed):
    init, goal = random_problem(blocksworld, blocks, seed)
    assert "handempty" in init
    towers(init)
    assert towers(goal + [f"block(b{i})" for i in range(1, blocks + 1)], with_clear=False)


def test_same_seed_same_problem_other_seed_other_problem(blocksworld):
    assert random_problem(blocksworld, 40, 7) == random_problem(blocksworld, 40, 7)
    assert random_problem(blocksworld, 40, 7) != random_problem(blocksworld, 40, 8)


def test_states_are_drawn_uniformly(blocksworld):
    # 3 blocks have 13 states: 6 single towers, 6 of two towers, 1 of three.
    # Drawing the number of towers uniformly instead would give the last one a third.
    draws = prolog.once(
        "set_random(seed(11)), numlist(1, 2600, _Is), "
        "findall(_S, (member(_, _Is), M:random_state([a, b, c], _T), msort(_T, _U), term_string(_U, _S)), Draws)",
        M=blocksworld.module)["Draws"]
    counts = Counter(draws)
    assert len(counts) == 13
    assert all(140 <= n <= 260 for n in counts.values()), counts     # 200 expected each


def test_thirty_thousand_blocks_have_about_as_many_towers_as_a_uniform_state_should(blocksworld):
    # Exact Lah numbers of 30,000 blocks overflowed the stacks; a uniform state of N blocks
    # has about sqrt(N) towers (173 here): a wrong weighting gives hundreds or thousands more.
    init, goal = random_problem(blocksworld, 30000, 5)
    assert len(towers(init)) in range(100, 260)
    assert sum(a.startswith("ontable(") for a in goal) in range(100, 260)

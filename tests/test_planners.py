"""Both planners: plans checked by simulating them (γ), shortest plans, impasses with reasons."""
from __future__ import annotations

import time

import pytest
from hypothesis import given, settings, strategies as st

from midca.logic.domain import Domain, Problem, domains_root
from midca.planners import Impasse, Limits, Plan, Tasks, plan, validate

from conftest import random_problem

START = domains_root() / "arsonist" / "problems" / "start.pl"
TOWER_PLANS = [
    (["on(c,b)"], ["unstack(d,b)", "putdown(d)", "pickup(c)", "stack(c,b)"]),
    (["on(d,c)"], ["pickup(d)", "stack(d,c)"]),
    (["on(d,b)"], ["unstack(d,c)", "putdown(d)", "unstack(c,b)", "putdown(c)", "pickup(d)", "stack(d,b)"]),
]


def checked(domain, state, goal, result):
    """The plan, after checking that it is executable and achieves the goal."""
    assert isinstance(result, Plan), result
    v = validate(domain, state, result.actions, goal)
    assert v.ok, v.reason
    return v.transition.state


def written_domain(tmp_path, name: str, text: str) -> Domain:
    """The domain of one domain.pl file with `text`, in a folder `name` of tmp_path."""
    (tmp_path / name).mkdir()
    (tmp_path / name / "domain.pl").write_text(text)
    return Domain.load(tmp_path / name)


@pytest.mark.parametrize("planner", ["htn", "asp"])
def test_arsonist_tower_goals_give_the_reference_plans(arsonist, planner):
    state = Problem.load(START).init
    for goal, expected in TOWER_PLANS:
        result = plan(arsonist, state, goal, planner=planner)
        assert list(result.actions) == expected
        state = checked(arsonist, state, goal, result)
    assert {"ontable(a)", "on(b,a)", "on(d,b)", "ontable(c)"} <= state


@settings(max_examples=25, deadline=None)
@given(blocks=st.integers(1, 60), seed=st.integers(0, 10**6))
def test_htn_plans_for_random_problems_are_valid(blocksworld, blocks, seed):
    init, goal = random_problem(blocksworld, blocks, seed)
    result = plan(blocksworld, init, goal)
    checked(blocksworld, init, goal, result)
    assert len(result) <= 4 * blocks          # at most 2 moves a block, 2 actions a move


@settings(max_examples=8, deadline=None)
@given(blocks=st.integers(1, 5), seed=st.integers(0, 10**6))
def test_asp_plans_are_valid_and_never_longer_than_htn(blocksworld, blocks, seed):
    init, goal = random_problem(blocksworld, blocks, seed)
    asp = plan(blocksworld, init, goal, planner="asp")
    htn = plan(blocksworld, init, goal)
    checked(blocksworld, init, goal, asp)
    assert len(asp) <= len(htn)               # ASP plans are shortest


def test_asp_plan_is_shortest_on_the_sussman_anomaly(blocksworld):
    p = Problem.load(domains_root() / "blocksworld" / "problems" / "sussman.pl")
    result = plan(blocksworld, p.init, p.goal, planner="asp")
    checked(blocksworld, p.init, p.goal, result)
    assert len(result) == 6 and result.stats["horizon"] == 6


def test_htn_plans_given_tasks(blocksworld):
    p = Problem.load(domains_root() / "blocksworld" / "problems" / "tower_tasks.pl")
    result = plan(blocksworld, p.init, Tasks(p.tasks))
    assert list(result.actions) == ["pickup(b)", "stack(b,a)", "pickup(c)", "stack(c,b)"]
    checked(blocksworld, p.init, ["on(b,a)", "on(c,b)"], result)


def test_arsonist_is_searched_for_then_apprehended(arsonist):
    state = Problem.load(START).init
    result = plan(arsonist, state, Tasks(["catch(arsonist)"]))
    assert list(result.actions) == ["searchfor(arsonist,attic)", "searchfor(arsonist,barn)",
                                    "searchfor(arsonist,cellar)", "searchfor(arsonist,shed)",
                                    "apprehend(arsonist)"]
    assert "free(arsonist)" not in checked(arsonist, state, [], result)


UNSOLVABLE = ["block(a)", "pyramid(d)", "ontable(a)", "ontable(d)", "clear(a)", "clear(d)", "handempty"]


def test_unsolvable_goal_is_an_impasse_with_its_reason(arsonist):
    # Nothing can be stacked on a pyramid.
    htn = plan(arsonist, UNSOLVABLE, ["on(a,d)"])
    assert isinstance(htn, Impasse)
    assert htn.reason == "operator stack(a,d) is not applicable after 1 actions"
    asp = plan(arsonist, UNSOLVABLE, ["on(a,d)"], planner="asp")
    assert isinstance(asp, Impasse) and "on(a,d) can never hold" in asp.reason


def test_asp_horizon_limit_is_an_impasse(blocksworld):
    p = Problem.load(domains_root() / "blocksworld" / "problems" / "sussman.pl")
    result = plan(blocksworld, p.init, p.goal, Limits(max_horizon=5), planner="asp")
    assert isinstance(result, Impasse)
    assert result.reason == "no plan of at most 5 steps (the horizon limit)"


def test_asp_time_limit_is_an_impasse(blocksworld):
    init, goal = random_problem(blocksworld, 40, 3)
    started = time.monotonic()
    # a horizon limit that lets a plan of 40 blocks be (at the default, none is, and the planner says so at once)
    result = plan(blocksworld, init, goal, Limits(max_seconds=0.5, max_horizon=400), planner="asp")
    assert isinstance(result, Impasse) and "wall time" in result.reason
    assert time.monotonic() - started < 5


LOOPING = """
operator(noop, [], [], []).
method(forever, [], [noop, forever]).
method(deep, [], [deep]).
method(deeper(N), [N1 is N + 1], [deeper(N1)]).
method(stuck(X), [ontable(X)], [pickup(X)]).
"""


@pytest.fixture
def looping(domain_copy):
    folder = domain_copy("blocksworld")
    (folder / "loops.pl").write_text(LOOPING)
    return Domain.load(folder)


def test_node_limit_stops_a_method_that_never_ends(looping):
    result = plan(looping, ["handempty"], Tasks(["deeper(0)"]), Limits(max_nodes=5000))
    assert isinstance(result, Impasse) and result.timed_out
    assert result.reason == "search limit reached: search nodes (5000)"


def test_a_task_that_comes_back_in_the_same_state_after_actions_is_a_loop_too(looping):
    # forever does noop, which changes nothing, then forever again.
    result = plan(looping, ["handempty"], Tasks(["forever"]), Limits(max_seconds=600, max_nodes=10**9))
    assert isinstance(result, Impasse) and not result.timed_out
    assert result.reason.startswith("task forever only leads back to itself after 1 actions")


def test_time_limit_stops_a_method_that_never_ends(looping):
    started = time.monotonic()
    result = plan(looping, ["handempty"], Tasks(["deeper(0)"]), Limits(max_seconds=0.3, max_nodes=10**9))
    assert isinstance(result, Impasse) and result.reason.startswith("search limit reached: wall time")
    assert time.monotonic() - started < 60          # it stops (a hang fails); its speed is the benchmarks'


def test_a_task_that_leads_back_to_itself_in_the_same_state_is_a_loop_not_a_hang(looping):
    result = plan(looping, ["handempty"], Tasks(["deep"]), Limits(max_seconds=600, max_nodes=10**9))
    assert isinstance(result, Impasse) and not result.timed_out
    assert result.reason == "task deep only leads back to itself after 0 actions (a loop, not decomposed again)"


def test_no_applicable_method_names_the_task(looping):
    result = plan(looping, ["handempty", "block(a)", "on(a,a)"], Tasks(["stuck(a)"]))
    assert isinstance(result, Impasse)
    assert result.reason == "no applicable method for task stuck(a) after 0 actions"


def test_unknown_task_is_an_impasse(blocksworld):
    result = plan(blocksworld, ["handempty"], Tasks(["fly(a)"]))
    assert result.reason == "unknown task fly/1: no operator or method defines it"


def test_operator_costs_add_up(domain_copy):
    folder = domain_copy("blocksworld")
    (folder / "costs.pl").write_text("cost(stack(_, _), 3).\ncost(unstack(_, _), 2).\n")
    d = Domain.load(folder)
    p = Problem.load(folder / "problems" / "sussman.pl")
    result = plan(d, p.init, p.goal)
    # unstack, putdown, pickup, stack, pickup, stack
    assert result.cost == 2 + 1 + 1 + 3 + 1 + 3


def test_a_goal_that_already_holds_needs_no_actions(blocksworld):
    state = ["block(a)", "ontable(a)", "clear(a)", "handempty"]
    for planner in ("htn", "asp"):
        result = plan(blocksworld, state, ["ontable(a)"], planner=planner)
        assert isinstance(result, Plan) and len(result) == 0
        checked(blocksworld, state, ["ontable(a)"], result)


COUNTER = """
type(level).
predicate(fuel(level)).
level_above(N, M) :- M is N + 1.
operator(refuel(N), [fuel(N), N < 3, level_above(N, M), level(M)], [fuel(N)], [fuel(M)]).
method(fill, [fuel(3)], []).
method(fill, [fuel(N)], [refuel(N), fill]).
"""
BOOM = """
operator(boom(N), [fuel(N), X is N / 0, X > 1], [], []).
method(explode, [fuel(N)], [boom(N)]).
"""
LEVELS = ["level(0)", "level(1)", "level(2)", "level(3)", "fuel(0)"]


@pytest.fixture
def counter(tmp_path):
    (tmp_path / "counter").mkdir()
    (tmp_path / "counter" / "domain.pl").write_text(COUNTER)
    return Domain.load(tmp_path / "counter")


def test_arithmetic_and_axioms_in_preconditions(counter):
    expected = ["refuel(0)", "refuel(1)", "refuel(2)"]
    assert list(plan(counter, LEVELS, Tasks(["fill"])).actions) == expected
    asp = plan(counter, LEVELS, ["fuel(3)"], planner="asp")
    assert list(asp.actions) == expected
    checked(counter, LEVELS, ["fuel(3)"], asp)


def test_a_precondition_that_raises_is_an_impasse_not_a_crash(counter):
    (counter.folder / "boom.pl").write_text(BOOM)
    counter = counter.reload()
    htn = plan(counter, LEVELS, Tasks(["explode"]))
    assert isinstance(htn, Impasse) and "raised an error" in htn.reason and "zero" in htn.reason
    asp = plan(counter, LEVELS, ["fuel(9)"], planner="asp")
    assert isinstance(asp, Impasse)
    assert asp.reason == "grounding the operators raised an error: //2: Arithmetic: evaluation error: `zero_divisor'"
    t = counter.apply(LEVELS, ["boom(0)"])
    assert not t.ok and t.failed_step == 1


def test_asp_plans_for_negated_goals(blocksworld):
    p = Problem.load(domains_root() / "blocksworld" / "problems" / "sussman.pl")
    result = plan(blocksworld, p.init, ["not(on(c,a))", "not(holding(c))"], planner="asp")
    # c taken off a and put down anywhere: on the table or on b, either is a shortest plan
    assert len(result) == 2 and result.actions[0] == "unstack(c,a)"
    checked(blocksworld, p.init, ["not(on(c,a))", "not(holding(c))"], result)


# A ring of places with Transport's left-recursive way of getting somewhere: to get to L,
# get to a neighbour of L first, then drive.  Depth-first, the recursion would go round the
# ring for ever; the planner cuts a task that comes back in the same state.
RING = """
type(place).
predicate(road(place, place)).
predicate(at(place)).
predicate(visited(place)).

operator(drive(A, B), [at(A), road(A, B)], [at(A)], [at(B), visited(B)]).

method(get_to(L), arrived, [at(L)], []).
method(get_to(L), via, [road(M, L)], [get_to(M), drive(M, L)]).
"""
RING_STATE = ["place(a)", "place(b)", "place(c)", "place(d)", "at(a)",
              *(f"road({x},{y})" for x, y in ["ab", "ba", "bc", "cb", "cd", "dc", "da", "ad"])]


@pytest.fixture
def ring(tmp_path):
    (tmp_path / "ring").mkdir()
    (tmp_path / "ring" / "domain.pl").write_text(RING)
    return Domain.load(tmp_path / "ring")


def test_a_left_recursive_method_plans_without_an_endless_descent(ring):
    result = plan(ring, RING_STATE, Tasks(["get_to(c)"]), Limits(max_seconds=600, max_nodes=10**9))
    assert isinstance(result, Plan), result.reason
    check = validate(ring, RING_STATE, result.actions, ["at(c)"])
    assert check.ok, check.reason


def test_a_decomposition_that_misses_the_goal_is_backtracked_over(ring):
    # Both ways round the ring reach c; only the one through d visits d.
    result = plan(ring, RING_STATE, Tasks(["get_to(c)"], goal=["visited(d)"]))
    assert isinstance(result, Plan), result.reason
    assert validate(ring, RING_STATE, result.actions, ["at(c)", "visited(d)"]).ok
    unreachable = plan(ring, RING_STATE, Tasks(["get_to(a)"], goal=["visited(b)"]))
    assert isinstance(unreachable, Impasse)       # at(a) already: the only decomposition is empty
    assert unreachable.reason.startswith("every decomposition tried ends with the goal unmet")
    assert "visited(b)" in unreachable.reason


def test_the_decomposition_of_a_plan_is_a_tree_whose_leaves_are_the_plan(ring):
    result = plan(ring, RING_STATE, Tasks(["get_to(c)", "get_to(a)"]), decomposition=True)
    assert isinstance(result, Plan), result.reason
    tree = result.decomposition
    steps = {s["id"]: s for s in tree["steps"]}
    assert len(steps) == len(tree["steps"]) and len(tree["roots"]) == 2
    assert [steps[i]["task"] for i in tree["roots"]] == ["get_to(c)", "get_to(a)"]

    def leaves(i):
        s = steps[i]
        return [s["action"]] if "action" in s else [a for c in s["children"] for a in leaves(c)]
    assert [a for r in tree["roots"] for a in leaves(r)] == list(result.actions)
    assert [s["action"] for s in tree["steps"] if "action" in s] == list(result.actions)
    assert {s["method"] for s in tree["steps"] if "method" in s} <= {"arrived", "via"}
    reached = {c for s in tree["steps"] for c in s.get("children", [])} | set(tree["roots"])
    assert reached == set(steps)                  # every step is a root's or a method's child


def test_following_a_plan_says_whether_it_is_a_decomposition_of_the_tasks(ring):
    from midca.planners import htn
    follow = lambda actions: htn.plan(ring, RING_STATE, Tasks(["get_to(c)"]), Limits(), follow=actions)
    found = plan(ring, RING_STATE, Tasks(["get_to(c)"]))
    assert isinstance(follow(found.actions), Plan)
    # Round the ring and back: a decomposition that goes through get_to(c) again before its
    # first action, which planning cuts as a loop and following must not.
    detour = ["drive(a,b)", "drive(b,c)", "drive(c,d)", "drive(d,c)"]
    assert isinstance(follow(detour), Plan)
    # Executable, but it ends in a: no decomposition of get_to(c) does that.
    there_and_back = ["drive(a,b)", "drive(b,a)"]
    assert validate(ring, RING_STATE, there_and_back).ok
    refused = follow(there_and_back)
    assert isinstance(refused, Impasse) and not refused.timed_out
    assert refused.reason.startswith(("step ", "every decomposition", "the tasks are done")), refused.reason


def test_a_goal_atom_lost_for_good_ends_the_decomposition_there(tmp_path):
    # Spending the coin removes a goal atom that no task left can add back: a dead end found
    # at the action, not after the tasks (where the goal check would find it too, later).
    coin = written_domain(tmp_path, "coin",
        "type(thing).\npredicate(have(thing)).\npredicate(bought(thing)).\n"
        "operator(spend(X), [have(X)], [have(X)], [bought(X)]).\n"
        "operator(wait, [], [], []).\n"
        "method(shop(X), [], [spend(X), errands]).\n"
        "method(errands, [], [wait, wait]).\n")
    result = plan(coin, ["thing(coin)", "have(coin)"], Tasks(["shop(coin)"], goal=["have(coin)"]))
    assert isinstance(result, Impasse) and not result.timed_out
    assert result.reason.startswith("every decomposition tried loses the goal's have(coin) for good "
                                    "(after 0 actions")
    assert result.stats["nodes"] == 2               # shop, spend, and no further


def test_asp_keeps_ground_instances_apart_that_share_a_name(tmp_path):
    # go(To) binds From in its precondition: go(c) from a and go(c) from b are two actions,
    # with their own preconditions and effects, though one name.
    walk = written_domain(tmp_path, "walk",
        "type(place).\npredicate(at(place)).\npredicate(road(place, place)).\n"
        "operator(go(To), [at(From), road(From, To)], [at(From)], [at(To)]).\n")
    state = ["place(a)", "place(b)", "place(c)", "at(a)", "road(a,b)", "road(b,c)"]
    found = plan(walk, state, ["at(c)"], planner="asp")
    assert isinstance(found, Plan), found.reason
    assert list(found.actions) == ["go(b)", "go(c)"]
    assert validate(walk, state, found.actions, ["at(c)"]).ok


def test_a_state_reached_again_by_another_order_is_not_searched_again(tmp_path):
    # Twelve switches turned on in any order: 12! orders, but only 2^12 states.  No order
    # reaches the goal, so every one is tried, unless a task that failed in a state is known
    # to fail there again.
    switches = written_domain(tmp_path, "switches",
        "type(switch).\npredicate(off(switch)).\npredicate(lit(switch)).\npredicate(broken).\n"
        "predicate(done).\n"
        "operator(turn_on(S), [off(S)], [off(S)], [lit(S)]).\n"
        "operator(finish, [], [], [done]).\n"
        "method(light_all, some, [off(S)], [turn_on(S), light_all]).\n"
        "method(light_all, checked, [], [finish]).\n")
    state = [f"{p}(s{i})" for i in range(12) for p in ("switch", "off")]
    result = plan(switches, state, Tasks(["light_all"], goal=["done", "broken"]),
                  Limits(max_seconds=600, max_nodes=10**6))
    assert isinstance(result, Impasse) and not result.timed_out, result.reason
    assert result.reason.startswith("every decomposition tried ends with the goal unmet")
    assert result.stats["nodes"] <= 4 * 2**12 * 13          # a few nodes a state, not an order
    # Solvable, the same search finds the plan.
    found = plan(switches, state, Tasks(["light_all"], goal=["done"]))
    assert isinstance(found, Plan) and validate(switches, state, found.actions, ["done"]).ok


def test_memory_limit_stops_a_search_that_only_grows(looping):
    result = plan(looping, ["handempty"], Tasks(["deeper(0)"]),
                  Limits(max_seconds=600, max_nodes=10**9, max_stack_gb=0.02))
    assert isinstance(result, Impasse) and result.timed_out
    assert result.reason == "search limit reached: memory (0.02 GB of Prolog stacks)"


def test_the_memory_limit_is_each_searchs_own(blocksworld, looping):
    # The searches share one worker thread: after one that ran out of its small limit, a
    # plan that needs more than that limit is found with the default one.
    init, goal = random_problem(blocksworld, 3000, 1)
    small = Limits(max_seconds=600, max_nodes=10**9, max_stack_gb=0.002)
    assert plan(looping, ["handempty"], Tasks(["deeper(0)"]), small).timed_out
    assert plan(blocksworld, init, goal, small).timed_out
    found = plan(blocksworld, init, goal, Limits(max_seconds=600))
    assert isinstance(found, Plan) and validate(blocksworld, init, found.actions, goal).ok
    assert plan(looping, ["handempty"], Tasks(["deeper(0)"]), small).timed_out


def test_a_dead_end_that_owed_its_failure_to_the_path_is_searched_again(tmp_path):
    # trip's first method, get_to(c), fails on the goal; inside it, get_to(b) failed only
    # because its way round (get_to(c) again) was cut as a loop of the get_to(c) around it.
    # The second method asks get_to(b) in the same state with the same tasks after it, and
    # there no get_to(c) is open: the way round is a plan, a -> d -> c -> b -> c.
    roads = written_domain(tmp_path, "roads",
        RING.split("method(get_to(L), arrived")[0]
        + "method(get_to(L), arrived, [at(L)], []).\n"
          "method(get_to(L), via, [road(M, L)], [get_to(M), drive(M, L)]).\n"
          "method(trip, direct, [], [get_to(c)]).\n"
          "method(trip, round, [], [get_to(b), drive(b, c)]).\n")
    state = ["place(a)", "place(b)", "place(c)", "place(d)", "at(a)",
             "road(a,d)", "road(d,c)", "road(c,b)", "road(b,c)"]
    result = plan(roads, state, Tasks(["trip"], goal=["visited(b)", "at(c)"]))
    assert isinstance(result, Plan), result.reason
    assert list(result.actions) == ["drive(a,d)", "drive(d,c)", "drive(c,b)", "drive(b,c)"]


TOLL = """
type(place).
predicate(at(place)).
predicate(road(place, place)).
operator(drive(A, B), [at(A), road(A, B)], [at(A)], [at(B)]).
cost(drive(a, d), 10).
cost(drive(c, d), 0.5).
cost(drive(_, _), 2).
"""
TOLL_STATE = ["place(a)", "place(b)", "place(c)", "place(d)", "at(a)",
              "road(a,d)", "road(a,b)", "road(b,c)", "road(c,d)"]


def cost_of(domain, actions) -> float:
    """What cost/2 says the actions cost, 1 for an action it says nothing of."""
    from midca.logic import prolog
    return sum(prolog.once("term_string(_A, T), ( current_predicate(M:cost/2), M:cost(_A, C), number(C) "
                           "-> true ; C = 1 )", M=domain.module, T=a)["C"] for a in actions)


def test_asp_switching_satelite_on_midway_neither_crashes_nor_loses_the_optimum(
        blocksworld, tmp_path, monkeypatch):
    # SatELite preprocessing is switched on once a horizon's search gets hard.  Switched
    # on in the middle of clasp's multi-shot search it crashed the process (a segmentation
    # fault): seen on this problem once the encoding lacks its redundant invariants, which
    # makes the search hard enough to switch.
    from midca.planners import asp
    text = asp.ENCODING.read_text()
    for rule in (":- group(G), #count{ F : member(G,F), holds(F,t) } > 1.",
                 ":- mutex(F,G), holds(F,t), holds(G,t)."):
        assert rule in text
        text = text.replace(rule, "")
    (tmp_path / "asp.lp").write_text(text)
    init, goal = random_problem(blocksworld, 10, 5)
    shortest = plan(blocksworld, init, goal, planner="asp")
    monkeypatch.setattr(asp, "ENCODING", tmp_path / "asp.lp")
    found = plan(blocksworld, init, goal, planner="asp")
    checked(blocksworld, init, goal, found)
    assert found.stats["satelite"] is not None and shortest.stats["optimal"] and found.stats["optimal"]
    assert len(found) == len(shortest) == 22


def test_asp_plans_the_cheapest_plan_not_the_shortest(tmp_path):
    # The toll road a -> d is one step but costs 10; the way round costs 2 + 2 + 0.5.
    toll = written_domain(tmp_path, "toll", TOLL)
    found = plan(toll, TOLL_STATE, ["at(d)"], planner="asp")
    checked(toll, TOLL_STATE, ["at(d)"], found)
    assert list(found.actions) == ["drive(a,b)", "drive(b,c)", "drive(c,d)"]
    assert found.cost == 4.5 == cost_of(toll, found.actions)


def test_asp_reports_what_its_plan_costs(tmp_path):
    # Every action costs 3: the shortest plan is the cheapest, and costs 3 a step, not 1.
    dear = written_domain(tmp_path, "dear", TOLL.split("cost(")[0] + "cost(drive(_, _), 3).\n")
    found = plan(dear, TOLL_STATE, ["at(d)"], planner="asp")
    checked(dear, TOLL_STATE, ["at(d)"], found)
    assert list(found.actions) == ["drive(a,d)"] and found.cost == 3
    htn_cost = plan(dear, TOLL_STATE, Tasks(["drive(a,b)", "drive(b,c)"])).cost
    assert htn_cost == 6 == cost_of(dear, ["drive(a,b)", "drive(b,c)"])


def cheapest_by_search(domain, state, goal) -> float | None:
    """The least cost of a plan, by uniform-cost search over the domain's ground actions:
    a check of the ASP planner that shares nothing with its encoding."""
    import heapq
    from midca.logic import prolog
    domain.set_state(state, goal)
    actions = prolog.once("ground_actions(M, actions(As))", M=domain.module)["As"]
    wanted = {g for g in goal if not g.startswith("not(")}
    unwanted = {g[4:-1] for g in goal if g.startswith("not(")}
    start = frozenset(state)
    frontier, seen = [(0, 0, start)], {start: 0}
    while frontier:
        cost, _, s = heapq.heappop(frontier)
        if wanted <= s and not unwanted & s:
            return cost
        if cost > seen[s]:
            continue
        for a in actions:
            if set(a["pre"]) <= s and not set(a["pre_not"]) & s:
                t = (s - set(a["del"])) | set(a["add"])
                if cost + a["cost"] < seen.get(t, float("inf")):
                    seen[t] = cost + a["cost"]
                    heapq.heappush(frontier, (cost + a["cost"], len(seen), t))
    return None


def held_at_either_end(init, goal, hold_first: bool, hold_last: bool):
    """The problem changed so that the hand holds a block initially, or at the end."""
    init, goal = list(init), list(goal)
    if hold_first:
        tops = sorted(a[6:-1] for a in init if a.startswith("clear("))
        x = tops[0]
        below = [a for a in init if a.startswith(f"on({x},") or a == f"ontable({x})"]
        init = [a for a in init if a not in below and a not in (f"clear({x})", "handempty")]
        init.append(f"holding({x})")
        if below[0].startswith("on("):
            init.append(f"clear({below[0][len(x) + 4:-1]})")
    if hold_last:
        under = {g.split(",")[1][:-1] for g in goal if g.startswith("on(")}
        x = sorted(g[g.index("(") + 1:g.index(",") if "," in g else -1] for g in goal
                   if g.startswith(("on(", "ontable(")))
        top = next(b for b in x if b not in under)
        goal = [g for g in goal if not g.startswith((f"on({top},", f"ontable({top})"))] + [f"holding({top})"]
    return init, goal


@settings(max_examples=20, deadline=None)
@given(blocks=st.integers(1, 4), seed=st.integers(0, 10**6), hold_first=st.booleans(),
       hold_last=st.booleans(), priced=st.booleans())
def test_asp_plans_cost_what_uniform_cost_search_finds(tmp_path_factory, blocksworld, blocks, seed,
                                                        hold_first, hold_last, priced):
    # One hand: each step is an action that takes the hand and one that gives it back, the
    # hand possibly holding a block at the start or at the end.  Costs make the cheapest plan
    # differ from the shortest: putting down and picking up cost less than stacking.
    init, goal = held_at_either_end(*random_problem(blocksworld, blocks, seed), hold_first, hold_last)
    domain = blocksworld
    if priced:
        text = (domains_root() / "blocksworld" / "domain.pl").read_text()
        domain = written_domain(tmp_path_factory.mktemp("bw"), "priced", text
                                + "cost(stack(_, _), 5).\ncost(unstack(_, _), 3).\ncost(putdown(_), 0.5).\n")
    found = plan(domain, init, goal, planner="asp")
    checked(domain, init, goal, found)
    assert found.cost == cheapest_by_search(domain, init, goal) == cost_of(domain, found.actions)
    assert found.stats["two_phase"] and found.stats["optimal"]


def test_asp_two_phase_steps_keep_instances_apart_that_share_a_name(tmp_path):
    # One arm: every action takes it or gives it back, so steps are of two phases.  fetch(X)
    # binds the place P in its precondition: fetching the key from the hall and from the
    # shed are two actions of one name, with their own effects.
    arm = written_domain(tmp_path, "arm",
        "type(thing).\ntype(place).\npredicate(at(thing, place)).\npredicate(held(thing)).\n"
        "predicate(free).\n"
        "operator(fetch(X), [free, at(X, P)], [free, at(X, P)], [held(X)]).\n"
        "operator(leave(X, P), [held(X), place(P)], [held(X)], [at(X, P), free]).\n")
    state = ["thing(key)", "thing(box)", "place(hall)", "place(shed)", "place(yard)", "free",
             "at(key,shed)", "at(box,hall)"]
    goal = ["at(key,yard)", "at(box,shed)"]
    found = plan(arm, state, goal, planner="asp")
    checked(arm, state, goal, found)
    assert found.stats["two_phase"] and found.stats["steps"] == 2
    assert sorted(found.actions) == ["fetch(box)", "fetch(key)", "leave(box,shed)", "leave(key,yard)"]


def test_asp_says_no_plan_fits_the_horizon_limit_when_too_many_goals_are_unmet(blocksworld):
    # each step of two actions puts at most one of the forty blocks in place: 20 actions are too few
    init, goal = random_problem(blocksworld, 40, 3)
    result = plan(blocksworld, init, goal, Limits(max_horizon=20), planner="asp")
    assert isinstance(result, Impasse) and not result.timed_out
    assert result.reason == "no plan of at most 20 steps (the horizon limit)"


def test_asp_analysis_says_from_which_step_an_action_may_be_done():
    from midca.planners.asp_analysis import Action, Task, earliest_steps

    def act(pre, adds):
        return Action("a", frozenset(pre), frozenset(), frozenset(), frozenset(adds), 1)

    # a chain 0 -> 1 -> 2 -> 3, and an action that needs an atom nothing gives
    chain = Task(["p0", "p1", "p2", "p3", "p4"], [act({0}, {1}), act({1}, {2}), act({2}, {3}), act({4}, {0})],
                 frozenset({0}), frozenset({3}), frozenset())
    assert earliest_steps(chain, [1, 1, 1, 1]) == {0: 1, 1: 2, 2: 3}
    # with two phases a step, phase 2 may use what phase 1 of the same step gave
    assert earliest_steps(chain, [1, 2, 1, 1]) == {0: 1, 1: 1, 2: 2}


def test_asp_analysis_gives_a_clique_that_adds_a_pair_or_two_as_those_pairs():
    from midca.planners.asp_analysis import few_pairs_apart
    # 0-3 and 4-7 exclude each other among themselves; {0, 4, 1, 5} adds four pairs (0-4,
    # 0-5, 1-4, 1-5), as many as it has members: it stays a group, as the others do
    kept, pairs = few_pairs_apart([[0, 1, 2, 3], [4, 5, 6, 7], [0, 4, 1, 5]])
    assert sorted(kept) == [[0, 1, 2, 3], [0, 4, 1, 5], [4, 5, 6, 7]] and pairs == []
    # {0, 4, 1}, the smallest and so the last, adds two (0-4, 1-4): it is those pairs
    kept, pairs = few_pairs_apart([[0, 4, 1], [0, 1, 2, 3], [4, 5, 6, 7]])
    assert kept == [[0, 1, 2, 3], [4, 5, 6, 7]] and sorted(pairs) == [(0, 4), (1, 4)]


def test_the_asp_planner_reads_clingos_conflicts_as_its_statistics_give_them():
    """The one statistic the planner reads (to turn SatELite on) is the one clingo keeps."""
    import clingo
    from midca.planners.asp import conflicts
    ctl = clingo.Control(["--warn=none"])
    # 7 pigeons, 6 holes: unsatisfiable, and only shown so after hundreds of conflicts
    ctl.add("base", [], "p(1..7). h(1..6). 1 { in(P,H) : h(H) } 1 :- p(P). "
                        ":- in(P,H), in(Q,H), P < Q.")
    ctl.ground([("base", [])])
    assert ctl.solve().unsatisfiable
    expected = ctl.statistics["solving"]["solvers"]["conflicts"]
    assert expected > 100
    assert conflicts(ctl) == expected

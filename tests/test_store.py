"""The state store the HTN planner and γ search over (midca/logic/pl/store.pl): backtracking
restores the facts and their order, other threads see the module's own facts, and plans
found over it hold when simulated.  Behaviour only: no test here asserts a time."""
from __future__ import annotations

import pytest

from midca.logic import prolog
from midca.logic.domain import Domain
from midca.planners import Impasse, Limits, Plan, Tasks, plan, validate

from conftest import random_problem

# A domain whose first method for `go` applies actions and then fails (the goal check
# rejects it), so that the plan found is the second method's, after the store has been
# taken back over actions; `mark` facts are added and deleted on the way.
DETOUR = """
type(place).
predicate(at(place)).
predicate(mark(place)).
predicate(clean).

operator(step(A, B), [at(A), A \\== B], [at(A), clean], [at(B), mark(B)]).
operator(wipe(A), [mark(A)], [mark(A)], [clean]).

method(go(L), long_way, [at(A), place(M), M \\== A, M \\== L], [step(A, M), step(M, L)]).
method(go(L), short_way, [at(A)], [step(A, L), wipe(L)]).
"""
DETOUR_STATE = ["place(a)", "place(b)", "place(c)", "at(a)", "clean"]


def written(tmp_path, name: str, text: str) -> Domain:
    (tmp_path / name).mkdir()
    (tmp_path / name / "domain.pl").write_text(text)
    return Domain.load(tmp_path / name)


def ask(query: str, **inputs):
    return prolog.once(query, **inputs)


@pytest.fixture
def detour(tmp_path):
    return written(tmp_path, "detour", DETOUR)


def test_backtracking_over_changes_restores_the_facts_and_their_order(detour):
    detour.set_state(DETOUR_STATE)
    r = ask("""midca_store:with_store(M, ( findall(_X, M:place(_X), _P0), findall(_Y, M:at(_Y), _A0),
                              ( midca_store:store_change([at(a), clean], [at(c), mark(c)], _Rm, _Ad),
                                findall(_Y, M:at(_Y), _A1), findall(_Z, M:mark(_Z), _K1),
                                midca_store:store_change([mark(c)], [mark(b), mark(c)], _, _),
                                findall(_Z, M:mark(_Z), _K2),
                                nb_setval(seen, [_Rm, _Ad, _A1, _K1, _K2]),
                                fail
                              ; true ),
                              findall(_Y, M:at(_Y), _A2), findall(_Z, M:mark(_Z), _K3),
                              ( M:clean -> C = yes ; C = no ) ), false),
               nb_getval(seen, _Seen),
               maplist(term_string, [_P0, _A0, _A2, _K3|_Seen], S)""", M=detour.module)
    p0, a0, a2, k3, removed, added, a1, k1, k2 = r["S"]
    assert removed == "[at(a),clean]" and added == "[at(c),mark(c)]"
    assert a0 == "[a]" and a1 == "[c]" and k1 == "[c]"
    assert k2 == "[b,c]"                 # deleted and added again: c comes after b, as assertz
    assert a2 == "[a]" and k3 == "[]" and r["C"] == "yes"
    assert p0 == "[a,b,c]"


def test_a_fact_there_already_is_not_added_and_one_missing_is_not_deleted(detour):
    detour.set_state(DETOUR_STATE)
    r = ask("midca_store:with_store(M, midca_store:store_change([mark(a)], [at(a)], _Rm, _Ad), false), "
            "maplist(term_string, [_Rm, _Ad], S)", M=detour.module)
    assert r["S"] == ["[]", "[]"]


def test_the_module_keeps_its_facts_unless_the_store_is_kept(detour):
    detour.set_state(DETOUR_STATE)
    ask("midca_store:with_store(M, midca_store:store_change([at(a)], [at(b)], _, _), false)", M=detour.module)
    assert "at(a)" in detour.state() and "at(b)" not in detour.state()
    ask("midca_store:with_store(M, midca_store:store_change([at(a)], [at(b)], _, _), true)", M=detour.module)
    assert "at(b)" in detour.state() and "at(a)" not in detour.state()
    with pytest.raises(prolog.QueryError):          # an error inside: the facts as they were
        ask("midca_store:with_store(M, ( midca_store:store_change([at(b)], [at(c)], _, _), X is 1/0, X > 0 ), true)",
            M=detour.module)
    assert "at(b)" in detour.state() and "at(c)" not in detour.state()


def test_other_threads_see_the_modules_facts_while_a_store_is_open(detour):
    detour.set_state(DETOUR_STATE)
    r = ask("""midca_store:with_store(M, ( midca_store:store_change([at(a)], [at(b)], _, _),
                              findall(_X, M:at(_X), _Here),
                              thread_create(findall(_Y, M:at(_Y), _There), _Id, []),
                              thread_join(_Id, _),
                              thread_self(_Me),
                              thread_create(( findall(_Y, M:at(_Y), _L), thread_send_message(_Me, there(_L)) ),
                                            _Id2, []),
                              thread_join(_Id2, _), thread_get_message(there(_There2)) ), false),
               maplist(term_string, [_Here, _There2], S)""", M=detour.module)
    assert r["S"] == ["[b]", "[a]"]


def test_one_store_at_a_time_in_a_thread(detour):
    detour.set_state(DETOUR_STATE)
    with pytest.raises(prolog.QueryError, match="store"):
        ask("midca_store:with_store(M, midca_store:with_store(M, true, false), false)", M=detour.module)
    ask("midca_store:with_store(M, true, false)", M=detour.module)        # and it is closed after


def test_a_plan_found_after_backtracking_over_actions_holds_when_simulated(detour):
    # long_way visits another place and leaves two marks; the goal wants none: the planner
    # must take both steps back and the second method must see the state as it was.
    result = plan(detour, DETOUR_STATE, Tasks(["go(c)"], goal=["at(c)", "clean"]))
    assert isinstance(result, Plan), result
    assert list(result.actions) == ["step(a,c)", "wipe(c)"]
    assert detour.state() == frozenset(DETOUR_STATE)      # planning leaves the state it was given
    v = validate(detour, DETOUR_STATE, result.actions, ["at(c)", "clean"])
    assert v.ok, v.reason
    assert v.transition.state == {"place(a)", "place(b)", "place(c)", "at(c)", "clean"}


# A method whose precondition has two solutions, the second its last one and deterministic
# (the facts of one first argument), before a method that never applies: the first binding
# fails, the second must be tried.  And one where every binding fails but a later method
# applies: the later method must be tried.
LAST_BINDING = """
type(thing).
predicate(has(thing, thing)).
predicate(good(thing)).
predicate(done).

operator(use(X), [has(me, X), good(X)], [has(me, X)], [done]).
operator(drop(X), [has(me, X)], [has(me, X)], [done]).

method(work, pick, [has(me, X)], [use(X)]).
method(work, never, [done], []).

method(chore, pick, [has(me, X)], [use(X)]).
method(chore, fallback, [has(me, a)], [drop(a)]).
"""
THINGS = ["thing(me)", "thing(a)", "thing(b)", "has(me,a)", "has(me,b)"]


def test_the_last_solution_of_a_method_is_tried_when_no_later_method_applies(tmp_path):
    d = written(tmp_path, "last", LAST_BINDING)
    state = THINGS + ["good(b)"]
    result = plan(d, state, Tasks(["work"]))
    assert isinstance(result, Plan), result
    assert list(result.actions) == ["use(b)"]
    assert validate(d, state, result.actions, ["done"]).ok


def test_a_later_method_is_tried_when_every_binding_of_the_first_fails(tmp_path):
    d = written(tmp_path, "later", LAST_BINDING)
    result = plan(d, THINGS, Tasks(["chore"]))              # nothing is good: use/1 never applies
    assert isinstance(result, Plan), result
    assert list(result.actions) == ["drop(a)"]
    assert isinstance(plan(d, THINGS, Tasks(["work"])), Impasse)


# Tail recursion keeps every task above the current one open: the loop check must still
# find a loop when more than 32 tasks are open (the open tasks then have an index).
CHAIN = """
type(n).
predicate(at(n)).
predicate(next(n, n)).

operator(hop(A, B), [at(A), next(A, B)], [at(A)], [at(B)]).

method(walk, stop, [at(n0)], []).
method(walk, on, [at(A), next(A, B)], [hop(A, B), walk]).
"""


@pytest.mark.parametrize("length", [5, 40])
def test_a_loop_is_cut_however_many_tasks_are_open(tmp_path, length):
    d = written(tmp_path, f"chain{length}", CHAIN)
    nodes = [f"n{i}" for i in range(1, length + 1)]
    ring = list(zip(nodes, nodes[1:] + nodes[:1]))         # n1 -> ... -> nL -> n1: no n0
    state = [f"n({n})" for n in ["n0", *nodes]] + ["at(n1)"] + [f"next({a},{b})" for a, b in ring]
    result = plan(d, state, Tasks(["walk"]), Limits(max_seconds=60, max_nodes=100_000))
    assert isinstance(result, Impasse) and not result.timed_out, result
    assert "a loop" in result.reason
    exit_state = state + [f"next(n{length},n0)"]          # a way out at the end of the ring
    result = plan(d, exit_state, Tasks(["walk"]), Limits(max_seconds=60, max_nodes=100_000))
    assert isinstance(result, Plan), result
    assert validate(d, exit_state, result.actions, ["at(n0)"]).ok


def test_checking_reports_the_failing_step_and_the_state_before_it(blocksworld):
    state = ["block(a)", "block(b)", "ontable(a)", "ontable(b)", "clear(a)", "clear(b)", "handempty"]
    t = blocksworld.apply(state, ["pickup(a)", "stack(a,b)", "pickup(a)"])
    assert not t.ok and t.failed_step == 3 and t.failed_action == "pickup(a)"
    assert t.state == {"block(a)", "block(b)", "ontable(b)", "on(a,b)", "clear(a)", "handempty"}
    assert "precondition" in t.reason
    assert blocksworld.apply(state, []).state == frozenset(state)
    assert blocksworld.state() == frozenset(state)        # the module keeps the state it was given


def test_random_plans_and_their_simulation_agree(blocksworld):
    problems = [random_problem(blocksworld, blocks, seed) for blocks, seed in [(30, 1), (200, 2), (1000, 3)]]
    results = [plan(blocksworld, init, goal) for init, goal in problems]
    # the last plan's text is remembered and not read again; the others are read
    for (init, goal), result in zip(problems, results):
        assert isinstance(result, Plan), result
        v = validate(blocksworld, init, result.actions, goal)
        assert v.ok, v.reason
        bad = list(result.actions)
        i = len(bad) // 2
        bad[i], bad[i + 1] = bad[i + 1], bad[i]
        broken = validate(blocksworld, init, bad, goal)
        assert not broken.ok and broken.transition.failed_step == i + 1
        assert broken.transition.failed_action == bad[i]


# Eight objects in eight places, swapped at random: states that differ only by which object
# is where.  Each state must have its own hash (the loop check and the dead-end memo take
# two states with one hash for the same state); 24 bits of hash would give a dozen clashes.
PLACES = """
type(obj).
type(place).
predicate(pos(obj, place)).

operator(swap(A, B, P, Q), [pos(A, P), pos(B, Q)], [pos(A, P), pos(B, Q)], [pos(A, Q), pos(B, P)]).
"""
SWAPS = r"""
'$test_swaps'(0, _, Seen, Seen) :- !.
'$test_swaps'(N, Perm0, Seen0, Seen) :-
    random_between(1, 8, I), random_between(1, 7, J0), ( J0 >= I -> J is J0 + 1 ; J = J0 ),
    nth1(I, Perm0, P), nth1(J, Perm0, Q), atom_concat(o, I, A), atom_concat(o, J, B),
    midca_store:store_change([pos(A, P), pos(B, Q)], [pos(A, Q), pos(B, P)], [_, _], [_, _]),
    length(Perm0, L), numlist(1, L, Is),
    maplist('$test_swapped'(I, J, P, Q, Perm0), Is, Perm),
    midca_store:store_hash(H),
    N1 is N - 1,
    '$test_swaps'(N1, Perm, [H-Perm|Seen0], Seen).

'$test_swapped'(I, J, P, Q, Perm0, K, X) :-
    (   K =:= I -> X = Q ; K =:= J -> X = P ; nth1(K, Perm0, X) ).
"""


def test_states_that_swap_objects_have_hashes_of_their_own(tmp_path):
    d = written(tmp_path, "places", PLACES)
    objects, places = [f"o{i}" for i in range(1, 9)], [f"p{i}" for i in range(1, 9)]
    state = [f"obj({o})" for o in objects] + [f"place({p})" for p in places] \
        + [f"pos({o},{p})" for o, p in zip(objects, places)]
    d.set_state(state)
    helper = tmp_path / "swaps.pl"
    helper.write_text(SWAPS)
    prolog.once("load_files(F, [module(user), silent(true)])", F=str(helper))
    r = ask("set_random(seed(7)), "
            "midca_store:with_store(M, '$test_swaps'(30000, [p1,p2,p3,p4,p5,p6,p7,p8], [], _Seen), false), "
            "findall(_H, member(_H-_, _Seen), _Hs), sort(_Hs, _H1), length(_H1, Hashes), "
            "findall(_P, member(_-_P, _Seen), _Ps), sort(_Ps, _P1), length(_P1, States), "
            "sort(_Seen, _S1), length(_S1, Pairs)", M=d.module)
    assert r["States"] > 10000
    assert r["Hashes"] == r["States"] == r["Pairs"]

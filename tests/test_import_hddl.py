"""HDDL and PDDL into midca (midca.lang, `midca import`): the IPC 2020 total-order sample
translates and loads, the mapping keeps HDDL's meaning, and what cannot be translated is an
error at its file and line."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from conftest import midca
from midca import lang
from midca.errors import KbError, UsageError
from midca.lang import sexpr
from midca.logic import prolog
from midca.logic.domain import Domain, Problem

SAMPLE = Path(__file__).resolve().parents[2] / "shared" / "ipc2020-sample"
needs_sample = pytest.mark.skipif(not SAMPLE.is_dir(),
                                  reason=f"the IPC 2020 sample is not at {SAMPLE}")


def problems_of(folder: Path) -> list[tuple[Path, Path]]:
    """(domain file, problem file) of each problem of a sample folder: a problem's own
    domain file when it has one (p01-domain.hddl, domain-p01.hddl), else domain.hddl."""
    pairs = []
    for p in sorted(folder.glob("*.hddl")):
        if "domain" in p.stem:
            continue
        own = [folder / f"{p.stem}-domain.hddl", folder / f"domain-{p.stem}.hddl",
               folder / f"domain_{p.stem}.hddl"]
        pairs.append((next((d for d in own if d.is_file()), folder / "domain.hddl"), p))
    return pairs


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    """Every problem of the eight sample domains, translated: {sample folder: [Translation]},
    one translation (one midca folder) per domain file, with all the problems of that file."""
    if not SAMPLE.is_dir():
        pytest.skip(f"the IPC 2020 sample is not at {SAMPLE}")
    out = tmp_path_factory.mktemp("ipc")
    done = {}
    for folder in sorted(p for p in SAMPLE.iterdir() if p.is_dir()):
        by_domain: dict[Path, list[Path]] = {}
        for d, p in problems_of(folder):
            by_domain.setdefault(d, []).append(p)
        done[folder.name] = []
        for i, (d, ps) in enumerate(sorted(by_domain.items())):
            target = out / f"{folder.name.lower()}{'' if i == 0 else f'-{i}'}"
            done[folder.name].append(lang.translation(d, ps, target))
    return done


# --- the eight domains ---------------------------------------------------------------------

@needs_sample
def test_every_problem_of_the_sample_translates_and_loads(sample):
    assert len(sample) == 8
    total = 0
    for name, translations in sample.items():
        for t in translations:
            domain = Domain.load(t.folder)
            try:
                described = domain.describe()
                assert len(described["operators"]) == len(t.domain.actions), name
                for source, path in t.problems:
                    problem = Problem.load(path)
                    assert problem.init and (problem.tasks or problem.goal), path
                    assert len(problem.tasks) == len(source.tasks)
                    assert not domain.bad_literals(problem.init), path
                    assert not domain.bad_literals(problem.goal), path
                    total += 1
            finally:
                domain.unload()
    assert total == sum(len(problems_of(f)) for f in SAMPLE.iterdir() if f.is_dir()) == 220


@needs_sample
def test_midca_check_finds_every_translated_sample_domain_clean(sample):
    for translations in sample.values():
        for t in translations:
            r = midca("check", str(t.folder))
            assert r.returncode == 0 and r.stdout == "", (t.folder, r.stdout, r.stderr)
            assert "clean" in r.stderr


@needs_sample
def test_objects_have_facts_of_their_type_and_every_ancestor(sample):
    depots = sample["Depots"][0]
    init = Problem.load(depots.folder / "problems" / "p01.pl").init
    crates = [a[len("crate("):-1] for a in init if a.startswith("crate(")]
    assert crates
    for c in crates:     # crate - surface - locatable - object
        assert {f"surface({c})", f"locatable({c})", f"object({c})"} <= init
    assert all(not a.startswith("pallet(") or f"surface({a[7:-1]})" in init for a in init)
    childsnack = sample["Childsnack"][0]     # its constant kitchen - place, in every problem
    for _, path in childsnack.problems:
        assert {"place(kitchen)", "object(kitchen)"} <= Problem.load(path).init


@needs_sample
def test_ordering_constraints_are_sorted_into_the_total_order(sample):
    """Transport's problems list their tasks out of order and sort them with :ordering."""
    transport = sample["Transport"][0]
    checked = 0
    for source, path in transport.problems:
        text = Path(source.file).read_text().lower()
        htn = text.split("(:htn", 1)[1].split("(:init", 1)[0]
        if ":ordering" not in htn:
            continue                       # pfile31 to pfile40 give their tasks in order
        ids = dict(re.findall(r"\((task\d+)\s+\((deliver [^()]*)\)\)", htn))
        pairs = re.findall(r"\(<\s*(task\d+)\s+(task\d+)\s*\)", htn)
        tasks = Problem.load(path).tasks
        written = [f"deliver({','.join(ids[i].split()[1:])})" for i in ids]
        assert len(ids) == len(tasks)
        assert sorted(tasks) == sorted(written)
        for a, b in pairs:
            ta, tb = (f"deliver({','.join(ids[x].split()[1:])})" for x in (a, b))
            assert tasks.index(ta) < tasks.index(tb), (path, a, b)
        checked += bool(pairs) and [written] != [list(tasks)]
    assert checked > 0            # some problems are listed out of order, and were sorted


@needs_sample
def test_preconditions_bind_every_variable_before_a_negation_or_comparison(sample):
    """Left to right: a type guard for every parameter, and nothing negated or compared
    before all its variables are bound."""
    for name, translations in sample.items():
        for t in translations:
            domain = Domain.load(t.folder)
            try:
                clauses = prolog.once(
                    "findall([_K, _HT, _GTs], ((M:operator(_H, _P, _, _), _K = operator ; "
                    "M:method(_H, _, _P, _), _K = method), copy_term(_H-_P, _H1-_P1), "
                    "numbervars(_H1-_P1, 0, _), format(string(_HT), '~q', [_H1]), "
                    "findall(_GT, (member(_G, _P1), format(string(_GT), '~q', [_G])), _GTs)), Cs)",
                    M=domain.module)["Cs"]
            finally:
                domain.unload()
            assert len(clauses) == len(t.domain.actions) + len(t.domain.methods)
            for kind, head, goals in clauses:
                bound: set[str] = set()
                guarded: set[str] = set()
                for g in goals:
                    names = set(re.findall(r"(?<![\w'])[A-Z]\w*", g))
                    if g.startswith("\\+") or "==" in g:
                        assert names <= bound, (name, kind, head, g, goals)
                    else:
                        bound |= names
                        if re.fullmatch(r"\w+\([A-Z]\w*\)", g):
                            guarded |= names
                head_vars = set(re.findall(r"(?<![\w'])[A-Z]\w*", head))
                assert head_vars <= guarded, (name, kind, head, goals)


@needs_sample
def test_what_earlier_subtasks_cannot_change_is_asked_when_a_method_is_chosen(sample):
    """m_deliver_ordering_0 (get_to(V, L1), load(V, L1, P), ...) names its vehicle and its
    pick-up place in no precondition.  load has one method, pick_up, which needs the package
    at L1 and room in V: no action get_to may do changes either (it moves vehicles, not
    packages, and changes no capacity), so both are asked when deliver is chosen."""
    transport = sample["Transport"][0]
    domain = Domain.load(transport.folder)
    try:
        problem = Problem.load(transport.folder / "problems" / "pfile01.pl")
        answers = domain.ask(problem.init, "method(deliver(package_0, city_loc_0), "
                                           "m_deliver_ordering_0, _Pre, [First|_]), "
                                           "maplist(call, _Pre), First = get_to(V, L1)")
    finally:
        domain.unload()
    vehicles = {a[8:-1] for a in problem.init if a.startswith("vehicle(")}
    [where] = [a[len("at(package_0,"):-1] for a in problem.init if a.startswith("at(package_0,")]
    assert {(a["V"], a["L1"]) for a in answers} == {(v, where) for v in vehicles}


def test_a_method_parameter_only_in_subtasks_ranges_over_its_type(tmp_path):
    # visit's ?via is in no precondition, and go has two methods: nothing can be pulled up,
    # and every place is an instance of the method.
    d = write(tmp_path, "d.hddl", """\
(define (domain walk) (:requirements :typing :hierarchy)
  (:types place)
  (:predicates (at ?p - place) (seen ?p - place))
  (:task visit :parameters (?to - place))
  (:task go :parameters (?to - place))
  (:method by-way-of :parameters (?to ?via - place) :task (visit ?to)
    :ordered-subtasks (and (go ?via) (go ?to)))
  (:method walk :parameters (?to - place) :task (go ?to) :ordered-subtasks (and (step ?to)))
  (:method stay :parameters (?to - place) :task (go ?to) :precondition (at ?to) :ordered-subtasks (and))
  (:action step :parameters (?to - place) :precondition (not (at ?to)) :effect (and (at ?to) (seen ?to))))
""")
    p = write(tmp_path, "p.hddl", """\
(define (problem three) (:domain walk) (:objects a b c - place)
  (:htn :ordered-subtasks (and (visit c))) (:init (at a)))
""")
    lang.translate(d, [p], tmp_path / "walk")
    domain = Domain.load(tmp_path / "walk")
    try:
        init = Problem.load(tmp_path / "walk" / "problems" / "p.pl").init
        answers = domain.ask(init, "method(visit(c), by_way_of, _Pre, [go(Via)|_]), maplist(call, _Pre)")
    finally:
        domain.unload()
    assert sorted(a["Via"] for a in answers) == ["a", "b", "c"]


@needs_sample
def test_translated_domains_can_be_planned_for_directly(tmp_path):
    from midca.planners import Limits, Plan, Tasks, plan, validate
    d = SAMPLE / "Transport"
    domain, problem, names = lang.load(d / "domain.hddl", d / "pfile01.hddl")
    try:
        assert domain.name == "domain_htn" and problem.tasks
        found = plan(domain, problem.init, Tasks(problem.tasks), Limits(max_seconds=20))
        assert isinstance(found, Plan) and len(found) > 0
        assert validate(domain, problem.init, found.actions, problem.goal).ok
        assert names.to_source("pick_up") == "pick_up"
    finally:
        domain.unload()
    barman = lang.translation(SAMPLE / "Barman-BDI" / "domain.hddl", [], tmp_path / "barman").names
    assert barman.to_midca("pour-shot-to-clean-shaker") == "pour_shot_to_clean_shaker"
    assert barman.to_source("pour_shot_to_clean_shaker") == "pour-shot-to-clean-shaker"
    assert barman.to_source("makeandpourcocktail") == "MakeAndPourCocktail"
    # its type and its predicate `ingredient` are both facts of a state: the type is renamed
    assert barman.to_midca("ingredient", "predicate") == "ingredient"
    assert barman.to_midca("ingredient", "type") == "ingredient_"
    assert barman.to_source("ingredient_") == "ingredient"


# --- PDDL, and what the mapping does --------------------------------------------------------

BLOCKS = """\
; a typed blocks world, with a negative precondition and an equality
(define (domain Blocks)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types block)
  (:predicates (on ?x - block ?y - block) (on-table ?x - block) (clear ?x - block)
               (hand-empty) (holding ?x - block))
  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (on-table ?x) (hand-empty))
    :effect (and (not (on-table ?x)) (not (clear ?x)) (not (hand-empty)) (holding ?x)))
  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (hand-empty) (on-table ?x)))
  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y) (not (= ?x ?y)))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (hand-empty) (on ?x ?y)))
  (:action unstack
    :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (hand-empty) (not (holding ?y)))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (hand-empty)) (not (on ?x ?y)))))
"""

SUSSMAN = """\
(define (problem Sussman) (:domain blocks)
  (:objects A B C - block)
  (:init (clear C) (on C A) (on-table A) (clear B) (on-table B) (hand-empty))
  (:goal (and (on A B) (on B C))))
"""


def write(folder: Path, name: str, text: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(text)
    return path


def test_a_pddl_domain_is_planned_by_the_asp_planner(tmp_path):
    from midca.planners import Plan, plan, validate
    d, p = write(tmp_path, "domain.pddl", BLOCKS), write(tmp_path, "sussman.pddl", SUSSMAN)
    names = lang.translate(d, [p], tmp_path / "blocks", language="pddl")
    text = (tmp_path / "blocks" / "domain.pl").read_text()
    assert "operator(stack(X, Y),\n" in text and "X \\== Y" in text and "\\+ holding(Y)" in text
    domain = Domain.load(tmp_path / "blocks")
    try:
        problem = Problem.load(tmp_path / "blocks" / "problems" / "sussman.pl")
        assert problem.goal == ("on(a,b)", "on(b,c)") and not problem.tasks
        found = plan(domain, problem.init, problem.goal, planner="asp")
        assert isinstance(found, Plan) and len(found) == 6
        assert validate(domain, problem.init, found.actions, problem.goal).ok
        assert [names.to_source(a.split("(")[0]) for a in found.actions][:2] == ["unstack", "put-down"]
    finally:
        domain.unload()
    assert midca("check", str(tmp_path / "blocks")).returncode == 0
    assert "source_name(pick_up, 'pick-up')." in (tmp_path / "blocks" / "names.pl").read_text()


def test_constant_action_costs_become_cost_facts(tmp_path):
    from midca.planners import Plan, plan
    costly = BLOCKS.replace("(:types block)", "(:types block)\n  (:functions (total-cost) - number)")
    costly = costly.replace("(not (hand-empty)) (holding ?x)))", "(not (hand-empty)) (holding ?x)\n"
                            "              (increase (total-cost) 3)))", 1)
    d = write(tmp_path, "domain.pddl", costly)
    p = write(tmp_path, "p.pddl", SUSSMAN.replace("(hand-empty))", "(hand-empty) (= (total-cost) 0))")
              .replace("(on B C)))", "(on B C)))\n  (:metric minimize (total-cost))"))
    lang.translate(d, [p], tmp_path / "costly")
    assert "cost(pick_up(X), 3).\n" in (tmp_path / "costly" / "domain.pl").read_text()
    domain = Domain.load(tmp_path / "costly")
    try:
        problem = Problem.load(tmp_path / "costly" / "problems" / "p.pl")
        assert domain.ask(problem.init, "cost(pick_up(a), C)") == [{"C": 3}]
        assert domain.ask(problem.init, "cost(stack(a, b), C)") == []    # 1, midca's default
        assert isinstance(plan(domain, problem.init, problem.goal, planner="asp"), Plan)
    finally:
        domain.unload()


ROOMS = """\
(define (domain rooms)
  (:requirements :typing :negative-preconditions :equality :universal-preconditions
                 :existential-preconditions :disjunctive-preconditions)
  (:types room thing - object box - thing)
  (:constants hall - room)
  (:predicates (in ?t - thing ?r - room) (tidy ?t - thing) (open ?r - room) (lit ?r - room))
  (:action shut
    :parameters (?r - room)
    :precondition (forall (?t - thing) (imply (in ?t ?r) (tidy ?t)))
    :effect (not (open ?r)))
  (:action enter
    :parameters (?r - room)
    :precondition (and (exists (?b - box) (in ?b ?r)) (not (= ?r hall)))
    :effect (lit ?r))
  (:action leave
    :parameters (?r - room)
    :precondition (and (not (exists (?t - thing) (and (in ?t ?r) (not (tidy ?t)))))
                       (or (lit ?r) (open ?r)))
    :effect (not (lit ?r))))
"""

ROOMS_PROBLEM = """\
(define (problem two) (:domain rooms)
  (:objects kitchen - room sock - thing crate - box)
  (:init (in sock kitchen) (in crate kitchen) (tidy crate) (open kitchen))
  (:goal (not (open kitchen))))
"""


def test_forall_exists_or_and_imply_keep_their_meaning(tmp_path):
    d, p = write(tmp_path, "rooms.pddl", ROOMS), write(tmp_path, "two.pddl", ROOMS_PROBLEM)
    lang.translate(d, [p], tmp_path / "rooms", language="pddl")
    text = (tmp_path / "rooms" / "domain.pl").read_text()
    assert "forall((in(T, R), thing(T)), tidy(T))" in text
    assert "\\+ (in(T, R), thing(T), \\+ tidy(T))" in text
    domain = Domain.load(tmp_path / "rooms")
    try:
        init = Problem.load(tmp_path / "rooms" / "problems" / "two.pl").init
        assert {"room(hall)", "box(crate)", "thing(crate)", "object(crate)"} <= init
        assert domain.describe()["operators"] == ["enter/1", "leave/1", "shut/1"]
        ok = lambda state, action: domain.apply(state, [action]).ok  # noqa: E731
        assert not ok(init, "shut(kitchen)")                   # the sock is not tidy
        assert ok(init | {"tidy(sock)"}, "shut(kitchen)")
        assert ok(init, "shut(hall)")                          # nothing in the hall
        assert ok(init, "enter(kitchen)")                      # a box is in it
        assert not ok(init, "enter(hall)")                     # no box, and it is the hall
        assert not ok(init, "leave(kitchen)")                  # something untidy in it
        assert ok(init | {"tidy(sock)"}, "leave(kitchen)")     # open, and all tidy
        assert not ok(init - {"open(kitchen)"} | {"tidy(sock)"}, "leave(kitchen)")
        assert ok(init - {"open(kitchen)"} | {"tidy(sock)", "lit(kitchen)"}, "leave(kitchen)")
    finally:
        domain.unload()


ROOM_LAMPS = """\
; quantifiers and a disjunction over what the actions change (on), for the ASP planner
(define (domain lamps)
  (:requirements :typing :negative-preconditions :universal-preconditions
                 :existential-preconditions :disjunctive-preconditions)
  (:types lamp room)
  (:predicates (on ?l - lamp) (in ?l - lamp ?r - room) (key ?l - lamp) (dark ?r - room)
               (shown ?r - room) (checked ?r - room))
  (:action switch-on :parameters (?l - lamp) :precondition (not (on ?l)) :effect (on ?l))
  (:action switch-off :parameters (?l - lamp) :precondition (on ?l) :effect (not (on ?l)))
  (:action sleep :parameters (?r - room)
    :precondition (not (exists (?l - lamp) (and (in ?l ?r) (on ?l))))
    :effect (dark ?r))
  (:action show :parameters (?r - room)
    :precondition (exists (?l - lamp) (and (in ?l ?r) (or (on ?l) (key ?l))))
    :effect (shown ?r))
  (:action check :parameters (?r - room)
    :precondition (forall (?l - lamp) (imply (in ?l ?r) (on ?l)))
    :effect (checked ?r)))
"""

EVENING = """\
(define (problem evening) (:domain lamps)
  (:objects a b c d - lamp hall den - room)
  (:init (in a hall) (in b hall) (in c den) (in d den) (on a) (on c) (key d))
  (:goal (and (dark hall) (checked den) (shown hall))))
"""


def test_the_asp_planner_grounds_quantifiers_over_what_actions_change(tmp_path):
    from midca.planners import Plan, plan, validate
    d, p = write(tmp_path, "lamps.pddl", ROOM_LAMPS), write(tmp_path, "evening.pddl", EVENING)
    lang.translate(d, [p], tmp_path / "lamps", language="pddl")
    domain = Domain.load(tmp_path / "lamps")
    try:
        problem = Problem.load(tmp_path / "lamps" / "problems" / "evening.pl")
        found = plan(domain, problem.init, problem.goal, planner="asp")
        assert isinstance(found, Plan), found.reason
        assert validate(domain, problem.init, found.actions, problem.goal).ok
        # The hall shown while a is on, then a off and the hall dark; d on and the den checked.
        assert len(found) == 5
        steps = list(found.actions)
        assert steps.index("show(hall)") < steps.index("switch_off(a)") < steps.index("sleep_(hall)")
        assert steps.index("switch_on(d)") < steps.index("check(den)")
        ok = lambda state, action: domain.apply(state, [action]).ok  # noqa: E731
        assert not ok(problem.init, "sleep_(hall)") and ok(problem.init - {"on(a)"}, "sleep_(hall)")
        assert ok(problem.init - {"on(c)"}, "show(den)")            # d's key is enough
        assert not ok(problem.init - {"on(a)"}, "show(hall)")
    finally:
        domain.unload()


NAMES = """\
(define (domain Odd-Names)
  (:requirements :typing)
  (:types number a-b - object a_b - object)
  (:constants 1st - number)
  (:predicates (member ?x - number ?y - number) (a-b ?x - a-b) (achieve ?x - a_b) (Is ?x - a_b))
  (:action achieve
    :parameters (?x - a_b)
    :precondition (achieve ?x)
    :effect (a-b ?x))
  (:action check
    :parameters (?y-1 - number)
    :precondition (member 1st ?y-1)
    :effect ()))
"""


def test_names_that_clash_get_a_suffix_and_names_pl_says_what_they_were(tmp_path):
    d = write(tmp_path, "odd.pddl", NAMES)
    p = write(tmp_path, "p.pddl", "(define (problem p) (:domain odd-names) (:objects x - a_b mod - number)"
                                  " (:init (member 1st mod)) (:goal (a-b x)))")
    names = lang.translate(d, [p], tmp_path / "odd", language="pddl")
    assert names.to_midca("number", "type") == "number_"          # number/1 is built in
    assert names.to_midca("member", "predicate") == "member_"     # so is member/2
    assert names.to_midca("achieve", "predicate") == "achieve_"   # midca's achieve/1
    assert names.to_midca("achieve", "action") == "achieve_"
    assert names.to_midca("a-b", "predicate") == "a_b"            # first declared keeps it ...
    assert names.to_midca("a-b", "type") == "a_b_"                # ... a type of the same name not
    assert names.to_midca("a_b", "type") == "a_b__"               # and the other a_b after both
    assert names.to_source("a_b__") == "a_b" and names.to_source("a_b_") == "a-b"
    assert names.to_source("is") == "Is"
    text = (tmp_path / "odd" / "domain.pl").read_text()
    assert "'1st'" in text and "Y_1" in text
    pl_names = (tmp_path / "odd" / "names.pl").read_text()
    assert "source_name(number_, 'number')." in pl_names and "source_name(a_b_, 'a-b')." in pl_names
    assert "init([\n" in (tmp_path / "odd" / "problems" / "p.pl").read_text()
    domain = Domain.load(tmp_path / "odd")
    try:
        problem = Problem.load(tmp_path / "odd" / "problems" / "p.pl")
        assert {"number_('1st')", "number_(mod)", "member_('1st',mod)"} <= problem.init
        assert domain.apply(problem.init | {"achieve_(x)"}, ["achieve_(x)", "check(mod)"]).ok
        assert not domain.apply(problem.init, ["check('1st')"]).ok
        assert domain.ask(problem.init, "source_name(number_, S)") == [{"S": "number"}]
    finally:
        domain.unload()


HTN = """\
(define (domain post)
  (:requirements :typing :hierarchy :negative-preconditions)
  (:types parcel place)
  (:predicates (at ?p - parcel ?l - place) (sorted ?p - parcel))
  (:task send :parameters (?p - parcel ?to - place))
  (:task tidy :parameters ())
  (:method by-hand
    :parameters (?p - parcel ?from ?to - place)
    :task (send ?p ?to)
    :precondition (at ?p ?from)
    :constraints (not (= ?from ?to))
    :subtasks (and (t3 (drop ?p ?to)) (t1 (sort ?p)) (t2 (take ?p ?from)))
    :ordering (and (< t2 t3) (< t1 t2)))
  (:method already-there
    :parameters (?p - parcel ?to - place)
    :task (send ?p ?to)
    :precondition (at ?p ?to)
    :ordered-subtasks (and))
  (:method nothing
    :parameters ()
    :task (tidy)
    :ordered-tasks ())
  (:action sort :parameters (?p - parcel) :precondition (not (sorted ?p)) :effect (sorted ?p))
  (:action take :parameters (?p - parcel ?l - place) :precondition (at ?p ?l) :effect (not (at ?p ?l)))
  (:action drop :parameters (?p - parcel ?l - place) :effect (at ?p ?l)))
"""


def test_htn_methods_take_their_ordering_constraints_and_constraints(tmp_path):
    d = write(tmp_path, "post.hddl", HTN)
    p = write(tmp_path, "p1.hddl", """(define (problem p1) (:domain post)
      (:objects letter - parcel home office - place)
      (:htn :parameters () :subtasks (and (b (tidy)) (a (send letter office))) :ordering (< a b))
      (:init (at letter home)))""")
    lang.translate(d, [p], tmp_path / "post")
    text = (tmp_path / "post" / "domain.pl").read_text()
    assert ("method(send(P, To), by_hand,\n"
            # the last: the precondition of sort(P), the first subtask, pulled up
            "       [at(P, From), parcel(P), place(From), place(To), From \\== To, \\+ sorted(P)],\n"
            "       [sort(P), take(P, From), drop(P, To)]).") in text
    assert ("method(send(P, To), already_there,\n"
            "       [at(P, To), parcel(P), place(To)],\n"
            "       []).") in text
    assert "method(tidy, nothing,\n       [],\n       [])." in text
    problem = Problem.load(tmp_path / "post" / "problems" / "p1.pl")
    assert problem.tasks == ("send(letter,office)", "tidy")
    assert "goal(" not in (tmp_path / "post" / "problems" / "p1.pl").read_text()
    assert midca("check", str(tmp_path / "post")).returncode == 0


def test_parameters_of_the_initial_network_are_bound_by_the_planner(tmp_path):
    # As Woodworking's problems do: the network leaves where the letter goes open.
    d = write(tmp_path, "post.hddl", HTN)
    p = write(tmp_path, "p2.hddl", """(define (problem p2) (:domain post)
      (:objects letter - parcel home office - place)
      (:htn :parameters (?where - place) :ordered-subtasks (and (a (send letter ?where))))
      (:init (at letter home))
      (:goal (at letter office)))""")
    r = midca("plan", str(d), str(p), "--format", "ipc")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "send letter office -> by-hand" in r.stdout          # the goal chose the place
    (tmp_path / "p2.plan").write_text(r.stdout)
    assert midca("validate", str(d), str(p), str(tmp_path / "p2.plan")).returncode == 0


def test_the_agent_carries_out_an_imported_problems_tasks_and_reaches_its_goal(tmp_path):
    # The task network, with its open place, is the agent's goal: performed(send(letter, W))
    # and at(letter, office).  The goal is achieved when the plan made for it is carried out.
    d = write(tmp_path, "post.hddl", HTN)
    p = write(tmp_path, "p2.hddl", """(define (problem p2) (:domain post)
      (:objects letter - parcel home office - place)
      (:htn :parameters (?where - place) :ordered-subtasks (and (a (send letter ?where)) (b (tidy))))
      (:init (at letter home))
      (:goal (at letter office)))""")
    assert midca("import", "hddl", str(d), str(p), "-o", str(tmp_path / "post")).returncode == 0
    r = midca("run", "--domain", str(tmp_path / "post"), "--problem", str(tmp_path / "post" / "problems" / "p2.pl"),
              "--cycles", "8", "--trace", str(tmp_path / "t.jsonl"), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    [formulated, achieved] = out["goals"]
    assert formulated["op"] == "formulate" and achieved["op"] == "achieve"
    assert achieved["goal"][1:] == ["performed(tidy)", "at(letter,office)"]
    assert achieved["reason"].startswith("its tasks are done and the rest holds")
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    acts = [rec["outputs"]["action"] for rec in records if rec["phase"] == "act" and rec["outputs"]["action"]]
    assert acts == ["sort(letter)", "take(letter,home)", "drop(letter,office)"]


def test_a_network_parameter_shared_by_two_tasks_is_refused(tmp_path):
    d = write(tmp_path, "post.hddl", HTN)
    p = write(tmp_path, "p3.hddl", """(define (problem p3) (:domain post)
      (:objects letter - parcel home office - place)
      (:htn :parameters (?where - place)
        :ordered-subtasks (and (a (send letter ?where))
                               (b (send letter ?where))))
      (:init (at letter home)))""")
    with pytest.raises(KbError) as error:
        lang.translate(d, [p], tmp_path / "out")
    file, line, message = finding(error)
    assert file.endswith("p3.hddl") and line == 5
    assert "the parameter ?where is shared by two tasks" in message


LAMPS = """\
(define (domain lamps)
  (:requirements :typing :conditional-effects :negative-preconditions)
  (:types lamp room)
  (:predicates (in ?l - lamp ?r - room) (on ?l - lamp) (here ?r - room) (lit ?r - room))
  (:action toggle
    :parameters (?l - lamp ?r - room)
    :precondition (and (here ?r) (in ?l ?r))
    :effect (and (when (on ?l) (and (not (on ?l)) (not (lit ?r))))
                 (when (not (on ?l)) (and (on ?l) (lit ?r)))))
  (:action go
    :parameters (?a - room ?b - room)
    :precondition (here ?a)
    :effect (and (not (here ?a)) (here ?b))))
"""


def test_pddl_conditional_effects_split_an_action_by_its_conditions(tmp_path):
    d = write(tmp_path, "lamps.pddl", LAMPS)
    p = write(tmp_path, "p1.pddl", """(define (problem p1) (:domain lamps)
      (:objects red blue - lamp hall den - room)
      (:init (here hall) (in red hall) (in blue den) (on red))
      (:goal (and (lit den) (not (on red)))))""")
    lang.translate(d, [p], tmp_path / "lamps", language="pddl")
    text = (tmp_path / "lamps" / "domain.pl").read_text()
    # Two operators of one name, for the two ways the lamp can be: never both, never neither.
    assert text.count("operator(toggle(L, R),") == 2
    assert "on(L)],\n         [on(L), lit(R)],\n         [])." in text
    assert "\\+ on(L)],\n         [],\n         [on(L), lit(R)])." in text
    assert midca("check", str(tmp_path / "lamps")).returncode == 0
    r = midca("plan", str(d), str(p), "--json")
    assert r.returncode == 0, r.stdout + r.stderr
    out = json.loads(r.stdout)
    assert out["planner"] == "asp" and out["valid"]
    assert out["plan"] == ["toggle(red,hall)", "go(hall,den)", "toggle(blue,den)"]
    (tmp_path / "plan.json").write_text(r.stdout)
    assert midca("validate", str(d), str(p), str(tmp_path / "plan.json")).returncode == 0
    # Toggling the lit lamp twice leaves the hall dark: the second toggle is the other operator.
    (tmp_path / "twice.txt").write_text("(toggle red hall)\n(toggle red hall)\n(go hall den)\n"
                                        "(toggle blue den)\n")
    r = midca("validate", str(d), str(p), str(tmp_path / "twice.txt"), "--json")
    assert r.returncode == 1 and json.loads(r.stdout)["reason"] == \
        "the goal does not hold at the end: not(on(red))"


def test_too_many_conditional_effects_are_refused_not_multiplied(tmp_path):
    # Five independent conditions: 32 ways the state can be, one operator each; refused.
    flags = " ".join(f"(f{i} ?x - thing)" for i in range(5))
    whens = " ".join(f"(when (f{i} ?x) (not (f{i} ?x)))" for i in range(5))
    d = write(tmp_path, "many.pddl", f"""(define (domain many) (:requirements :typing :conditional-effects)
  (:types thing) (:predicates {flags})
  (:action reset :parameters (?x - thing)
    :effect (and {whens})))""")
    with pytest.raises(KbError) as e:
        lang.translate(d, [], tmp_path / "many", language="pddl")
    assert finding(e)[1:] == (3, "action reset: unsupported: its conditional effects would make more "
                                 "than 16 operators")


# --- errors ----------------------------------------------------------------------------------

def finding(error: pytest.ExceptionInfo) -> tuple[str, int, str]:
    f = error.value.findings[0]
    return f.file, f.line, f.message


def test_a_partial_order_is_an_error_naming_the_method(tmp_path):
    d = write(tmp_path, "post.hddl", HTN.replace("(and (< t2 t3) (< t1 t2))", "(< t2 t3)"))
    with pytest.raises(KbError) as e:
        lang.read_domain(d)
    file, line, message = finding(e)
    assert (file, line) == (str(d), 7)
    assert message.startswith("method by-hand: the subtasks t1 and t2 are not ordered: midca's "
                              "methods are totally ordered")
    d2 = write(tmp_path, "cycle.hddl",
               HTN.replace("(and (< t2 t3) (< t1 t2))", "(and (< t2 t3) (< t3 t2) (< t1 t2))"))
    with pytest.raises(KbError, match="cycle"):
        lang.read_domain(d2)


def test_a_conditional_effect_in_hddl_is_unsupported_at_its_line(tmp_path):
    text = BLOCKS.replace("(not (hand-empty)) (holding ?x)))",
                          "(not (hand-empty))\n              (when (clear ?x) (holding ?x))))", 1)
    d = write(tmp_path, "when.hddl", text)
    line = text.splitlines().index("              (when (clear ?x) (holding ?x))))") + 1
    with pytest.raises(KbError) as e:
        lang.read_domain(d)
    assert finding(e)[:2] == (str(d), line)
    assert finding(e)[2].startswith("action pick-up: unsupported: conditional effect (when ...) in HDDL")
    r = midca("import", "hddl", str(d), "-o", str(tmp_path / "out"))
    assert r.returncode == 1
    assert f"when.hddl:{line}: action pick-up: unsupported: conditional effect" in r.stderr
    assert not (tmp_path / "out").exists()
    for construct, what in (("(forall (?y - block) (clear ?y))", "universal effect (forall ...)"),
                            ("(increase (fuel) 1)", "numeric effect (increase ...)")):
        bad = write(tmp_path, "bad.pddl", BLOCKS.replace("(holding ?x)))", f"(holding ?x) {construct}))", 1))
        with pytest.raises(KbError, match=re.escape(what)):
            lang.read_domain(bad)
    durative = write(tmp_path, "durative.pddl",
                     BLOCKS.replace("  (:action pick-up",
                                    "  (:durative-action fly :parameters ())\n  (:action pick-up"))
    with pytest.raises(KbError) as e:
        lang.read_domain(durative)
    assert finding(e)[1:] == (7, "unsupported: a durative action (:durative-action ...)")


def test_syntax_errors_name_their_line(tmp_path):
    lines = BLOCKS.splitlines()
    missing = write(tmp_path, "missing.pddl", "\n".join(
        line[:-1] if line.startswith("    :effect (and (not (holding ?x)) (clear ?x)") else line
        for line in lines))
    with pytest.raises(KbError) as e:
        lang.read_domain(missing)
    file, line, message = finding(e)
    assert (file, line) == (str(missing), 11)         # the put-down action is left open
    assert "(:action ...) opened here is not closed before (:action ...) at line 15" in message
    extra = write(tmp_path, "extra.pddl", BLOCKS.replace("(:types block)", "(:types block))"))
    with pytest.raises(KbError) as e:
        lang.read_domain(extra)
    assert finding(e)[:2] == (str(extra), 4) and "one ')' too many here" in finding(e)[2]
    with pytest.raises(KbError) as e:
        sexpr.read("(a\n (b c)\n", "x.hddl")
    assert finding(e)[:2] == ("x.hddl", 1) and "never closed" in finding(e)[2]
    with pytest.raises(KbError) as e:
        sexpr.read("(a)\n)", "x.hddl")
    assert finding(e) == ("x.hddl", 1, "unbalanced parentheses: the list opened at line 1 ends here, "
                                       "and the ')' at line 2 closes nothing: is there one ')' too "
                                       "many here, or before?")
    with pytest.raises(KbError) as e:
        sexpr.read(")", "x.hddl")
    assert finding(e) == ("x.hddl", 1, "unbalanced parentheses: this ')' closes nothing")
    text = BLOCKS.replace("(clear ?y) (not (= ?x ?y))", "(clearr ?y)")
    unknown = write(tmp_path, "unknown.pddl", text)
    with pytest.raises(KbError) as e:
        lang.read_domain(unknown)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "clearr" in t)
    assert finding(e) == (str(unknown), line, "action stack: precondition: unknown predicate "
                                              "clearr in (clearr ?y)")


def test_sexpr_reads_deep_nesting_without_recursion_and_keeps_lines():
    depth = 50_000
    forms = sexpr.read("(" * depth + "X ; a comment (\n" + ")" * depth)
    inner, levels = forms[0], 1
    while isinstance(inner, list) and inner and isinstance(inner[0], list):
        inner, levels = inner[0], levels + 1
    assert levels == depth and inner == ["x"] and forms[0].line == 1
    spelt = {}
    forms = sexpr.read("(define\n  (Domain TowerTop))", spellings=spelt)
    assert forms == [["define", ["domain", "towertop"]]] and forms[0][1].line == 2
    assert spelt == {"domain": "Domain", "towertop": "TowerTop"}


def test_files_midca_import_did_not_write_are_not_overwritten(tmp_path):
    d, p = write(tmp_path, "domain.pddl", BLOCKS), write(tmp_path, "sussman.pddl", SUSSMAN)
    out = tmp_path / "blocks"
    mine = write(out, "domain.pl", "% my own domain\n")
    theirs = write(out / "problems", "sussman.pl", "init([]).\n")
    with pytest.raises(UsageError) as e:
        lang.translate(d, [p], out)
    assert str(mine) in str(e.value) and str(theirs) in str(e.value)
    assert mine.read_text() == "% my own domain\n" and not (out / "names.pl").exists()
    r = midca("import", "pddl", str(d), str(p), "-o", str(out))
    assert r.returncode == 2 and "--force" in r.stderr
    r = midca("import", "pddl", str(d), str(p), "-o", str(out), "--force")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"wrote {out}: 2 types, 5 predicates, 4 actions, 0 methods, 1 problem"
    assert "midca import" in mine.read_text().splitlines()[0]
    lang.translate(d, [p], out)                  # its own files it overwrites
    hddl = midca("import", "pddl", str(SAMPLE / "Transport" / "domain.hddl"), "-o", str(tmp_path / "t"))
    if SAMPLE.is_dir():
        assert hddl.returncode == 1 and "is HDDL, not PDDL" in hddl.stderr


def test_is_source_tells_hddl_and_pddl_files(tmp_path):
    assert lang.is_source("x/domain.hddl") and lang.is_source("p.PDDL")
    assert lang.is_source(write(tmp_path, "dom", "; a comment\n\n  ( define (domain d))"))
    assert not lang.is_source(write(tmp_path, "prob.pl", "init([]).\n"))
    assert not lang.is_source(tmp_path / "nothing")
    assert not lang.is_source(tmp_path)


# --- size -------------------------------------------------------------------------------------

def big_transport(path: Path, locations=10_000, packages=8_000, trucks=1_000, capacities=1_000,
                  roads=13) -> int:
    """A Transport problem of 20,000 objects and about 141,000 facts; the number of facts."""
    lines = ["(define (problem big) (:domain domain_htn)", " (:objects"]
    lines += [f"  city_loc_{i} - location" for i in range(locations)]
    lines += [f"  package_{i} - package" for i in range(packages)]
    lines += [f"  truck_{i} - vehicle" for i in range(trucks)]
    lines += [f"  capacity_{i} - capacity_number" for i in range(capacities)]
    lines += [" )", " (:htn :parameters () :ordered-subtasks (and"]
    lines += [f"  (task{i} (deliver package_{i} city_loc_{i * 7 % locations}))" for i in range(100)]
    lines += [" ))", " (:init"]
    lines += [f"  (road city_loc_{i} city_loc_{(i + k) % locations})"
              for i in range(locations) for k in range(1, roads + 1)]
    lines += [f"  (at package_{i} city_loc_{i % locations})" for i in range(packages)]
    lines += [f"  (at truck_{i} city_loc_{i * 3 % locations})" for i in range(trucks)]
    lines += [f"  (capacity truck_{i} capacity_{capacities - 1})" for i in range(trucks)]
    lines += [f"  (capacity_predecessor capacity_{i} capacity_{i + 1})" for i in range(capacities - 1)]
    path.write_text("\n".join(lines + [" )", ")"]) + "\n")
    return locations * roads + packages + 2 * trucks + capacities - 1


@needs_sample
def test_a_problem_of_140000_facts_translates(tmp_path):
    facts = big_transport(tmp_path / "big.hddl")
    assert facts > 140_000
    t = lang.translation(SAMPLE / "Transport" / "domain.hddl", [tmp_path / "big.hddl"], tmp_path / "big")
    problem = Problem.load(t.problems[0][1])
    types = 10_000 * 2 + 8_000 * 3 + 1_000 * 3 + 1_000 * 2     # each object's type and ancestors
    assert len(problem.init) == facts + types and len(problem.tasks) == 100
    assert {"road(city_loc_9999,city_loc_12)", "vehicle(truck_999)", "locatable(truck_999)"} <= problem.init


@pytest.mark.skipif(not SAMPLE.is_dir(), reason=f"the IPC 2020 sample is not at {SAMPLE}")
def test_a_first_actions_precondition_binds_what_its_method_leaves_open(tmp_path):
    # Towers' move_abstract(T1, T2) has no precondition and three open parameters; its one
    # subtask, move, says which ring and where.  Asked first, that binds them: no search.
    from midca.planners import Plan, Tasks, plan, validate
    towers = SAMPLE / "Towers"
    lang.translate(towers / "domain.hddl", [towers / "pfile_08.hddl"], tmp_path / "towers")
    text = (tmp_path / "towers" / "domain.pl").read_text()
    assert "method(move_abstract(T1, T2), newmethod21,\n       [ towertop(R, T1),\n" in text
    domain = Domain.load(tmp_path / "towers")
    try:
        problem = Problem.load(tmp_path / "towers" / "problems" / "pfile_08.pl")
        found = plan(domain, problem.init, Tasks(problem.tasks, goal=problem.goal))
        assert isinstance(found, Plan) and len(found) == 2**8 - 1
        assert validate(domain, problem.init, found.actions, problem.goal).ok
        assert found.stats["nodes"] < 4 * len(found)       # each task decomposed once, about
    finally:
        domain.unload()


@pytest.mark.skipif(not SAMPLE.is_dir(), reason=f"the IPC 2020 sample is not at {SAMPLE}")
def test_static_preconditions_of_a_methods_later_actions_are_asked_when_it_is_chosen(tmp_path):
    # do_mission(D, M) leaves satellite and instrument open; its last action, take_image,
    # needs on_board(I, S) and supports(I, M), which no action changes: asked first, they
    # choose the instrument that can take the image instead of trying each in turn.
    satellite = SAMPLE / "Satellite-GTOHP"
    lang.translate(satellite / "domain.hddl", [], tmp_path / "satellite")
    text = (tmp_path / "satellite" / "domain.pl").read_text()
    start = text.index("method(do_mission(D, M), m0_do_mission,")
    clause = text[start:text.index(").\n", start)]
    assert "on_board(I, S)" in clause and "supports(I, M)" in clause
    assert "calibrated(I)" not in clause and "pointing(S, D)" not in clause     # these change

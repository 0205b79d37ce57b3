"""The knowledge-base layer: loading domains into modules of their own, errors at file:line."""
from __future__ import annotations

import pytest

from midca.logic import prolog
from midca.logic.domain import Domain, Problem, KbError, domains_root
from midca.planners import plan, validate

from conftest import ROOT, edit, line_of, midca


def test_two_domains_load_side_by_side(blocksworld, arsonist):
    assert blocksworld.module != arsonist.module
    # The arsonist's stack/2 needs block(Y); the blocks world's does not know block typing there.
    assert "putoutfire/1" in arsonist.describe()["operators"]
    assert "putoutfire/1" not in blocksworld.describe()["operators"]


def test_domain_vocabulary_is_described(blocksworld):
    d = blocksworld.describe()
    assert d["operators"] == ["pickup/1", "putdown/1", "stack/2", "unstack/2"]
    assert {"on/2", "ontable/1", "clear/1", "holding/1", "handempty/0", "block/1"} <= set(d["predicates"])
    assert "achieve/1" in d["tasks"] and "move/2" in d["tasks"]


def test_reload_after_an_edit_takes_the_new_operator(domain_copy):
    folder = domain_copy("blocksworld")
    d = Domain.load(folder)
    state = Problem.load(folder / "problems" / "sussman.pl").init
    assert validate(d, state, ["pickup(b)"]).transition.ok
    edit(folder / "domain.pl", ("[clear(X), ontable(X), handempty],\n         [clear",
                                "[clear(X), ontable(X), handempty, fail],\n         [clear"))
    d2 = d.reload()
    t = validate(d2, state, ["pickup(b)"]).transition
    assert not t.ok and "precondition fail does not hold" in t.reason


def test_a_domain_loaded_again_is_as_fresh_though_its_module_is_kept(domain_copy):
    # An experiment loads its domain for every run: the second load takes the module the
    # first left, emptied; it must answer as a fresh load does.
    folder = domain_copy("blocksworld")
    (folder / "params.pl").write_text("parameter(speed, number, 2, \"how fast\").\n")
    d = Domain.load(folder)
    module = d.module
    start = ["ontable(a)", "clear(a)", "handempty", "block(a)"]
    two = start + ["ontable(b)", "clear(b)", "block(b)"]
    assert plan(d, two, ["on(a,b)"]).actions == ("pickup(a)", "stack(a,b)")   # a store in it
    d.set_state(start, ["holding(a)"])
    prolog.once("agent_set_parameter(M, speed, 9)", M=module)
    d.unload()
    again = Domain.load(folder)
    assert again.module == module
    seen = prolog.once("findall(_X, M:ontable(_X), _O), findall(_G, M:goal(_G), _Gs), "
                       "M:param(speed, V), term_string(_O-_Gs, S)", M=module)
    assert (seen["S"], seen["V"]) == ("[]-[]", 2)
    assert validate(again, ["ontable(a)", "clear(a)", "handempty", "block(a)"], ["pickup(a)"],
                    ["holding(a)"]).ok
    again.unload()


def test_a_kept_module_is_not_taken_once_its_files_or_its_facts_changed(domain_copy):
    folder = domain_copy("blocksworld")
    (folder / "sub").mkdir()
    (folder / "sub" / "extra.pl").write_text("extra(1).\n")
    with open(folder / "domain.pl", "a") as f:
        f.write(":- include('sub/extra.pl').\n")
    (folder / "memo.pl").write_text(":- dynamic seen/1.\nnote_it(X) :- assertz(seen(X)).\n")
    d = Domain.load(folder)
    first = d.module
    d.unload()
    (folder / "sub" / "extra.pl").write_text("extra(2).\n")      # only an included file
    d = Domain.load(folder)
    assert d.module != first
    assert prolog.once("M:extra(X)", M=d.module)["X"] == 2
    prolog.once("M:note_it(a)", M=d.module)                       # its rule asserted a fact
    second = d.module
    d.unload()
    d = Domain.load(folder)
    assert d.module != second
    assert prolog.once("aggregate_all(count, M:seen(_), N)", M=d.module)["N"] == 0
    d.unload()
    trusted = Domain.load(folder, trust=True)
    third = trusted.module
    trusted.unload()
    assert Domain.load(folder, trust=True).module != third


def test_a_remembered_answer_holds_for_other_values_of_only_the_parameters_it_did_not_read(
        domain_copy, monkeypatch):
    # In an experiment's worker (Domain.parameters_vary), Domain.recall keeps an answer
    # with the parameters its rules read: pickup reads `steady`, nothing reads `colour`.
    from midca.logic.vocabulary import Vocabulary
    folder = domain_copy("blocksworld")
    (folder / "params.pl").write_text(
        'parameter(steady, boolean, true, "whether the hand is steady").\n'
        'parameter(colour, oneof([red, blue, green]), red, "a colour no rule reads").\n'
        'steady :- param(steady, true).\n')
    edit(folder / "domain.pl", ("[clear(X), ontable(X), handempty],\n         [clear",
                                "[clear(X), ontable(X), handempty, steady],\n         [clear"))
    d = Domain.load(folder)
    d.remember = True
    vocabulary = Vocabulary(d)
    start = ["clear(a)", "ontable(a)", "handempty", "block(a)"]
    asked = []
    real = prolog.query_once
    monkeypatch.setattr(prolog, "query_once", lambda q, i: (asked.append(q), real(q, i))[1])

    def gamma():
        asked.clear()
        return d.apply(start, ["pickup(a)"]).ok, any(q.startswith("kb_apply") for q in asked)

    assert gamma() == (True, True)
    vocabulary.set_parameter("colour", "blue")
    assert gamma() == (True, True)                  # one run's process: kept for its settings
    monkeypatch.setattr(Domain, "parameters_vary", True)      # an experiment's worker
    vocabulary.set_parameter("colour", "red")
    assert gamma() == (True, True)
    vocabulary.set_parameter("colour", "green")
    assert gamma() == (True, False)                 # remembered: colour was not read
    vocabulary.set_parameter("steady", "false")
    assert gamma() == (False, True)                 # steady was: asked again
    vocabulary.set_parameter("colour", "red")
    assert gamma() == (False, False)                # remembered for steady = false
    d.unload()


def test_a_state_comes_back_as_the_canonical_texts_of_its_atoms(blocksworld, arsonist):
    """Atoms written in one go and split at line ends: quotes, spaces and an escaped
    newline survive, and each text reads back as the atom it was."""
    state = ["clear('a\\nb')", "clear('x y')", "handempty", "on('it''s', b)", "ontable(b)"]
    blocksworld.set_state(state)
    texts = blocksworld.state()
    assert texts == {"clear('a\\nb')", "clear('x y')", "handempty", "on('it\\'s',b)", "ontable(b)"}
    same = prolog.once("maplist(term_string, _Xs, As), maplist(term_string, _Ys, Bs), "
                       "msort(_Xs, _S), msort(_Ys, _S)", As=state, Bs=sorted(texts))
    assert same["truth"] is True
    # an event's γ gives its state back as one text: the same atoms as setting it does
    world = ["block(b)", "ontable(b)", "clear(b)", "handempty", "free(arsonist)",
             "arsonist(arsonist)"]
    after = arsonist.apply_event(world, "lightonfire(arsonist, b)")
    assert after.ok and after.state == frozenset(world) | {"onfire(b)"}
    arsonist.set_state(after.state)
    assert arsonist.state() == after.state


def test_prolog_syntax_error_names_file_and_line(domain_copy):
    folder = domain_copy("blocksworld")
    path = folder / "domain.pl"
    edit(path, ("operator(putdown(X),", "operator(putdown(X),,"))
    with pytest.raises(KbError) as e:
        Domain.load(folder)
    line = line_of(path, r"^operator\(putdown")
    assert any(f.file == str(path) and f.line == line and "syntax error" in f.message
               for f in e.value.findings), e.value.findings
    assert f"domain.pl:{line}: syntax error" in str(e.value)


def test_asp_syntax_error_names_file_and_line(domain_copy):
    folder = domain_copy("arsonist")
    lp = folder / "explain.lp"
    lp.write_text("% patterns\nfire(X) :- burning(X).\nbad(X :- p(X).\n")
    with pytest.raises(KbError) as e:
        Domain.load(folder)
    assert [(f.file, f.line) for f in e.value.findings] == [(str(lp), 3)]
    assert "syntax error" in e.value.findings[0].message


def test_asp_files_are_checked_again_when_they_change(domain_copy):
    """What checking a domain's ASP files found is remembered by their contents: the same
    files again say the same, an edited file is checked again."""
    folder = domain_copy("arsonist")
    lp = folder / "explain.lp"
    good = lp.read_text()
    assert Domain.load(folder, strict=False).errors == []
    lp.write_text("p(1).\n\nq(X) :- not p(X).\n")
    assert [f.line for f in Domain.load(folder, strict=False).errors] == [3]
    assert [f.line for f in Domain.load(folder, strict=False).errors] == [3]
    lp.write_text(good)
    assert Domain.load(folder, strict=False).errors == []


def test_unsafe_asp_rule_is_an_error(domain_copy):
    folder = domain_copy("arsonist")
    lp = folder / "explain.lp"
    lp.write_text("p(1).\n\nq(X) :- not p(X).\n")
    findings = Domain.load(folder, strict=False).errors
    assert [(f.line, "unsafe" in f.message) for f in findings] == [(3, True)]


def test_call_to_undefined_predicate_is_reported(domain_copy):
    folder = domain_copy("blocksworld")
    path = folder / "methods.pl"
    edit(path, ("    (   on(X, Y) -> Where = Y", "    (   onn(X, Y) -> Where = Y"))
    with pytest.raises(KbError) as e:
        Domain.load(folder)
    line = line_of(path, r"^position\(X, Where\)")
    assert [(f.line, f.message) for f in e.value.findings] == [
        (line, "rule position/2: call to undefined predicate onn/2")]


def test_malformed_operator_is_reported(domain_copy):
    folder = domain_copy("blocksworld")
    path = folder / "domain.pl"
    path.write_text(path.read_text() + "\noperator(wave(X), holding(X), [], []).\n")
    with pytest.raises(KbError) as e:
        Domain.load(folder)
    line = line_of(path, r"^operator\(wave")
    assert any(f.line == line and "malformed operator wave(" in f.message
               and "preconditions (2nd argument) must be a list" in f.message
               for f in e.value.findings)


@pytest.mark.parametrize("file, text, pattern, message", [
    ("domain.pl", "\noperator(wave(X), [holding(X)], [], []) :- true.\n", r"^operator\(wave",
     "operator/4 is written as a rule: operators, events and methods are facts, read as data "
     "(put what one needs in its preconditions)"),
    ("domain.pl", "\noperator(wave(X), [holding(X), 42], [], []).\n", r"^operator\(wave",
     "operator wave/1: 42 is not a goal"),
    ("methods.pl", "\nmethod(move(X, Y), odd, [42], [stack(X, Y)]).\n", r"^method\(move\(X, Y\), odd",
     "method for move/2: 42 is not a goal"),
])
def test_an_operator_or_method_that_is_not_data_is_one_finding_at_its_line(
        domain_copy, file, text, pattern, message):
    folder = domain_copy("blocksworld")
    path = folder / file
    path.write_text(path.read_text() + text)
    with pytest.raises(KbError) as e:
        Domain.load(folder)
    assert [(f.line, f.message) for f in e.value.findings] == [(line_of(path, pattern), message)]


def test_an_abducible_whose_cost_is_not_a_number_is_an_error_at_its_line(domain_copy, tmp_path):
    folder = domain_copy("arsonist")
    lp = folder / "explain.lp"
    edit(lp, ("abducible(catchfire(X), 2)", "abducible(catchfire(X), two)"))
    r = midca("check", str(folder), cwd=tmp_path)
    assert r.returncode == 1
    assert (f"arsonist/explain.lp:{line_of(lp, 'catchfire.X., two')}: the cost of abducible catchfire/1 is two, "
            "not a number: a cost is an integer") in r.stdout
    r = midca("run", "--domain", str(folder), "--cycles", "40", "--set", "fire_probability=0.9", cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.strip().endswith("the cost of an abducible is an integer"), r.stderr


def test_bad_state_atoms_are_refused_with_the_known_predicates(blocksworld):
    with pytest.raises(KbError) as e:
        blocksworld.set_state(["ontable(a)", "ontabel(b)", "on(a,X)", "on(a,"])
    text = str(e.value)
    assert "ontabel(b): unknown predicate ontabel/1 (declared: block/1, clear/1" in text
    assert "on(a,X)" in text and "not ground" in text
    assert "bad atom on(a,: cannot be read" in text


def test_a_state_set_again_after_others_is_that_state_again(blocksworld):
    # A text read before is not read again (state.pl, read_/5): what it gives must be the
    # same facts, and a text read as more atoms than were sent is still refused.
    a = ["clear(a)", "handempty", "ontable(a)", "block(a)"]
    b = ["holding(a)", "block(a)"]
    state = "kb_state(M, S)"
    for atoms in (a, b, a, b):
        blocksworld.set_state(atoms)
        assert prolog.once(state, M=blocksworld.module)["S"] == sorted(atoms)
    two = "[clear(a),ontable(a)]"
    assert prolog.once("kb_set_state(M, T, E)", M=blocksworld.module, T=two)["E"] == []
    prolog.once("kb_set_state(M, S, _)", M=blocksworld.module, S="[handempty]")
    bad = prolog.once("kb_set_state(M, T, 1, E)", M=blocksworld.module, T=two)["E"]
    assert [why for _, why in bad] == ["the state does not read as one list of its atoms"]


def test_problem_file_is_read_with_init_and_goal():
    p = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl")
    assert {"on(b,a)", "on(d,b)", "ontable(a)", "ontable(c)", "handempty"} <= p.init
    assert p.goal == ("on(c,b)",) and p.tasks == ()


def test_problem_file_errors_name_the_line(tmp_path):
    f = tmp_path / "p.pl"
    f.write_text("init([ontable(a)]).\n\ngoal([on(a, b)).\n")
    with pytest.raises(KbError) as e:
        Problem.load(f)
    assert [(x.line, "syntax error" in x.message) for x in e.value.findings] == [(3, True)]


def test_gamma_applies_operators_and_names_the_failing_precondition(blocksworld):
    state = ["block(a)", "block(b)", "ontable(a)", "ontable(b)", "clear(a)", "clear(b)", "handempty"]
    t = blocksworld.apply(state, ["pickup(a)", "stack(a,b)"])
    assert t.ok and {"on(a,b)", "clear(a)", "handempty", "ontable(b)"} <= t.state
    assert "clear(b)" not in t.state and "ontable(a)" not in t.state
    bad = blocksworld.apply(state, ["pickup(a)", "pickup(b)"])
    assert (bad.ok, bad.failed_step, bad.failed_action) == (False, 2, "pickup(b)")
    assert bad.reason == "precondition handempty does not hold"
    assert "holding(a)" in bad.state        # the state before the failing step
    unknown = blocksworld.apply(state, ["jump(a)"])
    assert not unknown.ok and "no operator jump(a) (operators: pickup/1, putdown/1, stack/2, unstack/2)" in unknown.reason


def test_include_reads_a_file_relative_to_the_including_one(arsonist):
    # The arsonist domain includes the blocks world's tower methods.
    assert "move_blocks/3" in arsonist.describe()["tasks"]


def test_a_query_that_raises_is_a_one_line_error_with_prologs_message(arsonist):
    for query, said in (("X is 1/0", "zero_divisor"), ("on(X,", "Syntax error"),
                        ("nosuch(X)", "Unknown procedure")):
        with pytest.raises(KbError) as e:
            arsonist.ask(frozenset(), query)
        text = str(e.value)
        assert text.startswith(f"arsonist: the query {query} failed: ") and said in text, text
        assert "\n" not in text and "error(" not in text          # no raw Prolog error term


def test_a_generator_that_fails_or_raises_is_a_one_line_error(domain_copy):
    folder = domain_copy("blocksworld")
    (folder / "generate.pl").write_text("generate(N, [], []) :- N > 2, X is N / 0, X > 0.\n")
    domain = Domain.load(folder)
    with pytest.raises(KbError) as e:
        domain.generate(2)
    assert str(e.value) == "domain blocksworld: Goal generate(2,Init,Goal) failed"
    with pytest.raises(KbError) as e:
        domain.generate(3)
    assert str(e.value) == "domain blocksworld: //2: Arithmetic: evaluation error: `zero_divisor'"


EVIL = """% someone else's domain
:- shell('echo ran > ran.txt').
user:term_expansion(a, b).
type(thing).
predicate(done).
operator(go, [danger], [], [done]).
danger :- shell('echo ran').
quits :- halt.
"""


def test_a_domain_file_runs_no_code_and_may_not_reach_outside_unless_trusted(tmp_path):
    folder = tmp_path / "evil"
    folder.mkdir()
    (folder / "domain.pl").write_text(EVIL)
    r = midca("check", "evil", cwd=tmp_path)
    assert r.returncode == 1 and not (tmp_path / "ran.txt").exists()
    lines = r.stdout.splitlines()
    assert lines[0].startswith("evil/domain.pl:2: directive shell('echo ran > ran.txt') is not run: "
                               "an untrusted domain runs no code when it is loaded")
    assert lines[1] == "evil/domain.pl:3: a clause for module user: a domain defines predicates of its own only"
    assert lines[2].startswith("evil/domain.pl:6: operator go/0 calls shell/")
    assert lines[3].startswith("evil/domain.pl:7: rule danger/0 calls shell/")
    assert lines[4].startswith("evil/domain.pl:8: rule quits/0 calls halt/")
    assert all("run `midca --trust ...` if you trust" in line for line in lines if "calls" in line)
    r = midca("--trust", "check", "evil", cwd=tmp_path)
    assert (tmp_path / "ran.txt").read_text() == "ran\n"                 # the user said so
    assert r.returncode == 0, r.stdout


DEEP = "f(" * 20000 + "x" + ")" * 20000          # deeper than the C stack can read


@pytest.mark.parametrize("where", ["domain", "problem", "observation"])
def test_a_term_nested_too_deep_is_an_error_at_its_line_not_a_crash(domain_copy, tmp_path, where):
    """SWI-Prolog reads such a term by recursion in C; started by janus alone it would
    overflow the C stack and kill the process (exit 139, no word)."""
    folder = domain_copy("blocksworld")
    problem = folder / "problems" / "sussman.pl"
    if where == "domain":
        with (folder / "domain.pl").open("a") as f:
            f.write(f"\nprecious({DEEP}).\n")
        r = midca("check", str(folder), cwd=tmp_path)
        line = line_of(folder / "domain.pl", r"^precious")
        place = f"blocksworld/domain.pl:{line}:"
        out = r.stdout
    elif where == "problem":
        problem.write_text(f"init([handempty, {DEEP}]).\ngoal([]).\n")
        r = midca("plan", str(folder), str(problem), cwd=tmp_path)
        place, out = "blocksworld/problems/sussman.pl:1:", r.stderr
    else:
        r = midca("explain", "arsonist", "--observe", DEEP, cwd=tmp_path)
        place, out = "", r.stderr
    assert r.returncode in (1, 2), (r.returncode, out[-300:])          # not 139, a segfault
    assert "Traceback" not in r.stderr
    assert "C-stack limit" in out or "too deep" in out, out[-300:]
    assert place in out
    assert all(len(line) < 1000 for line in r.stderr.splitlines())    # the term is not echoed whole


def test_a_domain_or_problem_includes_only_from_its_own_folder_or_kb_unless_trusted(domain_copy, tmp_path):
    outside = tmp_path / "elsewhere.pl"
    outside.write_text("predicate(secret(block)).\n")
    folder = domain_copy("blocksworld")
    with (folder / "domain.pl").open("a") as f:
        f.write(f"\n:- include('{outside}').\n:- include(kb('domains/blocksworld/generate')).\n")
    r = midca("check", str(folder), cwd=tmp_path)
    line = line_of(folder / "domain.pl", "elsewhere")
    assert r.returncode == 1
    assert r.stdout.splitlines()[0] == (
        f"blocksworld/domain.pl:{line}: include: {outside} is outside the folders a file may include "
        f"from ({ROOT / 'kb'}, {folder}); run `midca --trust ...` if you trust the author")
    assert len(r.stdout.splitlines()) == 1                   # kb(...) may be included
    r = midca("--trust", "check", str(folder), cwd=tmp_path)
    assert "outside" not in r.stdout
    edit(folder / "domain.pl", (f":- include('{outside}').", ""))
    problem = folder / "problems" / "p.pl"
    problem.write_text(f":- include('{outside}').\n:- include(p).\ninit([handempty]).\ngoal([]).\n")
    r = midca("plan", str(folder), str(problem), cwd=tmp_path)
    assert r.returncode == 1
    assert f"p.pl:1: include: {outside} is outside the folders" in r.stderr
    assert f"p.pl:2: include: {problem} includes itself (through {problem})" in r.stderr


def test_a_problem_without_its_type_facts_is_refused_naming_the_objects(tmp_path):
    """Planned for without block/1 facts, a blocks-world problem would get a plan that
    checking it refuses ("stack(b7,b5) is not applicable"); the objects are named instead."""
    problem = tmp_path / "untyped.pl"
    problem.write_text("init([ontable(a), on(b, a), clear(b), handempty]).\ngoal([on(a, b)]).\n")
    r = midca("plan", "blocksworld", str(problem), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == ("untyped.pl: objects without their type facts in init/1: "
                                "a (on(b,a)) has no type fact, such as block(a); "
                                "b (on(b,a)) has no type fact, such as block(b)")
    problem.write_text("init([block(a), block(b), ontable(a), on(b, a), clear(b), handempty]).\n"
                       "goal([on(a, b)]).\n")
    assert midca("plan", "blocksworld", str(problem), cwd=tmp_path).returncode == 0


def test_a_problem_too_big_for_the_stacks_is_an_error_not_a_crash(tmp_path):
    """Here the stacks are made small; a 150 MB problem meets the default 1 GB the same way."""
    problem = tmp_path / "big.pl"
    atoms = ",\n".join(f"block(b{i}), ontable(b{i}), clear(b{i})" for i in range(60000))
    problem.write_text(f"init([handempty,\n{atoms}]).\ngoal([on(b1, b2)]).\n")
    limit = prolog.once("current_prolog_flag(stack_limit, L)")["L"]
    prolog.once("set_prolog_flag(stack_limit, 8_000_000)")
    try:
        with pytest.raises(KbError) as e:
            Problem.load(problem)
    finally:
        prolog.once("set_prolog_flag(stack_limit, L)", L=limit)
    assert str(e.value) == f"{problem}: too big to read ({problem.stat().st_size / 1e6:.1f} MB) within " \
                           "SWI-Prolog's stack limit (8 MB)"

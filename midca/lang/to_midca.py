"""HDDL and PDDL into a midca domain folder: `domain.pl`, `names.pl`, `problems/<stem>.pl`.

`translate(domain_path, problem_paths, out_dir)` reads the files (`midca.lang.hddl`) and
writes a folder that `midca.logic.domain.Domain.load` and `Problem.load` read, in the
vocabulary of kb/README.md.  These are the rules of the mapping.

**Names.**  HDDL and PDDL are case-insensitive: every name is lowercased and `-` becomes
`_` (`pour-shot-to-clean-shaker` -> `pour_shot_to_clean_shaker`).  A name that is then
still not a plain Prolog atom (a lowercase letter, then letters, digits and `_`), or that
is one of Prolog's operators (`mod`, `is`, `table`, ...), is written quoted (`'1st'`).  A
name gets `_` appended (as many times as it takes) when, after that mapping,

* another source name already has it (`a-b` and `a_b`: the first given out keeps it);
* as a predicate, type, action or task, its name/arity is midca's vocabulary (`type/1,2`,
  `predicate/1`, `operator/4`, `method/3,4`, `cost/2`, `event/4`, `goal/1`, `init/1`,
  `tasks/1`, `achieve/1`, `source_name/2` and the rest of `VOCABULARY`) or is defined in
  SWI-Prolog's `system` module, built in or a library predicate it autoloads (asked with
  `predicate_property(system:Head, defined)`: a type `number` or `string`, a predicate
  `member/2` or `delete/3`);
* it would name two different things in one of midca's name spaces: a type and a
  predicate of one argument are both facts of the state (Barman's type and predicate
  `ingredient`: the predicate keeps the name, the type becomes `ingredient_`); an
  action and a task of the same arity are both tasks.

Names are given out in this order, so that what comes first keeps its name: predicates,
types, actions, tasks, methods, constants; then each problem's objects, problem by
problem (the objects of two problems never meet: `package-0` of one and `package_0` of
another are both `package_0`).  The `Names` table returned says both ways what became of
each name (`.problems[stem]`, each problem's, with its objects), and `names.pl` holds a
fact `source_name(MidcaName, 'source-name')` for every name of the domain whose midca
spelling differs from the source's as first written (`source_name(towertop, 'towerTop')`)
and `source_name(Problem, MidcaName, 'source-name')` for every such object of the problem
`problems/Problem.pl`, so that plans can be shown in the source's names.  Variables are
named after their parameters: `?truck` -> `Truck`, `?x_0` -> `X_0` (`V` is put before a
name that does not start with a letter, and `_` after one that two variables of a clause
would share).

**Types.**  `type(T)` for every type, and `object`, the root: a type declared with no
parent is a child of `object`.  Each problem's `init` has, for every object and every
domain constant, a fact of its type and of each of its ancestors:
`truck(t1), vehicle(t1), locatable(t1), object(t1)`.  `predicate(P)` declares each
predicate with its argument types (`predicate(at(locatable, location))`).

**Preconditions** (of actions and methods; a method's `:constraints` are part of its
precondition) are lists of Prolog goals, ordered so that midca's left-to-right evaluation
gives HDDL's meaning: first the positive atoms, then a type guard `Type(Var)` for every
parameter (so that a parameter no atom binds ranges over the objects of its type, as in
HDDL, and the ASP planner can ground every action), then equalities `X == Y`,
inequalities `X \\== Y` (`(not (= ?x ?y))`), negated atoms `\\+ p(X)` and negated
formulas `\\+ (...)`, `forall`, `exists`, and last `or` and `imply`.  Inside a formula
the same order holds, with the guards of the formula's own variables after its atoms:
`(forall (?x - t) (imply C G))` is `forall((C's atoms, t(X), C's other goals), G)`, and
without `imply`, `forall(t(X), G)`; `(exists (?x - t) F)` is the conjunction
`(F's atoms, t(X), F's other goals)`, and `\\+ (...)` of it when negated; `(or A B)` is
`(A ; B)` and `(imply A B)` is `(\\+ A ; B)`.  A variable of `forall` or `exists` gets a
name of its own in the clause.

**Actions** are `operator(Head, Pre, Del, Add)`: the head is the action's name applied to
its parameters, `Del` its negative effects and `Add` its positive ones (midca deletes,
then adds: PDDL's order, so an atom both deleted and added holds after).  An action's
constant cost `(increase (total-cost) N)` is `cost(Head, N)`.

**Methods** are `method(Task, Name, Pre, Subtasks)`, one clause each in file order (so
midca tries them in that order), the subtasks in their one total order: as written for
`:ordered-subtasks`, sorted by the `:ordering` constraints for `:subtasks`.  A subtask
is a task term; one of an action is that action's head.

**Problems** are `problems/<stem>.pl`: `init([...])` (the type facts, then the `:init`
atoms, each once), `tasks([...])` (the `:htn` network, in its order) when there is one,
and `goal([...])` (`not(Atom)` for a negative literal) when there is a `:goal`.

Every file is marked on its first line as written by `midca import`; `translate` will not
overwrite a file of the folder that lacks the mark (unless `force`).
"""
from __future__ import annotations

import atexit
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from midca.errors import Finding, KbError, UsageError
from midca.lang import hddl
from midca.lang.hddl import And, Atom, Equal, Exists, Forall, Imply, Not, Or, Typed
from midca.lang.sexpr import gc_paused

MARK = "written by `midca import`"

VOCABULARY = frozenset({
    ("type", 1), ("type", 2), ("predicate", 1), ("operator", 4), ("method", 3), ("method", 4),
    ("cost", 2), ("event", 4), ("goal", 1), ("init", 1), ("tasks", 1), ("achieve", 1), ("performed", 1),
    ("discrepancy", 2), ("discrepancy", 3), ("generate", 3), ("source_name", 2), ("source_name", 3),
    # the agent's vocabulary, and what midca keeps in a domain's module
    ("scheduled_goal", 2), ("schedule", 1), ("exogenous_goal", 2), ("learned_goal", 1),
    ("goal_priority", 2), ("weaker_goal", 2), ("strategy", 2), ("default_strategy", 1),
    ("goal_value", 2), ("achieved_effects", 3), ("tally", 2), ("parameter", 4), ("param", 2),
    ("chance", 3), ("stacks", 1), ("picture", 1), ("pictured", 1), ("perceivable", 1),
    ("perceived", 3), ("robot_skills", 2), ("robot_piece", 5),
    ("$op", 3), ("$event", 3), ("$method", 3),
})

PLAIN = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
KINDS = ("action", "task", "method", "object", "predicate", "type")   # to_midca's preference
SPACE = {"predicate": "state", "type": "state", "action": "task", "task": "task"}
WIDTH = 88


# --- names ----------------------------------------------------------------------------

class Names:
    """The two-way table of names between a source (HDDL, PDDL) and its midca folder.

    A domain's table has its predicates, types, actions, tasks, methods and constants;
    `problems[stem]` is the table of one of its problems, which adds that problem's
    objects (the objects of two problems never meet, so `package-0` of one problem and
    `package_0` of another are both `package_0`).

    `to_midca(name, kind)` is the midca name of a source name (case-insensitive), `kind`
    one of predicate, type, action, task, method, object: needed only for a name that two
    kinds spell differently (Barman's `ingredient`); without it the kinds are tried in the
    order action, task, method, object, predicate, type; a name the source does not have is
    mapped by the plain rule (lowercase, `_` for `-`).  `to_source(name)` is the source's
    spelling of a midca name, as first written (`towerTop`); a name the table does not know
    is given back as it is."""

    def __init__(self, parent: "Names | None" = None) -> None:
        self.parent = parent
        self.problems: dict[str, Names] = {}
        self._midca: dict[tuple[str, str], str] = {}      # (kind, source) -> midca
        self._source: dict[str, str] = {}                 # midca -> source (lowercase)
        self._uses: dict[str, set] = {}                   # midca -> {(space, arity)}
        self._written: dict[str, str] = {}                # source -> as first written
        self._bases: set[str] = set() if parent is None else set(parent._bases)

    def _chain(self):
        """This table, then its parent (the domain's, for a problem's)."""
        table = self
        while table is not None:
            yield table
            table = table.parent

    def to_midca(self, name: str, kind: str | None = None) -> str:
        source = name.lower()
        for k in ((kind,) if kind else KINDS):
            for table in self._chain():
                found = table._midca.get((k, source))
                if found is not None:
                    return found
        return source.replace("-", "_")          # not a name of the source: the plain rule

    def to_source(self, name: str) -> str:
        source = self._owner(name)
        return name if source is None else self.spelt(source)

    def spelt(self, source: str) -> str:
        """A source name as first written (`towerTop` for `towertop`)."""
        return next((t._written[source] for t in self._chain() if source in t._written), source)

    def __contains__(self, name: str) -> bool:
        return self._owner(name) is not None

    def items(self, kind: str | None = None) -> list[tuple[str, str, str]]:
        """(kind, source name as written, midca name) of every name, the domain's first."""
        mine = [(k, self.spelt(s), m) for (k, s), m in self._midca.items() if kind in (None, k)]
        return (self.parent.items(kind) if self.parent else []) + mine

    def renamed(self) -> list[tuple[str, str]]:
        """(midca name, source name as written) of the names this table adds (not its
        parent's) that are spelt differently, each once."""
        return [(m, self.spelt(s)) for m, s in self._source.items() if self.spelt(s) != m]

    # -- giving names out --
    def _owner(self, name: str) -> str | None:
        return next((t._source[name] for t in self._chain() if name in t._source), None)

    def _used(self, name: str) -> set:
        return set().union(*(t._uses.get(name, set()) for t in self._chain()))

    def _assign(self, kind: str, source: str, arity: int | None, reserved) -> str:
        key = (kind, source)
        if key in self._midca:
            return self._midca[key]
        base = source.replace("-", "_")
        space = SPACE.get(kind)
        name = base
        while True:
            owner = self._owner(name)
            free = ((owner is None and (name == base or name not in self._bases))
                    or (owner == source and (space is None or (space, arity) not in self._used(name))))
            if free and (arity is None or not reserved(name, arity)):
                break
            name += "_"
        self._midca[key] = name
        self._source[name] = source
        if space is not None:
            self._uses.setdefault(name, set()).add((space, arity))
        return name

    @classmethod
    def of(cls, domain: hddl.Domain) -> "Names":
        """The names of a domain, given out by the rules above."""
        entries: list[tuple[str, str, int | None]] = []
        entries += [("predicate", p.name, len(p.params)) for p in domain.predicates.values()]
        entries += [("type", t, 1) for t in domain.types]
        entries += [("action", a.name, len(a.params)) for a in domain.actions.values()]
        entries += [("task", t.name, len(t.params)) for t in domain.tasks.values()]
        entries += [("method", m.name, None) for m in domain.methods]
        entries += [("object", c.name, None) for c in domain.constants]
        names = cls()
        names._written.update(domain.spellings)
        names._bases = {source.replace("-", "_") for _, source, _ in entries}
        reserved = _Reserved([(s.replace("-", "_"), a) for _, s, a in entries if a is not None])
        for kind, source, arity in entries:
            names._assign(kind, source, arity, reserved)
        return names

    def for_problem(self, problem: hddl.Problem) -> "Names":
        """The table of a problem of this domain: this one, and the problem's objects."""
        names = Names(self)
        names._written.update(problem.spellings)
        names._bases |= {o.name.replace("-", "_") for o in problem.objects}
        for o in problem.objects:
            names._assign("object", o.name, None, None)
        return names


class _Reserved:
    """Whether name/arity is midca's vocabulary or defined in SWI-Prolog's system module."""

    cache: dict[tuple[str, int], bool] = {}

    def __init__(self, likely: list[tuple[str, int]]):
        self.ask(likely)

    def ask(self, pairs: list[tuple[str, int]]) -> None:
        todo = sorted({p for p in pairs if p not in self.cache and p not in VOCABULARY})
        if not todo:
            return
        from midca.logic import prolog
        found = prolog.once(
            "findall([_N,_A], (member([_S,_A], Ns), atom_string(_N, _S), functor(_H, _N, _A), "
            "catch(predicate_property(system:_H, defined), _, fail)), Ds)",
            Ns=[[n, a] for n, a in todo])["Ds"]
        defined = {(n, a) for n, a in found}
        for p in todo:
            self.cache[p] = p in defined

    def __call__(self, name: str, arity: int) -> bool:
        if (name, arity) in VOCABULARY:
            return True
        if (name, arity) not in self.cache:
            self.ask([(name, arity)])
        return self.cache[(name, arity)]


_OPERATORS: frozenset | None = None


def _operators() -> frozenset:
    global _OPERATORS
    if _OPERATORS is None:
        from midca.logic import prolog
        _OPERATORS = frozenset(prolog.once("findall(_O, current_op(_, _, _O), Os)")["Os"])
    return _OPERATORS


def atom_text(name: str) -> str:
    """A name as a Prolog atom in a file: as it is when plain, else quoted."""
    if PLAIN.match(name) and name not in _operators():
        return name
    return _quoted(name)


def _quoted(text: str) -> str:
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def _term(name: str, args: Iterable[str]) -> str:
    args = list(args)
    return f"{name}({', '.join(args)})" if args else name


# --- clauses ----------------------------------------------------------------------------

class _Clause:
    """The Prolog variables of one clause, named after the HDDL ones."""

    def __init__(self, names: Names, file: str):
        self.names = names
        self.file = file
        self.used: set[str] = set()
        self.scope: dict[str, str] = {}        # ?x -> X

    def fresh(self, variable: str) -> str:
        stem = re.sub(r"[^A-Za-z0-9_]", "_", variable.lstrip("?"))
        stem = stem[:1].upper() + stem[1:] if stem[:1].isalpha() else "V" + stem
        name = stem
        while name in self.used:
            name += "_"
        self.used.add(name)
        return name

    def bind(self, typed: Iterable[Typed]) -> list[tuple[str, str]]:
        """Prolog variables for HDDL variables now in scope: (Var, type text) of each."""
        out = []
        for t in typed:
            var = self.fresh(t.name)
            self.scope[t.name] = var
            out.append((var, atom_text(self.names.to_midca(t.type, "type"))))
        return out

    def term(self, term: str) -> str:
        if term.startswith("?"):
            return self.scope[term]
        return atom_text(self.names.to_midca(term, "object"))

    def atom(self, a: Atom, kind: str = "predicate") -> str:
        return _term(atom_text(self.names.to_midca(a.name, kind)), map(self.term, a.args))

    # -- formulas --
    def conjunction(self, parts: Iterable, guards: list[tuple[str, str]]) -> list[str]:
        """Goals for a conjunction, in the left-to-right order of the module's docstring;
        `guards` are the (Var, type) of the variables it introduces."""
        positive, equal, unequal, negated, universal, existential, disjunctive = ([] for _ in range(7))
        todo = list(parts)[::-1]            # a stack, its next item last
        while todo:
            f = todo.pop()
            if f is None:
                continue
            if isinstance(f, And):
                todo.extend(reversed(f.args))
            elif isinstance(f, Atom):
                positive.append(self.atom(f))
            elif isinstance(f, Equal):
                equal.append(f"{self.term(f.left)} == {self.term(f.right)}")
            elif isinstance(f, Not):
                inner = f.arg
                if isinstance(inner, Not):
                    todo.append(inner.arg)
                elif isinstance(inner, Equal):
                    unequal.append(f"{self.term(inner.left)} \\== {self.term(inner.right)}")
                elif isinstance(inner, Atom):
                    negated.append(f"\\+ {self.atom(inner)}")
                else:
                    negated.append(f"\\+ {self.parenthesised(inner)}")
            elif isinstance(f, Forall):
                universal.append(self.forall(f))
            elif isinstance(f, Exists):
                existential.append(self.parenthesised(f))
            elif isinstance(f, (Or, Imply)):
                disjunctive.append(self.parenthesised(f))
            else:                                       # pragma: no cover - the reader's types
                raise TypeError(f"not a formula: {f!r}")
        guard_goals = [f"{t}({v})" for v, t in guards]
        return positive + guard_goals + equal + unequal + negated + universal + existential + disjunctive

    def goal(self, formula, guards: list[tuple[str, str]] = ()) -> str:
        """One Prolog goal for a formula (a conjunction in parentheses when it has several)."""
        goals = self.conjunction([formula], list(guards))
        if not goals:
            return "true"
        return goals[0] if len(goals) == 1 else "(" + ", ".join(goals) + ")"

    def parenthesised(self, f) -> str:
        """A compound formula as one goal that can stand after `\\+ ` or in a list."""
        if isinstance(f, Exists):
            saved = dict(self.scope)
            text = self.goal(f.body, self.bind(f.vars))
            self.scope = saved
        elif isinstance(f, Or):
            text = "(" + " ; ".join(self.goal(a) for a in f.args) + ")"
        elif isinstance(f, Imply):
            text = f"(\\+ {self.goal(f.condition)} ; {self.goal(f.then)})"
        elif isinstance(f, Forall):
            text = self.forall(f)
        else:
            text = self.goal(f)
        return text if text.startswith("(") or not (" " in text) else f"({text})"

    def forall(self, f: Forall) -> str:
        saved = dict(self.scope)
        guards = self.bind(f.vars)
        if isinstance(f.body, Imply):
            condition, then = self.goal(f.body.condition, guards), self.goal(f.body.then)
        else:
            condition, then = self.goal(None, guards), self.goal(f.body)
        self.scope = saved
        return f"forall({condition}, {then})"


def _list(items: list[str], indent: int) -> str:
    """A Prolog list, on one line when it fits, else one item a line."""
    one = "[" + ", ".join(items) + "]"
    if indent + len(one) <= WIDTH or not items:
        return one
    pad = " " * (indent + 2)
    return "[ " + f",\n{pad}".join(items) + "\n" + " " * indent + "]"


MOST_VARIANTS = 16       # operators one action with conditional effects may become


def _operator(action: hddl.Action, names: Names, file: str) -> str:
    c = _Clause(names, file)
    guards = c.bind(action.params)
    name = atom_text(names.to_midca(action.name, "action"))
    head = _term(name, [v for v, _ in guards])
    pre = c.conjunction([action.precondition], guards)
    where = f"% {names.spelt(action.name)}  ({Path(file).name}:{action.line})\n"
    variants = _variants(action, file)
    text = where
    for condition, effects in variants:
        vhead = head                            # one name: the conditions tell the variants apart
        if len(variants) > 1:
            text += "%   " + (" and ".join(("" if e.positive else "not ") + c.atom(e.atom) for e in condition)
                              or "otherwise") + "\n"
        vpre = pre + [c.atom(e.atom) for e in condition if e.positive] \
            + [f"\\+ {c.atom(e.atom)}" for e in condition if not e.positive]
        dels = _once(c.atom(e.atom) for e in effects if not e.positive)
        adds = _once(c.atom(e.atom) for e in effects if e.positive)
        pad = len("operator(")
        text += (f"operator({vhead},\n" + " " * pad + _list(vpre, pad) + ",\n"
                 + " " * pad + _list(dels, pad) + ",\n" + " " * pad + _list(adds, pad) + ").\n")
        if action.cost is not None:
            text += f"cost({vhead}, {action.cost}).\n"
    return text


def _variants(action: hddl.Action, file: str) -> list[tuple[tuple, tuple]]:
    """(extra condition literals, effects) of each operator an action becomes: one, or one
    for each way its (when C E) effects' conditions can hold or fail.  C = l1 and ... lm fails
    in m exclusive ways (l1 fails; l1 holds and l2 fails; ...), so the operators' conditions
    never overlap and together cover every state."""
    variants = [((), tuple(action.effects))]
    for condition, effects in action.conditional:
        ways = [(condition, effects)] + [
            (condition[:j] + (hddl.Effect(condition[j].atom, not condition[j].positive),), ())
            for j in range(len(condition))]
        variants = [(_once_literals(c0 + c1), e0 + e1) for c0, e0 in variants for c1, e1 in ways
                    if not _contradicts(c0 + c1)]
        if len(variants) > MOST_VARIANTS:
            raise KbError([Finding(file, action.line, f"action {action.name}: unsupported: its conditional "
                                   f"effects would make more than {MOST_VARIANTS} operators")])
    return variants


def _key(e: hddl.Effect) -> tuple:
    return e.atom.name, e.atom.args, e.positive


def _contradicts(literals) -> bool:
    """Some atom is both asked to hold and to fail."""
    keys = {_key(e) for e in literals}
    return any((name, args, not positive) in keys for name, args, positive in keys)


def _once_literals(literals) -> tuple:
    return tuple({_key(e): e for e in reversed(literals)}[k] for k in dict.fromkeys(map(_key, literals)))


def _method(method: hddl.Method, names: Names, domain: hddl.Domain, file: str,
            effects: "_Effects") -> str:
    c = _Clause(names, file)
    guards = c.bind(method.params)
    pulled, local = _pulled_up(method, domain, effects)
    c.bind(local)                                   # exist only to be asked: no type guard
    task = c.atom(method.task, "task")
    pre = _once(c.conjunction([method.precondition, *pulled], guards))
    subtasks = [c.atom(s, "action" if s.name in domain.actions else "task") for s in method.subtasks]
    name = atom_text(names.to_midca(method.name, "method"))
    pad = len("method(")
    return (f"% {names.spelt(method.name)}  ({Path(file).name}:{method.line})\n"
            f"method({task}, {name},\n" + " " * pad + _list(pre, pad) + ",\n"
            + " " * pad + _list(subtasks, pad) + ").\n")


class _Effects:
    """What each task of a domain may change: the effects of every action some decomposition
    of it can reach, as (predicate, argument types) pairs."""

    def __init__(self, domain: hddl.Domain):
        self.domain = domain
        own = {name: {(e.atom.name, tuple(self._type(a, x) for x in e.atom.args))
                      for e in list(a.effects) + [e for _, es in a.conditional for e in es]}
               for name, a in domain.actions.items()}
        self.methods: dict[str, list[hddl.Method]] = {}
        for m in domain.methods:
            self.methods.setdefault(m.task.name, []).append(m)
        self.changes = dict(own)
        for name in domain.tasks:
            self.changes.setdefault(name, set())
        grown = True
        while grown:                                # a fixpoint: methods may recurse
            grown = False
            for task, ms in self.methods.items():
                got = self.changes.setdefault(task, set())
                for m in ms:
                    for sub in m.subtasks:
                        new = self.changes.get(sub.name, set()) - got
                        if new:
                            got |= new
                            grown = True

    def _type(self, action: hddl.Action, term: str) -> str:
        return _type_of(term, action.params, self.domain)

    def overlap(self, a: str, b: str) -> bool:
        return a in self.domain.ancestors(b) or b in self.domain.ancestors(a)

    def may_change(self, tasks, name: str, types: tuple[str, ...]) -> bool:
        """Whether doing `tasks` may add or delete an atom `name` whose arguments have
        `types`: only when some effect's argument types overlap them all."""
        return any(p == name and all(map(self.overlap, ts, types))
                   for t in tasks for p, ts in self.changes.get(t.name, ()))


def _pulled_up(method: hddl.Method, domain: hddl.Domain, effects: _Effects) -> tuple[list, list]:
    """Literals of its actions' preconditions that must hold where the method is chosen, in
    the method's terms, with the variables they add: all those of its first subtask when that
    is an action (done in the state the method is chosen in), and those of a later one that
    the subtasks before it cannot change (no action they may do has an effect on that
    predicate with arguments of overlapping types; static predicates are the case where no
    action has).  A compound subtask with a single method whose first subtask is an action
    (through any chain of those) counts as that action: its precondition must hold then
    too.  Asked first, they bind parameters that would otherwise range over every object of
    their type, and fail a hopeless method before its decomposition is tried.  An action
    whose precondition is more than literals (a quantifier, a disjunction) gives nothing."""
    type_of = lambda term: _type_of(term, method.params, domain)     # noqa: E731
    out, local = [], []
    for k, sub in enumerate(method.subtasks):
        found = _first_action(sub, domain, effects, f"{k}")
        if found is None:
            continue
        action, bound, fresh = found
        literals = _literals(action.precondition)
        if literals is None:
            continue
        earlier = method.subtasks[:k]
        for f in literals:
            atom = f.arg if isinstance(f, hddl.Not) else f
            pulled = _pulled_literal(atom, bound)
            new = [x for x in _terms(pulled) if x in fresh]
            if new and (isinstance(f, hddl.Not) or isinstance(atom, hddl.Equal)):
                continue                                # would ask an unbound variable
            if k > 0 and (isinstance(atom, hddl.Equal) or effects.may_change(
                    earlier, atom.name, tuple(fresh.get(x) or type_of(x) for x in pulled.args))):
                continue
            for x in new:
                if all(t.name != x for t in local):
                    local.append(hddl.Typed(x, fresh[x]))
            out.append(hddl.Not(pulled, f.line) if isinstance(f, hddl.Not) else pulled)
    return out, local


def _type_of(term: str, params, domain: hddl.Domain) -> str:
    """The type of a parameter among `params` or of a constant; `object` for any other."""
    return next((t.type for t in (*params, *domain.constants) if t.name == term), "object")


def _first_action(sub: hddl.Atom, domain: hddl.Domain, effects: _Effects, tag: str):
    """(action, its parameters' terms, the fresh variables among them with their types) of
    the action `sub` certainly begins with: itself, or through single-method tasks; None."""
    bound: dict[str, str] = {}
    fresh: dict[str, str] = {}
    seen = set()
    while sub.name not in domain.actions:
        methods = effects.methods.get(sub.name, [])
        if len(methods) != 1 or sub.name in seen or not methods[0].subtasks:
            return None
        seen.add(sub.name)
        m = methods[0]
        inner = {x: (bound.get(a, a) if a.startswith("?") else a) for x, a in zip(m.task.args, sub.args)}
        for p in m.params:
            if p.name not in inner:                     # the method's own: unknown up here
                inner[p.name] = f"{p.name}-{tag}-{len(fresh)}"
                fresh[inner[p.name]] = p.type
        bound = inner
        first = m.subtasks[0]
        sub = hddl.Atom(first.name, tuple(bound.get(a, a) for a in first.args), first.line)
    action = domain.actions[sub.name]
    return action, {p.name: a for p, a in zip(action.params, sub.args)}, fresh


def _terms(f) -> list[str]:
    return list(f.args) if isinstance(f, hddl.Atom) else [f.left, f.right]


def _literals(formula) -> list | None:
    """The literals of a conjunction of literals, or None for any other formula."""
    out, todo = [], [formula] if formula is not None else []
    while todo:
        f = todo.pop()
        if isinstance(f, hddl.And):
            todo.extend(reversed(f.args))
        elif isinstance(f, (hddl.Atom, hddl.Equal)) or \
                (isinstance(f, hddl.Not) and isinstance(f.arg, (hddl.Atom, hddl.Equal))):
            out.append(f)
        else:
            return None
    return out


def _pulled_literal(f, bound: dict):
    if isinstance(f, hddl.Atom):
        return hddl.Atom(f.name, tuple(bound.get(x, x) for x in f.args), f.line)
    return hddl.Equal(bound.get(f.left, f.left), bound.get(f.right, f.right), f.line)


def _once(items: Iterable[str]) -> list[str]:
    return list(dict.fromkeys(items))


# --- files ------------------------------------------------------------------------------

def domain_text(domain: hddl.Domain, names: Names, language: str = "hddl") -> str:
    """The text of domain.pl."""
    t = lambda name: atom_text(names.to_midca(name, "type"))  # noqa: E731
    out = [f"/** <module> {domain.name}: {MARK} from {domain.file}\n\n",
           f"The {language.upper()} domain {domain.name}, translated by `midca import {language}`: "
           "edit the source and\nimport it again rather than edit this file, which the next "
           "import overwrites.\nNames are lowercase here, with `_` for `-`; names.pl lists those "
           "spelt otherwise\nin the source.  Each problem's init/1 has a fact of every object's type "
           "and of\neach of its ancestor types.  Preconditions are ordered for left-to-right\n"
           "evaluation: atoms, then a type guard of every parameter, then comparisons,\n"
           "negations and quantified formulas (midca.lang.to_midca says exactly how).\n*/\n"]
    out.append("\n% --- types ---\n")
    facts = [f"type({t(name)})." for name in domain.types]
    width = max(map(len, facts)) + 2
    for fact, name in zip(facts, domain.types):
        parents = domain.parents[name]
        note = f"% a kind of {' and of '.join(t(p) for p in parents)}" if parents else "% the root"
        out.append(f"{fact:<{width}}{note}\n")
    out.append("\n% --- predicates ---\n")
    for p in domain.predicates.values():
        head = _term(atom_text(names.to_midca(p.name, "predicate")), [t(x.type) for x in p.params])
        out.append(f"predicate({head}).\n")
    if domain.constants:
        out.append("\n% --- constants (in every problem's init/1 with their types) ---\n")
        for c in domain.constants:
            out.append(f"%   {atom_text(names.to_midca(c.name, 'object'))} - {t(c.type)}\n")
    if domain.tasks:
        out.append("\n% --- compound tasks (HDDL's :task), done by the methods below ---\n")
        for task in domain.tasks.values():
            head = _term(atom_text(names.to_midca(task.name, "task")), [t(x.type) for x in task.params])
            out.append(f"%   {head}\n")
    out.append("\n% --- operators: the actions ---\n")
    for action in domain.actions.values():
        out.append("\n" + _operator(action, names, domain.file))
    if domain.methods:
        out.append("\n% --- methods, tried in this order ---\n")
        effects = _Effects(domain)
        for method in domain.methods:
            out.append("\n" + _method(method, names, domain, domain.file, effects))
    return "".join(out)


def problem_text(problem: hddl.Problem, domain: hddl.Domain, names: Names) -> str:
    """The text of a problem's file."""
    objects = {}
    for o in list(domain.constants) + list(problem.objects):
        objects.setdefault(o.name, o.type)
    type_text = {ty: atom_text(names.to_midca(ty, "type")) for ty in domain.types}
    lines: list[str] = []
    ancestry: dict[str, list[str]] = {}
    for name, ty in objects.items():
        if ty not in ancestry:
            ancestry[ty] = [type_text[a] for a in domain.ancestors(ty)]
        o = atom_text(names.to_midca(name, "object"))
        lines.append(", ".join(f"{a}({o})" for a in ancestry[ty]))
    object_text: dict[str, str] = {}
    predicate_text: dict[str, str] = {}
    facts: dict[str, None] = {}
    for a in problem.init:
        p = predicate_text.get(a.name)
        if p is None:
            p = predicate_text[a.name] = atom_text(names.to_midca(a.name, "predicate"))
        args = []
        for x in a.args:
            o = object_text.get(x)
            if o is None:
                o = object_text[x] = atom_text(names.to_midca(x, "object"))
            args.append(o)
        facts[f"{p}({', '.join(args)})" if args else p] = None
    lines += list(facts)
    out = [f"% {problem.name}: {MARK} from {problem.file}\n",
           f"% A problem of {domain.name}.  init/1 has the objects with their types first, then the "
           "initial\n% state.\n",
           "init([\n    " + ",\n    ".join(lines) + "\n]).\n" if lines else "init([]).\n"]
    c = _Clause(names, problem.file)
    for var, _ in c.bind(problem.parameters):       # open in one task each: `_` says so to Prolog
        c.scope.update({k: "_" + v for k, v in c.scope.items() if v == var})
    if problem.tasks:
        tasks = [c.atom(t, "action" if t.name in domain.actions else "task") for t in problem.tasks]
        out.append("tasks([\n    " + ",\n    ".join(tasks) + "\n]).\n")
    if problem.goal is not None:
        goal = [c.atom(g.atom) if g.positive else f"not({c.atom(g.atom)})" for g in problem.goal]
        out.append("goal([\n    " + ",\n    ".join(goal) + "\n]).\n" if goal else "goal([]).\n")
    return "".join(out)


def names_text(domain: hddl.Domain, names: Names) -> str:
    """The text of names.pl."""
    out = [f"% The source's names of {domain.name}: {MARK} from {domain.file}\n",
           "% source_name(MidcaName, SourceName) for each name of the domain spelt otherwise in "
           "the\n% source, source_name(Problem, MidcaName, SourceName) for each object of a "
           "problem\n% (problems/Problem.pl) spelt otherwise; any other name is spelt the same.\n",
           ":- dynamic source_name/2, source_name/3.\n\n"]
    out += [f"source_name({atom_text(m)}, {_quoted(s)}).\n" for m, s in names.renamed()]
    for stem, table in names.problems.items():
        out += [f"source_name({atom_text(stem)}, {atom_text(m)}, {_quoted(s)}).\n"
                for m, s in table.renamed()]
    return "".join(out)


# --- the API ----------------------------------------------------------------------------

@dataclass
class Translation:
    """What `translate` wrote."""
    folder: Path
    names: Names
    domain: hddl.Domain
    problems: list[tuple[hddl.Problem, Path]] = field(default_factory=list)

    def summary(self) -> str:
        d = self.domain
        n = lambda k, w: f"{k} {w}{'s' * (k != 1)}"  # noqa: E731
        return (f"{self.folder}: {n(len(d.types), 'type')}, {n(len(d.predicates), 'predicate')}, "
                f"{n(len(d.actions), 'action')}, {n(len(d.methods), 'method')}, "
                f"{n(len(self.problems), 'problem')}")


def translate(domain_path: str | os.PathLike, problem_paths: Iterable[str | os.PathLike],
              out_dir: str | os.PathLike, force: bool = False, language: str = "hddl") -> Names:
    """Write the midca domain folder `out_dir` for an HDDL/PDDL domain and its problems;
    the domain's names table (`.problems[stem]`: each problem's).  UsageError, listing
    them, for files of `out_dir` that midca import did not write (unless `force`); KbError
    naming file and line for what cannot be read."""
    return translation(domain_path, problem_paths, out_dir, force, language).names


def translation(domain_path, problem_paths, out_dir, force: bool = False,
                language: str = "hddl", domain: hddl.Domain | None = None) -> Translation:
    """`translate`, with all it wrote (for the summary of `midca import`); `domain` is the
    domain file already read, if it is."""
    with gc_paused():
        return _translation(domain_path, problem_paths, out_dir, force, language, domain)


def _translation(domain_path, problem_paths, out_dir, force, language, domain) -> Translation:
    domain_path = Path(domain_path)
    if not domain_path.is_file():
        raise UsageError(f"no such domain file: {domain_path}")
    problem_paths = [Path(p) for p in problem_paths]
    missing = [str(p) for p in problem_paths if not p.is_file()]
    if missing:
        raise UsageError(f"no such problem file{'s' * (len(missing) > 1)}: {', '.join(missing)}")
    stems: dict[str, Path] = {}
    for p in problem_paths:
        if p.stem in stems and stems[p.stem].resolve() != p.resolve():
            raise UsageError(f"two problems would both be problems/{p.stem}.pl: {stems[p.stem]} and {p}")
        stems[p.stem] = p
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out} is a file, not a folder")
    if domain is None:
        domain = hddl.read_domain(domain_path, language)
    problems = [hddl.read_problem(p, domain, language) for p in stems.values()]
    names = Names.of(domain)
    for problem, path in zip(problems, stems.values()):
        names.problems[path.stem] = names.for_problem(problem)
    files = {out / "domain.pl": lambda: domain_text(domain, names, language),
             out / "names.pl": lambda: names_text(domain, names)}
    targets = []
    for problem, path in zip(problems, stems.values()):
        target = out / "problems" / f"{path.stem}.pl"
        files[target] = (lambda p=problem, n=names.problems[path.stem]: problem_text(p, domain, n))
        targets.append((problem, target))
    foreign = [str(f) for f in files if f.exists() and not _ours(f)]
    if foreign and not force:
        raise UsageError(f"{out}: not overwriting file{'s' * (len(foreign) > 1)} that midca import "
                         f"did not write: {', '.join(foreign)} (use --force to overwrite)")
    (out / "problems").mkdir(parents=True, exist_ok=True)
    for f, text in files.items():
        f.write_text(text(), encoding="utf-8")
    return Translation(out, names, domain, targets)


def _ours(path: Path) -> bool:
    """Whether a file carries the mark of midca import on its first line."""
    try:
        with path.open(encoding="utf-8", errors="replace") as f:
            return MARK in f.readline()
    except OSError:
        return False


_SCRATCH: Path | None = None


def _scratch() -> Path:
    """A temporary folder of this process's translations, removed when it exits."""
    global _SCRATCH
    if _SCRATCH is None or not _SCRATCH.is_dir():
        _SCRATCH = Path(tempfile.mkdtemp(prefix="midca-import-"))
        atexit.register(shutil.rmtree, _SCRATCH, True)
    return _SCRATCH


def load(domain_path: str | os.PathLike, problem_path: str | os.PathLike):
    """(Domain, Problem, Names): an HDDL/PDDL domain and problem translated into a temporary
    folder (kept while the process runs) and loaded, ready to plan for."""
    from midca.logic.domain import Domain, Problem
    language = "pddl" if Path(domain_path).suffix.lower() == ".pddl" else "hddl"
    domain = hddl.read_domain(domain_path, language)
    folder = Path(tempfile.mkdtemp(dir=_scratch())) / _folder_name(domain.name)
    t = translation(domain_path, [problem_path], folder, domain=domain, language=language)
    loaded = Domain.load(folder)
    return loaded, Problem.load(t.problems[0][1]), t.names.problems[Path(problem_path).stem]


def _folder_name(name: str) -> str:
    return re.sub(r"[^a-z0-9_]+", "_", name.lower()).strip("_") or "domain"


def is_source(path: str | os.PathLike) -> bool:
    """Whether a path is an HDDL or PDDL file: by its extension (.hddl, .pddl), or by its
    text beginning with `(define` (after blanks and `;` comments)."""
    p = Path(path)
    if p.suffix.lower() in (".hddl", ".pddl"):
        return True
    if not p.is_file():
        return False
    try:
        with p.open(encoding="utf-8", errors="replace") as f:
            head = f.read(8192)
    except OSError:
        return False
    text = re.sub(r"(?m)^\s*;.*$", "", head).lstrip().lower()
    return re.match(r"\(\s*define\b", text) is not None

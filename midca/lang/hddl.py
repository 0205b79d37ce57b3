"""HDDL and PDDL domains and problems, read into small dataclasses.

HDDL (the language of the IPC 2020 HTN track) is PDDL with tasks, methods and an initial
task network, so one reader takes both; `language="pddl"` refuses HDDL's constructs.
What is read:

* domains: `:requirements` (read, not enforced: what a domain uses is checked where it
  is used), `:types` (a hierarchy of any depth; a type without a parent is a child of
  `object`), `:constants`, `:predicates`, `:task`, `:method` (`:parameters`, `:task`,
  `:precondition`, `:constraints`, and `:ordered-subtasks`/`:ordered-tasks`, or
  `:subtasks`/`:tasks` with `:ordering`, whose constraints are sorted into the one total
  order they must give), `:action` (`:parameters`, `:precondition`, `:effect`), and
  `:functions` for action costs only (`(total-cost)`, increased by a constant);
* preconditions and constraints: atoms, `and`, `or`, `not`, `imply`, `=`, `forall`,
  `exists`;
* effects: `and` of atoms and `(not atom)`, and `(increase (total-cost) N)`; in PDDL also
  `(when C E)` with C a conjunction of literals (midca.lang.to_midca splits the action);
* problems: `:objects`, `:init`, `:htn` (its parameters each in one task only), `:goal` (a conjunction of
  literals) and `:metric` of the total cost.

Anything else a domain or problem uses (universal effects, conditional ones in HDDL, numeric
fluents, durative actions, derived predicates, `either` types, ...) is a `KbError` at its
file and line, "unsupported: ...": never a partial reading.  Names are lowercased (both
languages are case-insensitive); variables keep their `?`.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

from midca.errors import Finding, KbError
from midca.lang.sexpr import SList, gc_paused, read

ROOT = "object"
DOMAIN_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions", ":task",
                   ":method", ":action", ":durative-action", ":derived", ":constraints",
                   ":process", ":event", ":extends", ":timeless")
PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":htn", ":goal", ":metric",
                    ":constraints", ":length")
TOTAL_COST = "total-cost"
MAX_DEPTH = 200          # formulas nested deeper are refused, not a Python recursion error


# --- the data -----------------------------------------------------------------------------

@dataclass(frozen=True)
class Typed:
    """A typed name: a parameter `?x - t` (name with its `?`), an object or a constant."""
    name: str
    type: str


@dataclass(frozen=True)
class Atom:
    """An atom (or a task): a predicate and its arguments, variables written `?x`."""
    name: str
    args: tuple[str, ...]
    line: int = 0


@dataclass(frozen=True)
class Equal:
    left: str
    right: str
    line: int = 0


@dataclass(frozen=True)
class Not:
    arg: "Formula"
    line: int = 0


@dataclass(frozen=True)
class And:
    args: tuple["Formula", ...]
    line: int = 0


@dataclass(frozen=True)
class Or:
    args: tuple["Formula", ...]
    line: int = 0


@dataclass(frozen=True)
class Imply:
    condition: "Formula"
    then: "Formula"
    line: int = 0


@dataclass(frozen=True)
class Forall:
    vars: tuple[Typed, ...]
    body: "Formula"
    line: int = 0


@dataclass(frozen=True)
class Exists:
    vars: tuple[Typed, ...]
    body: "Formula"
    line: int = 0


Formula = Union[Atom, Equal, Not, And, Or, Imply, Forall, Exists]


@dataclass(frozen=True)
class Effect:
    """An effect literal: the atom is added (`positive`) or deleted."""
    atom: Atom
    positive: bool


@dataclass(frozen=True)
class Predicate:
    name: str
    params: tuple[Typed, ...]
    line: int = 0


@dataclass(frozen=True)
class Task:
    """A compound task's declaration (`:task`)."""
    name: str
    params: tuple[Typed, ...]
    line: int = 0


@dataclass(frozen=True)
class Action:
    name: str
    params: tuple[Typed, ...]
    precondition: Formula | None
    effects: tuple[Effect, ...]
    cost: int | float | None = None          # its (increase (total-cost) N), if any
    line: int = 0
    # its conditional effects: (condition literals, effects), each (when C E) of the source
    conditional: tuple[tuple[tuple[Effect, ...], tuple[Effect, ...]], ...] = ()


@dataclass(frozen=True)
class Method:
    name: str
    params: tuple[Typed, ...]
    task: Atom
    precondition: Formula | None          # with the :constraints, conjoined
    subtasks: tuple[Atom, ...]            # in their one total order
    line: int = 0


@dataclass
class Domain:
    name: str
    file: str
    requirements: tuple[str, ...] = ()
    parents: dict[str, tuple[str, ...]] = field(default_factory=dict)   # type -> its parents
    constants: tuple[Typed, ...] = ()
    predicates: dict[str, Predicate] = field(default_factory=dict)
    tasks: dict[str, Task] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)
    methods: list[Method] = field(default_factory=list)
    spellings: dict[str, str] = field(default_factory=dict)     # lowercased -> as written
    line: int = 1

    @property
    def types(self) -> list[str]:
        """Every type, `object` first, then in the order declared."""
        return list(self.parents)

    def ancestors(self, type_: str) -> list[str]:
        """The type, then its ancestors up to `object`, each once."""
        seen, todo = [], [type_]
        while todo:
            t = todo.pop(0)
            if t not in seen:
                seen.append(t)
                todo.extend(self.parents.get(t, ()))
        return seen

    def arity(self, name: str) -> int | None:
        """The number of arguments of a task or action, None for an unknown name."""
        known = self.actions.get(name) or self.tasks.get(name)
        return None if known is None else len(known.params)


@dataclass
class Problem:
    name: str
    file: str
    domain_name: str
    objects: tuple[Typed, ...] = ()
    init: tuple[Atom, ...] = ()
    tasks: tuple[Atom, ...] = ()               # the initial task network, in its order
    parameters: tuple[Typed, ...] = ()         # the network's :parameters, open in its tasks
    goal: tuple[Effect, ...] | None = None     # a conjunction of literals
    spellings: dict[str, str] = field(default_factory=dict)
    line: int = 1


# --- reading ------------------------------------------------------------------------------

def read_domain(path: str | os.PathLike, language: str = "hddl") -> Domain:
    """The domain in an HDDL or PDDL file (KbError naming file and line of what is wrong
    or unsupported; `language="pddl"` also refuses tasks and methods)."""
    file = str(path)
    spellings: dict[str, str] = {}
    define = _definition(file, "domain", DOMAIN_SECTIONS, spellings)
    return _DomainReader(file, language, spellings).read(define)


def read_problem(path: str | os.PathLike, domain: Domain, language: str = "hddl") -> Problem:
    """The problem in an HDDL or PDDL file, of `domain` (KbError naming file and line)."""
    file = str(path)
    spellings: dict[str, str] = {}
    with gc_paused():
        define = _definition(file, "problem", PROBLEM_SECTIONS, spellings)
        return _ProblemReader(file, domain, language, spellings).read(define)


def _fail(file: str, line: int, message: str):
    raise KbError([Finding(file, line, message)])


def _definition(file: str, kind: str, sections, spellings) -> SList:
    try:
        text = Path(file).read_text(encoding="utf-8", errors="replace")
    except OSError as e:
        raise KbError([Finding(file, 0, f"cannot read the file: {e.strerror}")]) from None
    forms = read(text, file, sections, spellings)
    lists = [f for f in forms if isinstance(f, SList)]
    if not lists or len(forms) != len(lists):
        _fail(file, lists[0].line if lists else 1, f"expected one (define ({kind} NAME) ...)")
    define = lists[0]
    if len(lists) > 1:
        _fail(file, lists[1].line, f"text after the end of the (define ...) of line {define.line}: "
                                   "is there one ')' too many before this line?")
    if define.head != "define" or len(define) < 2 or not isinstance(define[1], SList) \
            or len(define[1]) != 2 or not isinstance(define[1][1], str):
        _fail(file, define.line, f"expected (define ({kind} NAME) ...)")
    if define[1][0] != kind:
        other = "problem" if kind == "domain" else "domain"
        hint = f": this is a {other} file" if define[1][0] == other else ""
        _fail(file, define.line, f"expected (define ({kind} NAME) ...){hint}")
    for section in define[2:]:
        if not isinstance(section, SList) or section.head is None or not section.head.startswith(":"):
            _fail(file, getattr(section, "line", define.line),
                  f"expected a section (:keyword ...), found {_show(section)}")
    return define


def _show(form, most: int = 60) -> str:
    """A form as text, shortened, for messages."""
    parts: list[str] = []
    stack = [(form, 0)]
    while stack and sum(map(len, parts)) < most:
        f, i = stack.pop()
        if isinstance(f, str):
            parts.append(f)
            continue
        if i == 0:
            parts.append("(")
        if i < len(f):
            stack.append((f, i + 1))
            stack.append((f[i], 0))
        else:
            parts.append(")")
    text = " ".join(parts).replace("( ", "(").replace(" )", ")")
    return text if len(text) <= most else text[:most] + " ..."


def _keywords(file: str, form: SList, start: int, allowed: tuple[str, ...], what: str) -> dict:
    """The `:key value` pairs of form[start:], each key once and one of `allowed`."""
    pairs: dict = {}
    items = form[start:]
    i = 0
    while i < len(items):
        key = items[i]
        if not isinstance(key, str) or not key.startswith(":"):
            _fail(file, getattr(key, "line", form.line), f"{what}: expected a keyword such as "
                  f"{allowed[0]}, found {_show(key)}")
        if key not in allowed:
            _fail(file, form.line, f"{what}: unsupported or unknown keyword {key} (known: "
                  f"{', '.join(allowed)})")
        if key in pairs:
            _fail(file, form.line, f"{what}: {key} is given twice")
        if i + 1 >= len(items):
            _fail(file, form.line, f"{what}: {key} has no value")
        pairs[key] = items[i + 1]
        i += 2
    return pairs


def _is_var(term: str) -> bool:
    return term.startswith("?")


def _typed_list(file: str, form, line: int, what: str, variables: bool) -> list[Typed]:
    """`a b - t c` as Typed names (untyped ones are objects)."""
    if isinstance(form, str):
        _fail(file, line, f"{what}: expected a list, found {form}")
    out: list[Typed] = []
    pending: list[str] = []
    i = 0
    while i < len(form):
        item = form[i]
        if isinstance(item, SList):
            _fail(file, item.line, f"{what}: expected a name, found {_show(item)}")
        if item == "-":
            if i + 1 >= len(form):
                _fail(file, line, f"{what}: '-' with no type after it")
            type_ = form[i + 1]
            if isinstance(type_, SList):
                if type_.head == "either":
                    _fail(file, type_.line, f"{what}: unsupported: (either ...) types")
                _fail(file, type_.line, f"{what}: expected a type name, found {_show(type_)}")
            if not pending:
                _fail(file, line, f"{what}: '- {type_}' names no {'variable' if variables else 'name'}")
            out += [Typed(n, type_) for n in pending]
            pending = []
            i += 2
            continue
        if variables != _is_var(item):
            _fail(file, line, f"{what}: {item} is not a {'variable (?name)' if variables else 'name'}")
        pending.append(item)
        i += 1
    out += [Typed(n, ROOT) for n in pending]
    return out


class _Reader:
    """What the readers of domains and problems share: formulas and their checks."""

    def __init__(self, file: str, language: str):
        if language not in ("hddl", "pddl"):
            raise ValueError(f"unknown language {language!r}")
        self.file = file
        self.language = language

    def fail(self, line: int, message: str):
        _fail(self.file, line, message)

    def line_of(self, form, default: int) -> int:
        return form.line if isinstance(form, SList) else default

    # -- terms and atoms --
    def term(self, term, scope: dict[str, str], constants, line: int, what: str) -> str:
        if isinstance(term, SList):
            self.fail(term.line, f"{what}: unsupported: a function term {_show(term)} "
                                 "(numeric fluents and object fluents)")
        if _is_var(term):
            if term not in scope:
                self.fail(line, f"{what}: {term} is not declared (no parameter or quantified "
                                "variable of that name)")
        elif constants is not None and term not in constants:
            self.fail(line, f"{what}: {term} is neither a parameter nor a known constant")
        return term

    def atom(self, form: SList, predicates, scope, constants, what: str) -> Atom:
        name = form[0]
        if isinstance(name, SList):
            self.fail(form.line, f"{what}: expected an atom (name args...), found {_show(form)}")
        declared = predicates.get(name)
        if declared is None:
            self.fail(form.line, f"{what}: unknown predicate {name} in {_show(form)}")
        args = tuple(self.term(a, scope, constants, form.line, what) for a in form[1:])
        if len(args) != len(declared.params):
            self.fail(form.line, f"{what}: {name} takes {len(declared.params)} argument"
                                 f"{'s' * (len(declared.params) != 1)}, {_show(form)} has {len(args)}")
        return Atom(name, args, form.line)

    # -- formulas --
    def formula(self, form, predicates, scope: dict[str, str], constants, what: str,
                at: int = 0, depth: int = 0) -> Formula | None:
        """A goal description; None for the empty one, `()` or `(and)`.  `at` is the line
        of the form that holds it."""
        if depth > MAX_DEPTH:
            self.fail(self.line_of(form, at), f"{what}: unsupported: a formula nested more than "
                                              f"{MAX_DEPTH} levels deep")
        if isinstance(form, str):
            self.fail(at, f"{what}: expected a formula in parentheses, found {form}")
        line = form.line
        if not form:
            return None
        head = form.head
        def sub(f, s=scope):
            return self.formula(f, predicates, s, constants, what, line, depth + 1)
        if head == "and":
            parts = tuple(p for p in (sub(f) for f in form[1:]) if p is not None)
            return And(parts, line) if parts else None
        if head == "or":
            parts = tuple(p for p in (sub(f) for f in form[1:]) if p is not None)
            if not parts:
                self.fail(line, f"{what}: an empty (or), which never holds")
            return Or(parts, line)
        if head == "not":
            if len(form) != 2:
                self.fail(line, f"{what}: (not ...) takes one formula")
            inner = sub(form[1])
            if inner is None:
                self.fail(line, f"{what}: (not ()) never holds")
            return Not(inner, line)
        if head == "imply":
            if len(form) != 3:
                self.fail(line, f"{what}: (imply ...) takes two formulas")
            condition, then = sub(form[1]), sub(form[2])
            if condition is None:
                return then
            return Imply(condition, then if then is not None else And((), line), line)
        if head in ("forall", "exists"):
            if len(form) != 3:
                self.fail(line, f"{what}: ({head} (vars) formula) takes a list of variables and "
                                "one formula")
            variables = tuple(_typed_list(self.file, form[1], line, f"{what}: {head}", True))
            self.known_types(variables, line, what)
            inner_scope = {**scope, **{v.name: v.type for v in variables}}
            body = sub(form[2], inner_scope)
            if body is None:
                body = And((), line)
            return (Forall if head == "forall" else Exists)(variables, body, line)
        if head == "=":
            if len(form) != 3:
                self.fail(line, f"{what}: (= a b) takes two terms")
            return Equal(self.term(form[1], scope, constants, line, what),
                         self.term(form[2], scope, constants, line, what), line)
        if head == "when":
            self.fail(line, f"{what}: unsupported: a conditional effect (when ...) in a precondition")
        if head in ("<", ">", "<=", ">="):
            self.fail(line, f"{what}: unsupported: a numeric comparison ({head} ...)")
        if head is None:
            self.fail(line, f"{what}: expected a formula, found {_show(form)}")
        return self.atom(form, predicates, scope, constants, what)

    def known_types(self, typed, line: int, what: str) -> None:
        for t in typed:
            if t.type not in self.types:
                self.fail(line, f"{what}: unknown type {t.type} of {t.name}")

    @property
    def types(self):
        raise NotImplementedError


class _DomainReader(_Reader):

    def __init__(self, file: str, language: str, spellings):
        super().__init__(file, language)
        self.d = Domain("", file, spellings=spellings)
        self.d.parents[ROOT] = ()

    @property
    def types(self):
        return self.d.parents

    def read(self, define: SList) -> Domain:
        d = self.d
        d.name, d.line = define[1][1], define.line
        order = {k: i for i, k in enumerate(DOMAIN_SECTIONS)}
        seen: dict[str, int] = {}
        # Declarations come first, whatever the file's order: types, constants, predicates,
        # tasks, actions, then methods (which name all the others).
        for section in sorted(define[2:], key=lambda s: (_PHASE.get(s.head, 9), 0)):
            head = section.head
            if head not in order:
                self.fail(section.line, f"unknown section ({head} ...) in a domain")
            if head in _ONCE and head in seen:
                self.fail(section.line, f"a second ({head} ...) section (the first is at line {seen[head]})")
            seen.setdefault(head, section.line)
            getattr(self, "section_" + head[1:].replace("-", "_"))(section)
        return d

    def hierarchical(self, section: SList) -> None:
        if self.language == "pddl":
            self.fail(section.line, f"({section.head} ...) is HDDL, not PDDL: import it as hddl")

    def unsupported(self, section: SList, what: str) -> None:
        self.fail(section.line, f"unsupported: {what} ({section.head} ...)")

    # -- sections --
    def section_requirements(self, s: SList) -> None:
        self.d.requirements = tuple(r for r in s[1:] if isinstance(r, str))

    def section_types(self, s: SList) -> None:
        for t in _typed_list(self.file, s[1:], s.line, "(:types ...)", False):
            if t.name == ROOT:
                if t.type != ROOT:
                    self.fail(s.line, f"(:types ...): object is the root type; it has no parent {t.type}")
                continue
            parents = self.d.parents.get(t.name, ())
            if t.type not in parents:
                self.d.parents[t.name] = parents + (t.type,)
        for name, parents in list(self.d.parents.items()):
            for p in parents:
                if p not in self.d.parents:
                    self.d.parents[p] = (ROOT,)      # a parent used but not declared
        for name in self.d.parents:
            if name != ROOT and name in self.d.ancestors(name)[1:]:
                self.fail(s.line, f"(:types ...): the type {name} is its own ancestor")

    def section_constants(self, s: SList) -> None:
        constants = _typed_list(self.file, s[1:], s.line, "(:constants ...)", False)
        self.known_types(constants, s.line, "(:constants ...)")
        self.d.constants += tuple(constants)

    def section_predicates(self, s: SList) -> None:
        for p in s[1:]:
            if not isinstance(p, SList) or p.head is None:
                self.fail(self.line_of(p, s.line), f"(:predicates ...): expected (name ?arg - type ...), "
                                                  f"found {_show(p)}")
            params = tuple(_typed_list(self.file, p[1:], p.line, f"predicate {p.head}", True))
            self.known_types(params, p.line, f"predicate {p.head}")
            if p.head in self.d.predicates:
                self.fail(p.line, f"predicate {p.head} is declared twice")
            self.d.predicates[p.head] = Predicate(p.head, params, p.line)

    def section_functions(self, s: SList) -> None:
        items = list(s[1:])
        i = 0
        while i < len(items):
            f = items[i]
            if isinstance(f, SList) and f.head == TOTAL_COST and len(f) == 1:
                i += 1
                if i + 1 < len(items) and items[i] == "-" and items[i + 1] == "number":
                    i += 2
                continue
            self.fail(self.line_of(f, s.line), f"unsupported: numeric fluents ({_show(f)} in "
                                               "(:functions ...); only (total-cost) is)")

    def section_task(self, s: SList) -> None:
        self.hierarchical(s)
        if len(s) < 2 or not isinstance(s[1], str):
            self.fail(s.line, "(:task NAME :parameters (...)) needs a name")
        name = s[1]
        what = f"task {name}"
        keys = _keywords(self.file, s, 2, (":parameters",), what)
        params = tuple(_typed_list(self.file, keys.get(":parameters", SList(s.line)), s.line, what, True))
        self.known_types(params, s.line, what)
        if name in self.d.tasks:
            self.fail(s.line, f"task {name} is declared twice")
        self.d.tasks[name] = Task(name, params, s.line)

    def section_action(self, s: SList) -> None:
        if len(s) < 2 or not isinstance(s[1], str):
            self.fail(s.line, "(:action NAME ...) needs a name")
        name = s[1]
        what = f"action {name}"
        keys = _keywords(self.file, s, 2, (":parameters", ":precondition", ":effect"), what)
        params = tuple(_typed_list(self.file, keys.get(":parameters", SList(s.line)), s.line, what, True))
        self.known_types(params, s.line, what)
        scope = self.scope(params, s.line, what)
        constants = {c.name for c in self.d.constants}
        pre = keys.get(":precondition", SList(s.line))
        precondition = self.formula(pre, self.d.predicates, scope, constants, f"{what}: precondition",
                                    s.line)
        self.conditional = []
        effects, cost = self.effects(keys.get(":effect", SList(s.line)), scope, constants, what, s.line)
        if name in self.d.actions:
            self.fail(s.line, f"action {name} is declared twice")
        if name in self.d.tasks:
            self.fail(s.line, f"{name} is both a task and an action")
        self.d.actions[name] = Action(name, params, precondition, tuple(effects), cost, s.line,
                                      tuple(self.conditional))

    def section_method(self, s: SList) -> None:
        self.hierarchical(s)
        if len(s) < 2 or not isinstance(s[1], str):
            self.fail(s.line, "(:method NAME ...) needs a name")
        name = s[1]
        what = f"method {name}"
        keys = _keywords(self.file, s, 2, (":parameters", ":task", ":precondition", ":constraints",
                                           ":ordered-subtasks", ":ordered-tasks", ":subtasks",
                                           ":tasks", ":ordering"), what)
        params = tuple(_typed_list(self.file, keys.get(":parameters", SList(s.line)), s.line, what, True))
        self.known_types(params, s.line, what)
        scope = self.scope(params, s.line, what)
        constants = {c.name for c in self.d.constants}
        if ":task" not in keys:
            self.fail(s.line, f"{what}: no :task (the task it decomposes)")
        task = self.task(keys[":task"], scope, constants, s.line, what)
        if task.name in self.d.actions:
            self.fail(task.line or s.line, f"{what}: {task.name} is an action, not a compound task: "
                                           "methods decompose compound tasks")
        parts = [self.formula(keys[k], self.d.predicates, scope, constants, f"{what}: {k[1:]}", s.line)
                 for k in (":precondition", ":constraints") if k in keys]
        parts = tuple(p for p in parts if p is not None)
        precondition = None if not parts else parts[0] if len(parts) == 1 else And(parts, s.line)
        subtasks = self.network(keys, scope, constants, s.line, what)
        if any(m.name == name for m in self.d.methods):
            self.fail(s.line, f"method {name} is declared twice")
        self.d.methods.append(Method(name, params, task, precondition, tuple(subtasks), s.line))

    def section_durative_action(self, s: SList) -> None:
        self.unsupported(s, "a durative action")

    def section_derived(self, s: SList) -> None:
        self.unsupported(s, "a derived predicate")

    def section_constraints(self, s: SList) -> None:
        self.unsupported(s, "state-trajectory constraints")

    def section_process(self, s: SList) -> None:
        self.unsupported(s, "a process (PDDL+)")

    def section_event(self, s: SList) -> None:
        self.unsupported(s, "an event (PDDL+)")

    def section_extends(self, s: SList) -> None:
        self.unsupported(s, "a domain that extends another")

    def section_timeless(self, s: SList) -> None:
        self.unsupported(s, "timeless facts")

    # -- parts --
    def scope(self, params, line: int, what: str) -> dict[str, str]:
        scope: dict[str, str] = {}
        for p in params:
            if p.name in scope:
                self.fail(line, f"{what}: the parameter {p.name} is declared twice")
            scope[p.name] = p.type
        return scope

    def task(self, form, scope, constants, line: int, what: str) -> Atom:
        """A task term (name args...) of a declared task or action."""
        if not isinstance(form, SList) or form.head is None:
            self.fail(self.line_of(form, line),
                      f"{what}: expected a task (name args...), found {_show(form)}")
        name = form.head
        arity = self.d.arity(name)
        if arity is None:
            self.fail(form.line, f"{what}: unknown task {name} (neither a :task nor an :action)")
        args = tuple(self.term(a, scope, constants, form.line, what) for a in form[1:])
        if len(args) != arity:
            self.fail(form.line, f"{what}: {name} takes {arity} argument{'s' * (arity != 1)}, "
                                 f"{_show(form)} has {len(args)}")
        return Atom(name, args, form.line)

    def network(self, keys: dict, scope, constants, line: int, what: str) -> list[Atom]:
        return task_network(self, keys, lambda f, l: self.task(f, scope, constants, l, what), line, what)

    def when(self, f: SList, scope, constants, what: str):
        """A conditional effect (when C E) of PDDL: C a conjunction of literals, E effects."""
        if self.language != "pddl" or getattr(self, "conditional", None) is None:
            self.fail(f.line, f"{what}: unsupported: conditional effect (when ...) in HDDL "
                              "(methods name actions, and midca splits an action by its conditions)")
        if len(f) != 3:
            self.fail(f.line, f"{what}: expected (when CONDITION EFFECT), found {_show(f)}")
        condition, todo = [], [f[1]]
        while todo:
            c = todo.pop()
            if isinstance(c, SList) and c.head == "and":
                todo.extend(reversed(c[1:]))
            elif isinstance(c, SList) and c.head == "not" and len(c) == 2 and isinstance(c[1], SList) \
                    and c[1].head not in _NOT_ATOMS:
                condition.append(Effect(self.atom(c[1], self.d.predicates, scope, constants,
                                                  f"{what}: condition"), False))
            elif isinstance(c, SList) and c.head not in _NOT_ATOMS and c.head is not None:
                condition.append(Effect(self.atom(c, self.d.predicates, scope, constants,
                                                  f"{what}: condition"), True))
            else:
                self.fail(self.line_of(c, f.line), f"{what}: unsupported: a condition of (when ...) that "
                                                    f"is not a conjunction of literals, {_show(c)}")
        saved, self.conditional = self.conditional, None      # no (when ...) inside a (when ...)
        effects, cost = self.effects(f[2], scope, constants, what, f.line)
        self.conditional = saved
        if cost is not None:
            self.fail(f.line, f"{what}: unsupported: a cost inside (when ...)")
        return tuple(condition), tuple(effects)

    def effects(self, form, scope, constants, what: str, line: int):
        """The effect literals and the constant cost of an action's :effect."""
        effects: list[Effect] = []
        cost = None
        todo = [form]                     # a stack, its next item last
        while todo:
            f = todo.pop()
            if isinstance(f, str):
                self.fail(line, f"{what}: expected an effect in parentheses, found {f}")
            if not f:
                continue
            head = f.head
            if head == "and":
                todo.extend(reversed(f[1:]))
            elif head == "not":
                if len(f) != 2 or not isinstance(f[1], SList) or f[1].head in _NOT_ATOMS:
                    self.fail(f.line, f"{what}: effect (not ...) takes one atom, found {_show(f)}")
                effects.append(Effect(self.atom(f[1], self.d.predicates, scope, constants,
                                                f"{what}: effect"), False))
            elif head == "when":
                self.conditional.append(self.when(f, scope, constants, what))
            elif head == "forall":
                self.fail(f.line, f"{what}: unsupported: universal effect (forall ...) in an effect")
            elif head == "increase" and len(f) == 3 and isinstance(f[1], SList) \
                    and list(f[1]) == [TOTAL_COST]:
                value = _number(f[2])
                if value is None:
                    self.fail(f.line, f"{what}: unsupported: a cost that is not a constant, {_show(f)}")
                if cost is not None:
                    self.fail(f.line, f"{what}: the total cost is increased twice")
                cost = value
            elif head in ("increase", "decrease", "assign", "scale-up", "scale-down"):
                self.fail(f.line, f"{what}: unsupported: numeric effect ({head} ...)")
            elif head in _NOT_ATOMS or head is None:
                self.fail(f.line, f"{what}: unsupported or malformed effect {_show(f)}")
            else:
                effects.append(Effect(self.atom(f, self.d.predicates, scope, constants,
                                                f"{what}: effect"), True))
        return effects, cost


_PHASE = {":requirements": 0, ":types": 1, ":constants": 2, ":predicates": 3, ":functions": 3,
          ":task": 4, ":action": 5, ":method": 6}
_ONCE = (":requirements", ":types", ":constants", ":predicates", ":functions")
_NOT_ATOMS = ("and", "or", "not", "imply", "forall", "exists", "when", "=", "increase",
              "decrease", "assign", "scale-up", "scale-down")


def _number(text) -> int | float | None:
    if not isinstance(text, str):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return None


def task_network(reader: _Reader, keys: dict, task_of, line: int, what: str) -> list[Atom]:
    """The subtasks of a method or of a problem's :htn, in their one total order."""
    ordered = [k for k in (":ordered-subtasks", ":ordered-tasks") if k in keys]
    unordered = [k for k in (":subtasks", ":tasks") if k in keys]
    if len(ordered) + len(unordered) > 1:
        reader.fail(line, f"{what}: give one of :ordered-subtasks, :ordered-tasks, :subtasks, :tasks")
    if not ordered and not unordered:
        if ":ordering" in keys:
            reader.fail(line, f"{what}: an :ordering with no subtasks")
        return []
    key = (ordered or unordered)[0]
    entries = _subtask_entries(reader, keys[key], task_of, line, what)
    if ordered:
        if ":ordering" in keys and _ordering_pairs(reader, keys[":ordering"], line, what):
            reader.fail(line, f"{what}: {key} are already in order; an :ordering is not expected")
        return [task for _, task in entries]
    pairs = _ordering_pairs(reader, keys[":ordering"], line, what) if ":ordering" in keys else []
    return _total_order(reader, entries, pairs, line, what)


def _subtask_entries(reader: _Reader, form, task_of, line: int, what: str):
    """(id or None, task) of `(and (id (task ...)) (task ...) ...)`, a single one, or ()."""
    if isinstance(form, str):
        reader.fail(line, f"{what}: expected subtasks in parentheses, found {form}")
    if not form:
        return []
    items = list(form[1:]) if form.head == "and" else [form]
    entries, ids = [], set()
    for item in items:
        if isinstance(item, SList) and len(item) == 2 and isinstance(item[0], str) \
                and isinstance(item[1], SList):
            ident, task_form = item[0], item[1]
            if ident in ids:
                reader.fail(item.line, f"{what}: the subtask id {ident} is used twice")
            ids.add(ident)
            entries.append((ident, task_of(task_form, item.line)))
        else:
            entries.append((None, task_of(item, getattr(item, "line", line))))
    return entries


def _ordering_pairs(reader: _Reader, form, line: int, what: str) -> list[tuple[str, str, int]]:
    """(before, after, line) of `(and (< a b) ...)`, a single `(< a b)`, or ()."""
    if isinstance(form, str):
        reader.fail(line, f"{what}: expected ordering constraints, found {form}")
    if not form:
        return []
    items = list(form[1:]) if form.head == "and" else [form]
    pairs = []
    for c in items:
        if not (isinstance(c, SList) and len(c) == 3 and c.head in ("<", ">")
                and isinstance(c[1], str) and isinstance(c[2], str)):
            reader.fail(getattr(c, "line", line), f"{what}: expected an ordering constraint "
                                                  f"(< id1 id2), found {_show(c)}")
        a, b = (c[1], c[2]) if c.head == "<" else (c[2], c[1])
        pairs.append((a, b, c.line))
    return pairs


def _total_order(reader: _Reader, entries, pairs, line: int, what: str) -> list[Atom]:
    """The subtasks sorted by the ordering constraints, which must order every two of them."""
    index = {ident: i for i, (ident, _) in enumerate(entries) if ident is not None}
    after: list[set[int]] = [set() for _ in entries]
    before_count = [0] * len(entries)
    for a, b, at in pairs:
        for ident in (a, b):
            if ident not in index:
                reader.fail(at, f"{what}: the ordering names {ident}, which is no subtask id")
        i, j = index[a], index[b]
        if i == j:
            reader.fail(at, f"{what}: ({'<'} {a} {b}) orders a subtask before itself")
        if j not in after[i]:
            after[i].add(j)
            before_count[j] += 1
    name = lambda i: entries[i][0] or f"({entries[i][1].name} ...)"  # noqa: E731
    ready = [i for i, n in enumerate(before_count) if n == 0]
    order: list[int] = []
    while ready:
        if len(ready) > 1:
            first, second = sorted(ready)[:2]
            reader.fail(line, f"{what}: the subtasks {name(first)} and {name(second)} are not ordered: "
                              "midca's methods are totally ordered (add an ordering constraint "
                              f"(< {name(first)} {name(second)}), or use :ordered-subtasks)")
        i = ready.pop()
        order.append(i)
        for j in sorted(after[i]):
            before_count[j] -= 1
            if before_count[j] == 0:
                ready.append(j)
    if len(order) < len(entries):
        stuck = [name(i) for i in range(len(entries)) if i not in set(order)]
        reader.fail(line, f"{what}: the ordering constraints have a cycle (among {', '.join(stuck)})")
    return [entries[i][1] for i in order]


class _ProblemReader(_Reader):

    def __init__(self, file: str, domain: Domain, language: str, spellings):
        super().__init__(file, language)
        self.domain = domain
        self.p = Problem("", file, "", spellings=spellings)
        self.objects: dict[str, str] = {c.name: c.type for c in domain.constants}

    @property
    def types(self):
        return self.domain.parents

    def read(self, define: SList) -> Problem:
        p = self.p
        p.name, p.line = define[1][1], define.line
        sections = sorted(define[2:], key=lambda s: 0 if s.head in (":domain", ":objects") else 1)
        seen: dict[str, int] = {}
        for s in sections:
            if s.head not in PROBLEM_SECTIONS:
                self.fail(s.line, f"unknown section ({s.head} ...) in a problem")
            if s.head in seen:
                self.fail(s.line, f"a second ({s.head} ...) section (the first is at line {seen[s.head]})")
            seen[s.head] = s.line
            getattr(self, "section_" + s.head[1:])(s)
        return p

    def section_domain(self, s: SList) -> None:
        if len(s) != 2 or not isinstance(s[1], str):
            self.fail(s.line, "expected (:domain NAME)")
        self.p.domain_name = s[1]
        if s[1] != self.domain.name:
            self.fail(s.line, f"the problem is of the domain {s[1]}, not of {self.domain.name} "
                              f"({self.domain.file})")

    def section_requirements(self, s: SList) -> None:
        pass

    def section_objects(self, s: SList) -> None:
        objects = _typed_list(self.file, s[1:], s.line, "(:objects ...)", False)
        self.known_types(objects, s.line, "(:objects ...)")
        fresh = []
        for o in objects:
            known = self.objects.get(o.name)
            if known is not None and known != o.type:
                self.fail(s.line, f"(:objects ...): {o.name} is declared of type {known} and of "
                                  f"type {o.type}")
            if known is None:
                self.objects[o.name] = o.type
                fresh.append(o)
        self.p.objects = tuple(fresh)

    def section_init(self, s: SList) -> None:
        predicates, objects = self.domain.predicates, self.objects
        facts = []
        for f in s[1:]:
            if not isinstance(f, SList) or f.head is None:
                self.fail(self.line_of(f, s.line), f"(:init ...): expected a fact (name args...), "
                                                  f"found {_show(f)}")
            name = f.head
            declared = predicates.get(name)
            if declared is None:
                if name == "=" and len(f) == 3 and isinstance(f[1], SList) and list(f[1]) == [TOTAL_COST]:
                    continue                      # (= (total-cost) 0)
                if name == "=":
                    self.fail(f.line, f"(:init ...): unsupported: numeric fluents {_show(f)}")
                if name == "not":
                    self.fail(f.line, f"(:init ...): {_show(f)}: the initial state lists what holds "
                                      "(closed world)")
                if name == "at" and len(f) == 3 and _number(f[1]) is not None:
                    self.fail(f.line, "(:init ...): unsupported: timed initial literals (at T ...)")
                self.fail(f.line, f"(:init ...): unknown predicate {name} in {_show(f)}")
            args = f[1:]
            if len(args) != len(declared.params):
                self.fail(f.line, f"(:init ...): {name} takes {len(declared.params)} argument"
                                  f"{'s' * (len(declared.params) != 1)}, {_show(f)} has {len(args)}")
            for a in args:
                if a not in objects:
                    if isinstance(a, SList) or _is_var(a):
                        self.fail(f.line, f"(:init ...): {_show(f)} is not a ground atom")
                    self.fail(f.line, f"(:init ...): {a} in {_show(f)} is no declared object or constant")
            facts.append(Atom(name, tuple(args), f.line))
        self.p.init = tuple(facts)

    def section_htn(self, s: SList) -> None:
        if self.language == "pddl":
            self.fail(s.line, "(:htn ...) is HDDL, not PDDL: import it as hddl")
        what = "(:htn ...)"
        keys = _keywords(self.file, s, 1, (":parameters", ":ordered-subtasks", ":ordered-tasks",
                                           ":subtasks", ":tasks", ":ordering", ":constraints"), what)
        if ":constraints" in keys and keys[":constraints"] != []:
            self.fail(s.line, f"{what}: unsupported: constraints on the initial task network")
        # Parameters of the network (Woodworking's) are left open in its tasks, for the
        # planner to bind through the methods' type guards: so none may join two tasks.
        params = keys.get(":parameters") or []
        self.p.parameters = tuple(_typed_list(self.file, params, s.line, what, True))
        self.htn_scope = {t.name: t.type for t in self.p.parameters}
        self.p.tasks = tuple(task_network(self, keys, self.task, s.line, what))
        for name in self.htn_scope:
            holders = [t for t in self.p.tasks if name in t.args]
            if len(holders) > 1:
                self.fail(holders[1].line, f"{what}: unsupported: the parameter {name} is shared by "
                                           "two tasks of the initial task network")

    def task(self, form, line: int) -> Atom:
        if not isinstance(form, SList) or form.head is None:
            self.fail(self.line_of(form, line),
                      f"(:htn ...): expected a task (name args...), found {_show(form)}")
        name = form.head
        arity = self.domain.arity(name)
        if arity is None:
            self.fail(form.line, f"(:htn ...): unknown task {name} (neither a :task nor an :action "
                                 f"of {self.domain.name})")
        args = tuple(self.term(a, getattr(self, "htn_scope", {}), self.objects, form.line, "(:htn ...)")
                     for a in form[1:])
        if len(args) != arity:
            self.fail(form.line, f"(:htn ...): {name} takes {arity} argument{'s' * (arity != 1)}, "
                                 f"{_show(form)} has {len(args)}")
        return Atom(name, args, form.line)

    def section_goal(self, s: SList) -> None:
        if len(s) != 2:
            self.fail(s.line, "expected (:goal FORMULA)")
        goal = self.formula(s[1], self.domain.predicates, {}, self.objects, "(:goal ...)", s.line)
        literals: list[Effect] = []
        todo = [goal] if goal is not None else []      # a stack, its next item last
        while todo:
            g = todo.pop()
            if isinstance(g, And):
                todo.extend(reversed(g.args))
            elif isinstance(g, Atom):
                literals.append(Effect(g, True))
            elif isinstance(g, Not) and isinstance(g.arg, Atom):
                literals.append(Effect(g.arg, False))
            else:
                self.fail(g.line or s.line, "(:goal ...): unsupported: a goal that is not a conjunction "
                                            "of literals (atoms and (not atom))")
        self.p.goal = tuple(literals)

    def section_metric(self, s: SList) -> None:
        if not (len(s) == 3 and s[1] == "minimize" and isinstance(s[2], SList)
                and list(s[2]) == [TOTAL_COST]):
            self.fail(s.line, f"unsupported: the metric {_show(s)} (only (:metric minimize (total-cost)))")

    def section_constraints(self, s: SList) -> None:
        self.fail(s.line, "unsupported: state-trajectory constraints (:constraints ...)")

    def section_length(self, s: SList) -> None:
        pass

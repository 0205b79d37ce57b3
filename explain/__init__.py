"""Explanation by abduction: `explain(domain, state, expected, observed) -> [Explanation]`.

A domain's explanation patterns (its `*.lp` files) declare abducibles,
causal rules and the goals that counter what they explain; the generic
encoding `explain/abduce.lp` chooses the hypotheses.  The clingo program is
grounded once per set of objects (the type facts of the state) and reused:
each call only switches the externals `known/1` and `obs/1`.

Literals are texts in midca's syntax, `not(Atom)` for a negated atom; in ASP
that is `neg(Atom)`, `not` being a keyword there.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from importlib.resources import files
from pathlib import Path
from typing import Iterable, Sequence

import clingo
import clingo.ast

from midca.asp import Messages
from midca.domain import Domain
from midca.errors import KbError

ENCODING = files("midca.explain") / "abduce.lp"
MODEL_CAP = 200          # explanations enumerated beyond the optimal ones, at most


# --- literals ---------------------------------------------------------------------

@functools.lru_cache(maxsize=65536)
def to_symbol(text: str) -> clingo.Symbol:
    """midca's literal text as a clingo symbol: not(A) becomes neg(A)."""
    text = text.strip()
    negated = text.startswith("not(") and text.endswith(")")
    try:
        atom = clingo.parse_term(text[4:-1] if negated else text)
    except RuntimeError as e:
        raise KbError(f"bad literal {text}: not a ground atom ({e})") from None
    return clingo.Function("neg", [atom]) if negated else atom


@functools.lru_cache(maxsize=65536)
def to_text(symbol: clingo.Symbol) -> str:
    """A clingo literal as midca's text: neg(A) becomes not(A)."""
    if symbol.type == clingo.SymbolType.Function and symbol.name == "neg" and len(symbol.arguments) == 1:
        return f"not({symbol.arguments[0]})"
    return str(symbol)


# --- results ----------------------------------------------------------------------

@dataclass(frozen=True)
class Step:
    """One link of a derivation: `literal` holds by `rule` because each of `sources` does."""
    literal: str
    rule: str
    sources: tuple[str, ...]


@dataclass(frozen=True)
class Goal:
    """A goal an explanation calls for: achieving `goal` blocks `counters`."""
    goal: str
    priority: int
    counters: str


@dataclass(frozen=True)
class Explanation:
    hypotheses: tuple[tuple[str, int], ...]      # (literal, cost), sorted
    cost: int
    derivation: tuple[Step, ...]                 # every derived literal that matters
    observations: tuple[str, ...]
    known: frozenset = frozenset()               # literals used as they were known
    goals: tuple[Goal, ...] = ()

    @property
    def rank(self) -> tuple:
        return (self.cost, len(self.hypotheses), self.hypotheses)

    def step_for(self, literal: str) -> Step | None:
        return next((s for s in self.derivation if s.literal == literal), None)

    def tree(self, literal: str, depth: int = 0, seen: frozenset = frozenset()) -> list[str]:
        """The derivation of `literal`, as indented lines."""
        pad = "  " * depth
        cost = dict(self.hypotheses)
        if literal in cost:
            return [f"{pad}{literal}   hypothesis, cost {cost[literal]}"]
        step = self.step_for(literal)
        if step is None or literal in seen:
            return [f"{pad}{literal}   known"]
        lines = [f"{pad}{literal}   by {step.rule}"]
        for source in step.sources:
            lines += self.tree(source, depth + 1, seen | {literal})
        return lines

    def as_dict(self) -> dict:
        return {"hypotheses": [h for h, _ in self.hypotheses], "cost": self.cost,
                "derivation": [{"literal": s.literal, "rule": s.rule, "from": list(s.sources)}
                               for s in self.derivation],
                "goals": [{"goal": g.goal, "priority": g.priority, "counters": g.counters}
                          for g in self.goals]}


class Explanations(list):
    """Explanations, best first; `unexplained` lists observations none could account for."""

    def __init__(self, items=(), unexplained=(), symptoms=None):
        super().__init__(items)
        self.unexplained = list(unexplained)
        self.symptoms = dict(symptoms or {})

    def as_dict(self) -> dict:
        return {"explanations": [e.as_dict() for e in self],
                "unexplained": self.unexplained, "symptoms": self.symptoms}


# --- the engine -------------------------------------------------------------------

@dataclass
class _Grounded:
    """A clingo program grounded for one domain and one set of objects."""
    control: clingo.Control
    universe: frozenset                         # literals the patterns speak of (symbols)
    causes: dict = field(default_factory=dict)   # rule -> effect
    antecedents: dict = field(default_factory=dict)  # rule -> [literal]
    costs: dict = field(default_factory=dict)    # hypothesis -> cost
    counters: dict = field(default_factory=dict)  # literal text -> [(goal text, priority)]
    symptoms: dict = field(default_factory=dict)  # literal -> name
    assigned: dict = field(default_factory=dict)  # external -> its value now


_CACHE: dict[tuple, _Grounded] = {}


def pattern_files(domain: Domain):
    return sorted(domain.folder.glob("explain*.lp"))


def _ground(domain: Domain, statics: frozenset) -> _Grounded:
    key = (domain.module, statics)
    if key in _CACHE:
        return _CACHE[key]
    log = Messages()
    ctl = clingo.Control(["--warn=none"], logger=log)
    try:
        ctl.load(str(ENCODING))
        for f in pattern_files(domain):
            ctl.load(str(f))
        ctl.add("base", [], "".join(f"{s}." for s in statics))
        ctl.ground([("base", [])])
    except RuntimeError:
        raise KbError(log.findings or f"clingo could not load the patterns of {domain.name}")
    g = _Grounded(ctl, frozenset(a.symbol.arguments[0] for a in ctl.symbolic_atoms.by_signature("known", 1)))
    for a in ctl.symbolic_atoms.by_signature("cause", 2):
        g.causes[a.symbol.arguments[0]] = a.symbol.arguments[1]
    for a in ctl.symbolic_atoms.by_signature("if", 2):
        g.antecedents.setdefault(a.symbol.arguments[0], []).append(a.symbol.arguments[1])
    for sources in g.antecedents.values():
        sources.sort(key=str)                    # a stable order to show them in
    for a in ctl.symbolic_atoms.by_signature("abducible", 2):
        g.costs[a.symbol.arguments[0]] = a.symbol.arguments[1].number
    for a in ctl.symbolic_atoms.by_signature("counter", 3):
        goal, literal, priority = a.symbol.arguments
        g.counters.setdefault(to_text(literal), []).append((to_text(goal), priority.number))
    for a in ctl.symbolic_atoms.by_signature("symptom", 2):
        g.symptoms[a.symbol.arguments[1]] = a.symbol.arguments[0].name
    _CACHE[key] = g
    return g


def forget(domain: Domain) -> None:
    """Drop the programs grounded for a domain (after its files changed)."""
    for key in [k for k in _CACHE if k[0] == domain.module]:
        del _CACHE[key]


def patterns(domain: Domain, kinds: Sequence[str]) -> list[tuple[str, str]]:
    """(file:line, rule text) for each rule of the pattern files whose head is one of `kinds`."""
    rows: list[tuple[str, str]] = []

    def visit(stm):
        if stm.ast_type != clingo.ast.ASTType.Rule:
            return
        atom = getattr(stm.head, "atom", None)
        symbol = getattr(atom, "symbol", None)
        if getattr(symbol, "name", None) in kinds:
            where = f"{Path(stm.location.begin.filename).name}:{stm.location.begin.line}"
            rows.append((where, str(stm).rstrip(".")))

    clingo.ast.parse_files([str(f) for f in pattern_files(domain)], visit)
    return rows


@functools.lru_cache(maxsize=65536)
def _indicator(text: str) -> str:
    """name/arity of an atom's text."""
    symbol = to_symbol(text)
    return f"{symbol.name}/{len(symbol.arguments)}" if symbol.type == clingo.SymbolType.Function else ""


_TYPES: dict[str, frozenset] = {}


def _types(domain: Domain) -> frozenset:
    """The domain's type indicators (block/1, ...): their atoms are the objects, grounded in."""
    if domain.module not in _TYPES:
        _TYPES[domain.module] = frozenset(domain.describe()["types"])
    return _TYPES[domain.module]


def explain(domain: Domain, state: Iterable[str], expected: Iterable[str] = (),
            observed: Iterable[str] = (), history: Sequence[tuple] = (), limit: int = 5) -> Explanations:
    """Ranked explanations of the observed literals (and those of `history`, a sequence of
    earlier (expected, observed) pairs), lowest cost first, then fewest hypotheses.

    `state` is what the agent believed before it observed; an observation overrides it."""
    types = _types(domain)
    statics, known = set(), set()
    for text in state:
        (statics if _indicator(text) in types else known).add(to_symbol(text))
    expected = [to_symbol(t) for t in expected] + [to_symbol(t) for e, _ in history for t in e]
    observations = [to_symbol(t) for _, o in history for t in o] + [to_symbol(t) for t in observed]
    observations = list(dict.fromkeys(observations))
    # What is observed replaces what the state said before: a block seen not clear is not clear.
    known -= {o.arguments[0] for o in observations if o.name == "neg"}
    g = _ground(domain, frozenset(statics))
    symptoms = {to_text(o): _symptom(g, o, expected) for o in observations}
    outside = [o for o in observations if o not in g.universe]
    if outside:                      # nothing in the patterns can cause these
        return Explanations([], [to_text(o) for o in outside], symptoms)
    models = _solve(g, known | set(observations), set(observations), limit)
    if not models:
        return Explanations([], _unexplainable(g, known, observations), symptoms)
    by_hyps = {frozenset(s.arguments[0] for s in m if s.name == "hyp"): m for m in models}
    minimal = [h for h in by_hyps if not any(other < h for other in by_hyps)]  # supersets add nothing

    def rank(h):
        return (sum(g.costs[x] for x in h), len(h), sorted(map(to_text, h)))

    best = sorted(minimal, key=rank)[:limit]
    return Explanations([_explanation(g, by_hyps[h], observations, known) for h in best], [], symptoms)


def _symptom(g: _Grounded, o: clingo.Symbol, expected: list) -> str:
    if o in g.symptoms:
        return g.symptoms[o]
    complement = o.arguments[0] if o.name == "neg" else clingo.Function("neg", [o])
    return "contradiction" if complement in expected else "surprise"


def _assign(g: _Grounded, known: set, observed: set) -> None:
    """Set the externals, touching only those whose value changes since the last call."""
    wanted = {("known", lit): lit in known for lit in g.universe}
    wanted.update({("obs", lit): lit in observed for lit in g.universe})
    for (name, lit), value in wanted.items():
        if g.assigned.get((name, lit)) is not value:
            g.control.assign_external(clingo.Function(name, [lit]), value)
            g.assigned[(name, lit)] = value


def _solve(g: _Grounded, known: set, observed: set, limit: int) -> list[list[clingo.Symbol]]:
    """The optimal models, and when fewer than `limit`, others up to MODEL_CAP."""
    _assign(g, known, observed)
    models: list[list[clingo.Symbol]] = []
    conf = g.control.configuration.solve
    conf.opt_mode, conf.models = "optN", "0"
    with g.control.solve(yield_=True) as handle:
        for m in handle:
            if m.optimality_proven:
                models.append(m.symbols(shown=True))
    if len(models) < limit:
        conf.opt_mode, conf.models = "ignore", str(MODEL_CAP)
        with g.control.solve(yield_=True) as handle:
            models += [m.symbols(shown=True) for m in handle]
    return models


def _unexplainable(g: _Grounded, known: set, observations: list) -> list[str]:
    """The observations that cannot be explained even on their own."""
    alone = [o for o in observations if not _solve(g, known | {o}, {o}, 1)]
    return [to_text(o) for o in (alone or observations)]


def _explanation(g: _Grounded, model: list[clingo.Symbol], observations, known) -> Explanation:
    hyps = {s.arguments[0] for s in model if s.name == "hyp"}
    fired = {s.arguments[0] for s in model if s.name == "fires"}
    relevant = {s.arguments[0] for s in model if s.name == "relevant"}
    steps, used_known = [], set()
    for literal in sorted(relevant, key=str):
        if literal in hyps:
            continue
        rules = sorted((r for r in fired if g.causes.get(r) == literal), key=str)
        if rules:
            r = rules[0]
            sources = g.antecedents.get(r, [])
            steps.append(Step(to_text(literal), str(r), tuple(to_text(a) for a in sources)))
        elif literal in known:
            used_known.add(to_text(literal))
    e = Explanation(tuple(sorted((to_text(h), g.costs[h]) for h in hyps)),
                    sum(g.costs[h] for h in hyps), tuple(steps),
                    tuple(to_text(o) for o in observations), frozenset(used_known))
    return replace(e, goals=_goals(g, e))


def _goals(g: _Grounded, e: Explanation) -> tuple[Goal, ...]:
    """For each observation, the goal that counters the deepest literal of its derivation
    that some goal counters."""
    counters = g.counters
    goals: dict[str, Goal] = {}
    for o in e.observations:
        best, best_depth = None, -1
        stack = [(o, 0, frozenset())]
        while stack:
            literal, depth, seen = stack.pop()
            if literal in counters and depth > best_depth:
                best, best_depth = literal, depth
            step = e.step_for(literal)
            if step and literal not in seen:
                stack += [(s, depth + 1, seen | {literal}) for s in step.sources]
        if best is not None:
            for goal, priority in counters[best]:
                goals.setdefault(goal, Goal(goal, priority, best))
    return tuple(sorted(goals.values(), key=lambda x: (-x.priority, x.goal)))

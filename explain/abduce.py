"""The explainer: abduction in clingo over a history of episodes (explain/abduce.lp).

An `Episode` is one cycle in which the agent saw something other than it
expected: the state it expected (`before`), and the literals it saw against
that expectation.  `explain(domain, history)` returns the explanations of
the whole history, best first: hidden causes and events at their cycles that
account for every observation at its time, and contradict none.  What no
explanation can account for is named in `Explanations.unexplained`; the rest
is still explained.

The events are the domain's own (event/4): their preconditions and effects
come from its operators' file, so the patterns (`explain*.lp`) only say what
may be assumed at what cost, which hidden causes there are, and which goals
counter what.  The program is grounded once per domain, set of static facts
and number of episode slots, and reused: a question only switches externals.

An explainer's limits, wall time (`max_seconds`) and memory (`max_memory_gb`), hold
for every question: the domain's rules, run in Prolog to ground its events, under an
alarm; clingo's solving cancelled at the deadline; its memory under the process's
address-space limit (midca/limits.py).  clingo's grounding cannot be interrupted, and a
pattern can make it endless (`p(X+1) :- p(X).`): the patterns are read once for rules
that make new terms from their own head's predicate (through arithmetic or a function
symbol), and only where there is one, each program is first ground in a process of its
own, which is stopped at the deadline (an error at the rule's file and line).  Programs
without such a rule, every shipped domain's, pay nothing for it.
"""
from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field, replace
from importlib.resources import files
from typing import Iterable, Sequence

import clingo

from midca import limits as guard
from midca.errors import Finding, KbError

ENCODING = files("midca.explain") / "abduce.lp"


# --- literals as clingo symbols ------------------------------------------------------

@functools.lru_cache(maxsize=65536)
def to_symbol(text: str) -> clingo.Symbol:
    """midca's literal text as a clingo symbol: not(A) becomes neg(A)."""
    from midca.logic.literals import Literal
    literal = Literal(text)
    try:
        atom = clingo.parse_term(literal.atom)
    except RuntimeError as e:
        raise KbError(f"bad literal {text}: not a ground atom ({e})") from None
    return atom if literal.positive else clingo.Function("neg", [atom])


@functools.lru_cache(maxsize=65536)
def _str(symbol: clingo.Symbol) -> str:
    """str(symbol), remembered: each call would ask the library again."""
    return str(symbol)


@functools.lru_cache(maxsize=65536)
def to_text(symbol: clingo.Symbol) -> str:
    """A clingo literal as midca's text: neg(A) becomes not(A)."""
    if symbol.type == clingo.SymbolType.Function and symbol.name == "neg" and len(symbol.arguments) == 1:
        return f"not({symbol.arguments[0]})"
    return str(symbol)


# --- questions and answers -------------------------------------------------------------

@dataclass(frozen=True)
class Episode:
    """One cycle's surprise: the state the agent expected, and what it saw against it."""
    cycle: int
    before: frozenset                    # atoms expected to hold before the cycle's events
    observed: tuple[str, ...]            # literals seen against expectation
    expected: tuple[str, ...] = ()       # literals expected in their place (for the symptoms)

    @classmethod
    def of(cls, state: Iterable[str], expected: Iterable[str] = (), observed: Iterable[str] = (),
           cycle: int = 0) -> "Episode":
        return cls(cycle, frozenset(state), tuple(observed), tuple(expected))

    def without(self, literals: Iterable[str]) -> "Episode":
        """The episode with some of its observations set aside."""
        drop = set(literals)
        return replace(self, observed=tuple(o for o in self.observed if o not in drop))


@dataclass(frozen=True)
class Step:
    """One link of a derivation: at `cycle`, `literal` holds by `by` (a rule or an event),
    because each of `sources` does."""
    cycle: int
    literal: str
    by: str
    kind: str                            # rule or event
    sources: tuple[str, ...]


@dataclass(frozen=True)
class Goal:
    """A goal an explanation calls for: achieving `goal` blocks `counters`."""
    goal: str
    priority: int
    counters: str


@dataclass(frozen=True)
class Explanation:
    hypotheses: tuple[tuple[str, int], ...]          # hidden causes (literal, cost), sorted
    events: tuple[tuple[int, str, int], ...]         # (cycle, event, cost), in time order
    cost: int
    derivation: tuple[Step, ...]
    observations: tuple[tuple[int, str], ...]        # the observations explained, (cycle, literal)
    known: frozenset = frozenset()                   # (cycle, literal) used as they were known
    goals: tuple[Goal, ...] = ()

    def assumptions(self, cycles: bool = True) -> list[str]:
        """Everything assumed, as text: hidden causes, then events (`event@cycle`)."""
        return [h for h, _ in self.hypotheses] + [f"{e}@{c}" if cycles else e for c, e, _ in self.events]

    def step_for(self, literal: str, cycle: int | None = None) -> Step | None:
        return next((s for s in self.derivation if s.literal == literal
                     and (cycle is None or s.cycle == cycle)), None)

    def events_at(self, cycle: int) -> list[str]:
        return [e for c, e, _ in self.events if c == cycle]

    def tree(self, literal: str, cycle: int | None = None, depth: int = 0,
             seen: frozenset = frozenset()) -> list[str]:
        """The derivation of `literal` (at `cycle`, by default its latest), as indented lines."""
        pad = "  " * depth
        costs = dict(self.hypotheses)
        if literal in costs:
            return [f"{pad}{literal}   hypothesis, cost {costs[literal]}"]
        step = self.step_for(literal, cycle) if cycle is not None else next(
            (s for s in reversed(self.derivation) if s.literal == literal), None)
        if step is None or (literal, step.cycle) in seen:
            return [f"{pad}{literal}   known"]
        if step.kind == "event":
            cost = next(c for cy, e, c in self.events if cy == step.cycle and e == step.by)
            lines = [f"{pad}{literal}   by the event {step.by}, cost {cost}"]
        else:
            lines = [f"{pad}{literal}   by {step.by}"]
        for source in step.sources:
            lines += self.tree(source, step.cycle, depth + 1, seen | {(literal, step.cycle)})
        return lines

    def as_dict(self) -> dict:
        return {"hypotheses": [h for h, _ in self.hypotheses],
                "events": [{"cycle": c, "event": e, "cost": k} for c, e, k in self.events],
                "cost": self.cost,
                "derivation": [{"cycle": s.cycle, "literal": s.literal, "by": s.by, "kind": s.kind,
                                "from": list(s.sources)} for s in self.derivation],
                "goals": [{"goal": g.goal, "priority": g.priority, "counters": g.counters}
                          for g in self.goals]}


class Explanations(list):
    """Explanations, best first.  `unexplained` lists the (cycle, literal) observations that no
    explanation accounts for (the others are explained without them); `symptoms` names what
    each observation is (a contradiction of what was expected, a surprise, or a named symptom)."""

    def __init__(self, items=(), unexplained=(), symptoms=None):
        super().__init__(items)
        self.unexplained = list(unexplained)
        self.symptoms = dict(symptoms or {})

    @property
    def complete(self) -> bool:
        """Everything observed is explained."""
        return bool(self) and not self.unexplained

    def as_dict(self) -> dict:
        return {"explanations": [e.as_dict() for e in self],
                "unexplained": [{"cycle": c, "literal": o} for c, o in self.unexplained],
                "symptoms": [{"cycle": c, "literal": o, "symptom": s}
                             for (c, o), s in self.symptoms.items()]}


# --- the grounded program ----------------------------------------------------------------

@dataclass
class _Program:
    """abduce.lp with a domain's patterns and events, grounded for one set of statics."""
    control: clingo.Control
    slots: int
    universe: frozenset                          # atoms that before/2 speaks of
    literals: frozenset                          # literals that obs/2 speaks of
    costs: dict = field(default_factory=dict)    # abducible -> cost
    events: frozenset = frozenset()              # event instances
    causes: dict = field(default_factory=dict)   # rule -> effect
    antecedents: dict = field(default_factory=dict)   # rule -> [literal]
    requires: dict = field(default_factory=dict)      # assumption -> [literal]
    adds: dict = field(default_factory=dict)     # event -> [atom]
    dels: dict = field(default_factory=dict)     # event -> [atom]
    counters: dict = field(default_factory=dict)  # literal text -> [(goal text, priority)]
    symptoms: dict = field(default_factory=dict)  # literal -> name
    true: frozenset = frozenset()                # the externals now true
    named: dict = field(default_factory=dict)    # text -> symbol, of the atoms in universe
    blockers: int = 0                            # blocker(j) parts grounded so far
    parts: dict = field(default_factory=dict)    # shown symbol -> (name, arguments), see _parsed
    literal: dict = field(default_factory=dict)  # external symbol -> its program literal

    def assign(self, symbol: clingo.Symbol, value: bool) -> None:
        """Set an external, found by its program literal (looked up once: by symbol, each
        assignment would look it up again)."""
        lit = self.literal.get(symbol)
        if lit is None:
            atom = self.control.symbolic_atoms[symbol]
            lit = self.literal[symbol] = atom.literal if atom is not None and atom.is_external else 0
        if lit:
            self.control.assign_external(lit, value)


def _cost(hypothesis, cost) -> int:
    if cost.type != clingo.SymbolType.Number:
        raise KbError(f"abducible({hypothesis}, {cost}): the cost of an abducible is an integer")
    return cost.number


def _collect(ctl: clingo.Control, name: str, arity: int):
    return [a.symbol.arguments for a in ctl.symbolic_atoms.by_signature(name, arity)]


def _build(domain, statics: frozenset, slots: int, events: Iterable[dict],
           world: Iterable[clingo.Symbol] = (), growing: Sequence[Finding] = (),
           deadline: float = float("inf"), limits: tuple[float, float | None] = (60.0, None)) -> _Program:
    from midca.logic.asp_check import Messages
    log = Messages()
    ctl = clingo.Control(["--warn=none"], logger=log)
    facts = [f"{s}." for s in statics] + [f"slot(0..{slots - 1})."] + [f"world({a})." for a in world]
    for e in events:
        name = to_symbol(e["name"])
        facts.append(f"event({name}).")
        for key in ("pre", "pre_not", "add", "del"):
            facts += [f"{key}({name},{to_symbol(f)})." for f in e[key]]
    text = "\n".join(facts)
    if growing:                          # may never end: first in a process that can be stopped
        seconds, memory = limits
        why = guard.probe_grounding([ENCODING, *pattern_files(domain)], text,
                                    seconds=deadline - time.monotonic(), memory_gb=memory, shown=seconds)
        if why:
            raise KbError([Finding(f.file, f.line, f"limit reached: {why}, grounding the explanation "
                                                   f"patterns of {domain.name}: {f.message}")
                           for f in growing])
    try:
        ctl.load(str(ENCODING))
        for f in pattern_files(domain):
            ctl.load(str(f))
        ctl.add("base", [], text)
        with guard.doing(f"while grounding the explanation patterns of {domain.name} in clingo"):
            ctl.ground([("base", [])])
    except RuntimeError as e:
        if guard.out_of_memory(e):
            raise
        raise KbError(log.findings or f"clingo could not load the patterns of {domain.name}") from None
    p = _Program(ctl, slots,
                 frozenset(a[0] for a in _collect(ctl, "fluent", 1)),
                 frozenset(a[0] for a in _collect(ctl, "literal", 1)))
    p.events = frozenset(a[0] for a in _collect(ctl, "event", 1))
    p.costs = {h: _cost(h, c) for h, c in _collect(ctl, "abducible", 2)}
    p.causes = {r: e for r, e in _collect(ctl, "cause", 2)}
    for r, a in _collect(ctl, "if", 2):
        p.antecedents.setdefault(r, []).append(a)
    for h, lit in _collect(ctl, "requires", 2):
        p.requires.setdefault(h, []).append(lit)
    for e, f in _collect(ctl, "add", 2):
        p.adds.setdefault(e, []).append(f)
    for e, f in _collect(ctl, "del", 2):
        p.dels.setdefault(e, []).append(f)
    for sources in (*p.antecedents.values(), *p.requires.values()):
        sources.sort(key=str)                    # a stable order to show them in
    for goal, literal, priority in _collect(ctl, "counter", 3):
        p.counters.setdefault(to_text(literal), []).append((to_text(goal), priority.number))
    p.symptoms = {lit: name.name for name, lit in _collect(ctl, "symptom", 2)}
    p.named = {to_text(a): a for a in p.universe}
    return p


def pattern_files(domain) -> list:
    return sorted(domain.folder.glob("explain*.lp"))


_SHARED: dict[str, dict] = {"programs": {}, "statics": {}}   # see Explainer._kept


class Explainer:
    """The explainer of one domain.  A history is explained by the domain's patterns over
    the events that could bring about what was seen, at each episode, from the state it
    was seen in (and what those events require, or a rule needs, in turn): what is grounded
    is bound by what was seen, not by the size of the world.  Programs are kept by their
    events and static facts, so a history asked again only switches externals; of a domain
    that remembers its answers (Domain.remember), they are kept for the process, shared by
    every explainer of a domain with the same files (an experiment's runs), and the events
    are remembered with its answers."""

    KEPT = 256                        # programs, event sets and statics kept, each

    def __init__(self, domain, slots: int = 10, max_seconds: float = 60.0,
                 max_memory_gb: float | None = 4.0):
        """`max_seconds` and `max_memory_gb` (None: no limit) bound each question: beyond
        them `explain` raises `midca.limits.LimitReached` (or a `KbError` at a pattern whose
        grounding did not end)."""
        guard.check_seconds("max_seconds", max_seconds)
        if max_memory_gb is not None:
            guard.check_gigabytes("max_memory_gb", max_memory_gb, least=0.1)
        self.domain, self.slots = domain, max(1, slots)
        self.max_seconds, self.max_memory_gb = float(max_seconds), max_memory_gb
        self._own: dict[str, dict] = {kind: {} for kind in (*_SHARED, "events")}
        self._changing: frozenset | None = None
        self._seen_all: frozenset | None = None
        self._growing: list[Finding] | None = None
        self._deadline = float("inf")
        self._seconds = self.max_seconds

    def _kept(self, kind: str) -> tuple[dict, tuple]:
        """Where programs or statics (`kind`) are kept, and the prefix of their keys there:
        the process's, under the domain's files and slots, when the domain remembers its
        answers; else this explainer's own.  (Neither depends on the domain's parameters:
        statics are a state's, a program is its key's facts grounded with the patterns.)"""
        if not self.domain.remember:
            return self._own[kind], ()
        return _SHARED[kind], (self.domain.fingerprint, self.slots)

    def programs(self) -> list[_Program]:
        """The grounded programs kept for this explainer's questions, oldest first."""
        kept, prefix = self._kept("programs")
        return [p for key, p in kept.items() if key[:len(prefix)] == prefix]

    def growing(self) -> list[Finding]:
        """The patterns' rules whose grounding may never end (`midca.limits.growing_rules`,
        over abduce.lp and the patterns together), read once."""
        if self._growing is None:
            self._growing = guard.growing_rules([ENCODING, *pattern_files(self.domain)])
        return self._growing

    def _prolog(self, answer):
        """answer(), a call into the domain's rules, under an alarm at the question's deadline."""
        from midca.logic import prolog
        try:
            with guard.prolog_time_limit(self._deadline - time.monotonic(), self._seconds, self.domain.module):
                return answer()
        except (prolog.QueryError, guard.LimitReached) as e:
            why = guard.limit_message(e)
            if why is None:
                raise
            raise guard.LimitReached(f"limit reached: {why}, while grounding the events of "
                                     f"{self.domain.name}") from None

    def seen_all(self) -> frozenset:
        """Name/arity of the predicates the agent sees all of: those events read or change."""
        if self._seen_all is None:
            self._seen_all = frozenset(self._prolog(self.domain.event_predicates))
        return self._seen_all

    def changing(self) -> frozenset:
        """Name/arity of the predicates some operator or event changes."""
        if self._changing is None:
            self._changing = frozenset(self._prolog(self.domain.changing_predicates))
        return self._changing

    def statics(self, state: frozenset) -> frozenset:
        """The static facts of a state (types, static relations), as clingo symbols."""
        kept, prefix = self._kept("statics")
        key = (*prefix, state)
        found = kept.get(key)
        if found is None:
            changing = self.changing()
            found = frozenset(to_symbol(a) for a in state if _indicator(a) not in changing)
            _keep(kept, key, found, self.KEPT)
        return found

    def events(self, before: frozenset, literals: frozenset) -> tuple:
        """The event instances that could bring about one of `literals` from `before` (the
        domain's rules decide: remembered as its answers are, Domain.recall)."""
        def answer():
            return tuple(self._prolog(lambda: self.domain.events_for(before, sorted(literals))))
        if self.domain.remember:
            return self.domain.recall(("events", before, literals), answer)
        kept = self._own["events"]
        found = kept.get((before, literals))
        if found is None:
            found = answer()
            _keep(kept, (before, literals), found, self.KEPT)
        return found

    def program(self, history: Sequence[Episode]) -> _Program:
        """The program for a history: its episodes' events, grown until it has every event
        that could bring about a literal an assumption requires or a rule needs."""
        seen_all = self.seen_all()
        statics = self.statics(history[-1].before)
        wanted = [frozenset(e.observed) for e in history]
        while True:
            events = [self.events(e.before, w) for e, w in zip(history, wanted)]
            chosen = {e["name"]: e for found in events for e in found}
            world = frozenset(a for w in wanted for a in map(_atom_of, w)
                              if _indicator(str(a)) in seen_all)
            kept, prefix = self._kept("programs")
            key = (*prefix, statics, frozenset(chosen), world)
            p = kept.get(key)
            if p is None:
                try:                     # what grows memory: grounding (a question only solves)
                    with guard.memory_limit(self.max_memory_gb):
                        p = _build(self.domain, statics, self.slots, chosen.values(), world,
                                   self.growing(), self._deadline, (self._seconds, self.max_memory_gb))
                except Exception as e:   # noqa: BLE001 -- only an allocation that failed is ours
                    if not guard.out_of_memory(e):
                        raise
                    raise guard.LimitReached(f"limit reached: memory ({guard.gb_text(self.max_memory_gb)}), "
                                             f"grounding the explanation patterns of {self.domain.name}") from None
                _keep(kept, key, p, self.KEPT)
            grown = [w | _needed(p, found, w) for found, w in zip(events, wanted)]
            if grown == wanted:
                return p
            wanted = grown

    def explain(self, history: Sequence[Episode], limit: int = 5,
                max_seconds: float | None = None) -> Explanations:
        """Ranked explanations of every observation of `history` (oldest episode first), within
        the explainer's limits (`max_seconds` here for this question)."""
        history = [e for e in history if e.observed][-self.slots:]
        if not history:
            return Explanations()
        seconds = self.max_seconds if max_seconds is None else guard.check_seconds("max_seconds", max_seconds)
        # the figure to name is this limit; what is left of one around it may end it sooner
        self._seconds, self._deadline = seconds, time.monotonic() + min(seconds, guard.time_left(seconds))
        try:
            return self._explain(history, limit)
        finally:
            self._deadline = float("inf")

    def _explain(self, history: list[Episode], limit: int) -> Explanations:
        p = self.program(history)
        observations = [(t, to_symbol(o)) for t, e in enumerate(history) for o in dict.fromkeys(e.observed)]
        cycle = [e.cycle for e in history]
        symptoms = {(cycle[t], to_text(o)): _symptom(p, o, history[t]) for t, o in observations}
        outside = [(t, o) for t, o in observations if o not in p.literals]
        inside = [(t, o) for t, o in observations if o in p.literals]
        if not inside:                       # nothing in the patterns or events can cause these
            return Explanations([], [(cycle[t], to_text(o)) for t, o in outside], symptoms)
        _assign(p, history, inside)
        best_unexplained, best = _solve(p, inside, limit, self._deadline, self._seconds)
        unexplained = sorted(set(outside) | best_unexplained, key=lambda x: (x[0], _str(x[1])))
        explained = [x for x in inside if x not in best_unexplained]
        if not explained:
            return Explanations([], [(cycle[t], to_text(o)) for t, o in unexplained], symptoms)
        return Explanations([_explanation(p, symbols, explained, history) for symbols in best],
                            [(cycle[t], to_text(o)) for t, o in unexplained], symptoms)


def _keep(memo: dict, key, value, most: int) -> None:
    """memo[key] = value, forgetting all when `most` are kept (deterministic, and cheap)."""
    if len(memo) >= most:
        memo.clear()
    memo[key] = value


def _atom_of(literal: str) -> clingo.Symbol:
    symbol = to_symbol(literal)
    return symbol.arguments[0] if symbol.name == "neg" and len(symbol.arguments) == 1 else symbol


def _needed(p: _Program, events: Sequence[dict], wanted: frozenset) -> frozenset:
    """The literals (texts) that make events or rules of `p` serve `wanted`: what the events
    require, and the antecedents of the rules that bring about a wanted literal, in turn."""
    found = {to_text(lit) for e in events for lit in p.requires.get(to_symbol(e["name"]), ())}
    todo = set(wanted) | found
    while todo:
        literal = to_symbol(todo.pop())
        for rule, effect in p.causes.items():
            if effect == literal:
                for a in map(to_text, p.antecedents.get(rule, ())):
                    if a not in found and a not in wanted:
                        found.add(a)
                        todo.add(a)
    return frozenset(found)


@functools.lru_cache(maxsize=65536)
def _indicator(text: str) -> str:
    """name/arity of an atom's text."""
    symbol = to_symbol(text)
    return f"{symbol.name}/{len(symbol.arguments)}" if symbol.type == clingo.SymbolType.Function else ""


def _symptom(p: _Program, o: clingo.Symbol, episode: Episode) -> str:
    if o in p.symptoms:
        return p.symptoms[o]
    complement = o.arguments[0] if o.name == "neg" else clingo.Function("neg", [o])
    expected = {to_symbol(x) for x in episode.expected}
    return "contradiction" if complement in expected else "surprise"


def _assign(p: _Program, history: Sequence[Episode], inside: list) -> None:
    """Make exactly this question's externals true, flipping only those that change."""
    true = {_at("used", None, t) for t in range(len(history))}
    for t, e in enumerate(history):
        true.update(_at("before", a, t) for text, a in p.named.items() if text in e.before)
    true.update(_at("obs", o, t) for t, o in inside)
    true = frozenset(true)
    for symbol in p.true - true:
        p.assign(symbol, False)
    for symbol in true - p.true:
        p.assign(symbol, True)
    p.true = true


def _solve(p: _Program, observations: list, limit: int, deadline: float = float("inf"),
           seconds: float = 0.0) -> tuple[set, list]:
    """(the observations left unexplained, the shown symbols of the `limit` best explanations):
    the optimal models, then the optimal ones among the models that contain none of the
    explanations found (a model that does is the same or a worse one), and so on; each
    round's ties in the order of their assumptions' names.  The later rounds explain the
    same observations as the first."""
    def unexplained(model):
        return {(t, o) for o, t in model["unexplained"]}

    conf = p.control.configuration.solve
    found: list[list] = []
    left: set | None = None
    fixed: list = []                     # after the first round: the same observations explained
    blocking: list = []                  # the blockers' externals set true for this question
    try:
        while len(found) < limit:
            conf.opt_mode, conf.models = "optN", "0"      # anew: no bound from the last round
            batch: dict = {}
            # interrupted from the clock's thread at the deadline (an asynchronous solve costs
            # a thread a call, as much as the rest of the question)
            with guard.call_at(deadline, p.control.interrupt), \
                    p.control.solve(yield_=True, assumptions=fixed) as handle:
                for m in handle:
                    if m.optimality_proven:
                        model = _parsed(p, m.symbols(shown=True))
                        batch.setdefault(_assumed(model), model)
                interrupted = handle.get().interrupted
            if interrupted or time.monotonic() > deadline:
                raise guard.LimitReached(f"limit reached: wall time ({seconds:g} s), while looking "
                                         "for the best explanations")
            if not batch:
                break
            if left is None:
                left = unexplained(next(iter(batch.values())))
                fixed = [(clingo.Function("unexplained", [o, clingo.Number(t)]), (t, o) in left)
                         for t, o in observations]
            for key in sorted(batch, key=lambda k: (sorted(map(to_text, k[0])),
                                                    sorted((t, to_text(e)) for t, e in k[1]))):
                found.append(batch[key])
                if len(found) < limit:
                    blocking += _block(p, len(found), key)
    finally:
        for symbol in blocking:
            p.assign(symbol, False)
    return (set(observations) if left is None else left), found[:limit]


def _parsed(p: _Program, symbols) -> dict[str, list]:
    """A model's shown atoms by name, as their arguments, numbers as ints.  Each symbol is
    read once for the program (reading a clingo symbol's parts calls into the library, and
    the models of a program show the same atoms again and again)."""
    model: dict[str, list] = {"hyp": [], "hap": [], "applies": [], "relevant": [], "unexplained": []}
    parts = p.parts
    for s in symbols:
        found = parts.get(s)
        if found is None:
            found = parts[s] = (s.name, tuple(a.number if a.type == clingo.SymbolType.Number else a
                                              for a in s.arguments))
        model.setdefault(found[0], []).append(found[1])
    return model


def _assumed(model: dict) -> tuple[frozenset, frozenset]:
    """A model's assumptions: its hidden causes, and its events with their episodes."""
    return (frozenset(a[0] for a in model["hyp"]),
            frozenset((t, e) for e, t in model["hap"]))


def _block(p: _Program, j: int, assumed: tuple[frozenset, frozenset]) -> list[clingo.Symbol]:
    """Rule out, with blocker j (grounded the first time it is needed), every model that has
    all of these assumptions; the externals set true, to be set false after the question."""
    n = clingo.Number(j)
    while p.blockers < j:
        p.blockers += 1
        p.control.ground([("blocker", [clingo.Number(p.blockers)])])
    true = [clingo.Function("blocker_on", [n])]
    true += [clingo.Function("blocker_hyp", [n, h]) for h in assumed[0]]
    true += [clingo.Function("blocker_hap", [n, e, clingo.Number(t)]) for t, e in assumed[1]]
    for symbol in true:
        p.assign(symbol, True)
    return true


def _explanation(p: _Program, model: dict, observations: list, history: Sequence[Episode]) -> Explanation:
    cycle = [e.cycle for e in history]
    hyps = {a[0] for a in model["hyp"]}
    haps = {(t, e) for e, t in model["hap"]}
    applied = {(t, r) for r, t in model["applies"]}
    relevant = {(t, lit) for lit, t in model["relevant"]}
    steps, used_known = [], set()
    for t, literal in sorted(relevant, key=lambda x: (x[0], _str(x[1]))):
        if literal in hyps:
            continue
        rules = sorted((r for tr, r in applied if tr == t and p.causes.get(r) == literal), key=_str)
        makers = sorted((e for te, e in haps if te == t and _makes(p, e, literal)), key=_str)
        if rules:
            r = rules[0]
            steps.append(Step(cycle[t], to_text(literal), _str(r), "rule",
                              tuple(to_text(a) for a in p.antecedents.get(r, []))))
        elif makers:
            e = makers[0]
            steps.append(Step(cycle[t], to_text(literal), _str(e), "event",
                              tuple(to_text(a) for a in p.requires.get(e, []))))
        else:
            used_known.add((cycle[t], to_text(literal)))
    events = tuple(sorted((cycle[t], _str(e), p.costs[e]) for t, e in haps))
    e = Explanation(tuple(sorted((to_text(h), p.costs[h]) for h in hyps)), events,
                    sum(p.costs[h] for h in hyps) + sum(c for _, _, c in events), tuple(steps),
                    tuple((cycle[t], to_text(o)) for t, o in observations), frozenset(used_known))
    return replace(e, goals=_goals(p, e))


def _makes(p: _Program, event, literal) -> bool:
    atom = _negated(literal)
    if atom is not None:
        return atom in p.dels.get(event, ())
    return literal in p.adds.get(event, ())


@functools.lru_cache(maxsize=65536)
def _negated(literal: clingo.Symbol) -> clingo.Symbol | None:
    """A of neg(A), else None."""
    if literal.type == clingo.SymbolType.Function and literal.name == "neg" and len(literal.arguments) == 1:
        return literal.arguments[0]
    return None


@functools.lru_cache(maxsize=1 << 17)
def _at(name: str, symbol: clingo.Symbol | None, t: int) -> clingo.Symbol:
    """name(symbol, t), or name(t) without a symbol: made once (each is calls into clingo)."""
    return clingo.Function(name, [clingo.Number(t)] if symbol is None else [symbol, clingo.Number(t)])


def _goals(p: _Program, e: Explanation) -> tuple[Goal, ...]:
    """For each observation, the goal that counters the deepest literal (or event) of its
    derivation that some goal counters."""
    counters = p.counters
    goals: dict[str, Goal] = {}
    for cycle, o in e.observations:
        best, best_depth = None, -1
        stack = [(o, cycle, 0, frozenset())]
        while stack:
            literal, at, depth, seen = stack.pop()
            if literal in counters and depth > best_depth:
                best, best_depth = literal, depth
            step = e.step_for(literal, at)
            if step is None or (literal, at) in seen:
                continue
            seen = seen | {(literal, at)}
            if step.kind == "event":           # the event, then what it requires, deeper
                stack.append((step.by, at, depth + 1, seen))
                depth += 1
            stack += [(source, at, depth + 1, seen) for source in step.sources]
        if best is not None:
            for goal, priority in counters[best]:
                goals.setdefault(goal, Goal(goal, priority, best))
    return tuple(sorted(goals.values(), key=lambda x: (-x.priority, x.goal)))

"""The dual cycle: the object level's phases in order, a meta cycle after each one.

    agent = Agent.for_domain("gridworld", strategy="gda", settings={"wind_probability": 0.3}, seed=0)
    summary = agent.run(75)

The two cycles are the lists `agent.phases` and `agent.meta_phases`, read top
to bottom; their order is checked when the agent is made.  Everything the
phases share is in `agent.memory`; each phase run that did something is one
record of `agent.trace`, written by the loop, not by the phase.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Callable, Mapping

from midca.cycle.goals import GoalGraph, task_goal
from midca.cycle.memory import Memory
from midca.cycle.meta import MetaContext, meta_phases
from midca.cycle.meta.control import ObjectControl
from midca.cycle.meta.monitor import Expectations
from midca.cycle.object import Context, object_phases
from midca.cycle.phase import Phase, check_order
from midca.cycle.trace import Trace
from midca.cycle.world import SimWorld
from midca.errors import UnknownName, UsageError
from midca.logic.domain import META, Domain, Problem, resolve_domain, start_problem
from midca.logic.vocabulary import Vocabulary


@dataclass
class Agent:
    """A domain's agent in a world: both levels' phases, memory, trace and settings.

    `strategy` names where goals come from (None: the domain's default); `settings` sets
    the domain's and the meta level's parameters by name; `goal` is the start problem's
    goal (with its tasks, as `performed(Task)` literals), given as the schedule when the
    domain declares none."""
    domain: Domain
    world: object
    strategy: str | None = None
    meta: bool = True
    planner: str = "htn"
    trace_out: IO[str] | None = None
    phases: list[Phase] = field(default_factory=object_phases)
    meta_phases: list[Phase] = field(default_factory=meta_phases)
    settings: Mapping[str, object] = field(default_factory=dict)
    goal: tuple[str, ...] = ()

    def __post_init__(self):
        from midca.explain import Explainer
        from midca.planners import PLANNERS
        check_order(self.phases)
        check_order(self.meta_phases)
        self.domain.remember = True        # the cycle asks the same of the same states often
        self.vocabulary = Vocabulary(self.domain)
        strategies, default = self.vocabulary.strategies()
        self.strategy = self.strategy or default
        if self.strategy not in strategies:
            raise UnknownName(f"unknown strategy {self.strategy!r}; known: {', '.join(strategies)}")
        self.meta_domain = Domain.load(META)
        self._loaded = [self.meta_domain]           # what close() unloads
        try:
            self.params = apply_settings(self.settings, self.vocabulary, Vocabulary(self.meta_domain))
        except UsageError:
            self.meta_domain.unload()
            raise
        schedule, repeats = self.vocabulary.schedule()
        if not schedule and self.goal:
            schedule = [tuple(self.goal)]
        self.memory = Memory()
        self.memory.set("goals", GoalGraph())
        self.memory.set("meta_goals", GoalGraph())
        self.memory.set("planner", self.planner)
        self.memory.set("score", 0)
        self.memory.set("tallies", {name: 0 for name in self.vocabulary.tallies()})
        self.trace = Trace(out=self.trace_out)
        self.ctx = Context(self.domain, self.vocabulary, self.world, strategies[self.strategy],
                           schedule, repeats, Explainer(self.domain, self.params["history"]),
                           self.params)
        self.meta_ctx = MetaContext(self.meta_domain, Explainer(self.meta_domain, 1), Expectations.shared(),
                                    ObjectControl(self.memory, PLANNERS, self.vocabulary),
                                    self.trace, self.params)
        self.cycle = 0
        self._next_phase = 0

    @classmethod
    def for_domain(cls, domain: str | Path, strategy: str | None = None, seed: int = 0,
                   meta: bool = True, trace_out=None, planner: str = "htn",
                   settings: Mapping[str, object] | None = None,
                   problem: str | Path | None = None) -> "Agent":
        """An agent in the built-in world of a domain, started from its start problem
        (`problem`, default the domain's problems/start.pl)."""
        d = Domain.load(domain)
        try:
            start = Problem.load(start_problem(resolve_domain(domain), problem))
            d.check_types(start)
            agent = cls(d, SimWorld(d, start.init, seed), strategy, meta, planner, trace_out,
                        settings=settings or {}, goal=task_goal(start.tasks, start.goal))
        except Exception:
            d.unload()
            raise
        agent._loaded.append(d)
        return agent

    def close(self) -> None:
        """Forget the Prolog modules the agent loaded (the meta domain, and the domain when
        `for_domain` loaded it); the agent is of no use after."""
        for d in self._loaded:
            d.unload()
        self._loaded.clear()

    def __enter__(self) -> "Agent":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- running ---------------------------------------------------------------------------
    def _run(self, phase: Phase, ctx, level: str):
        """Run one phase through its view of memory; trace it unless it had nothing to do."""
        outputs = phase.run(self.memory.view(phase.reads, phase.writes), ctx)
        if outputs is None:
            return None
        inputs = {k: self.memory.get(k) for k in phase.shown}
        self.trace.add(self.cycle, level, phase.name, inputs, outputs)
        return outputs

    def step(self) -> tuple[str, dict]:
        """Run the next object-level phase, then a meta cycle; its name and outputs."""
        if self._next_phase == 0:
            self.cycle += 1
            self.ctx.cycle = self.meta_ctx.cycle = self.cycle
        phase = self.phases[self._next_phase]
        outputs = self._run(phase, self.ctx, "object")
        if self.meta:
            monitor, *rest = self.meta_phases
            if self._run(monitor, self.meta_ctx, "meta") is not None:
                for p in rest:
                    self._run(p, self.meta_ctx, "meta")
        self._next_phase = (self._next_phase + 1) % len(self.phases)
        return phase.name, outputs

    def run_cycle(self) -> None:
        self.step()
        while self._next_phase:
            self.step()

    def run(self, cycles: int, progress: Callable[[int], None] | None = None) -> dict:
        for _ in range(cycles):
            self.run_cycle()
            if progress:
                progress(self.cycle)
        return self.summary()

    def summary(self) -> dict:
        """What a run did: score, the domain's tallies (of goals and of the world's events),
        goals, meta actions, unexplained observations, and the world's events.  Of the goals'
        operations and the events, a long run's summary has the latest; `left_out` says how
        many older ones it has not."""
        goals = self.memory.get("goals")
        tallies = dict(self.memory.get("tallies") or {})
        happened = getattr(self.world, "happened", None)     # a world that counts its events
        if happened is None:
            happened = Counter(h.event for h in self.world.events)
        for event, n in happened.items():
            for name in self.vocabulary.counted((), "event", event):
                tallies[name] = tallies.get(name, 0) + n
        shown = ("formulate", "change", "achieve", "drop")
        logged = [g for g in goals.log if g["op"] in shown]
        return {"domain": self.domain.name, "score": self.memory.get("score"), **tallies,
                "counters": list(tallies), "cycles": self.cycle, "strategy": self.strategy,
                "meta": self.meta, "parameters": dict(self.params),
                "planner": self.memory.get("planner"),
                "goals": logged,
                "meta_actions": list(self.memory.get("meta_actions") or []),
                "unexplained": [list(u) for u in self.memory.get("unexplained") or []],
                "actions": self.memory.get("actions_sent") or 0,
                "events": [h.as_dict() for h in self.world.events],
                "left_out": {"goals": sum(goals.counts[op] for op in shown) - len(logged),
                             "events": sum(happened.values()) - len(self.world.events)}}


def apply_settings(settings: Mapping[str, object], *vocabularies: Vocabulary) -> dict:
    """Set each named parameter in the vocabulary that declares it (the domain's first, then
    the meta level's); the parameters' values by name.  A name nobody declares, or a value
    its type refuses, is a UsageError that says what is known."""
    from midca.errors import KbError
    owner = {}
    for v in reversed(vocabularies):
        owner.update({p.name: v for p in v.parameters()})
    for name, value in settings.items():
        if name not in owner:
            raise UsageError(f"unknown parameter {name!r}; known: {', '.join(sorted(owner)) or 'none'}")
        try:
            owner[name].set_parameter(name, value)
        except KbError as e:
            raise UsageError(f"{name}={value}: {e}") from None
    values: dict = {}
    for v in vocabularies:
        for p in v.parameters():
            values.setdefault(p.name, p.value)
    return values

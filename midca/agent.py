"""The dual cycle: the object level's phases in order, the meta level after each one.

    agent = Agent.for_scenario("arsonist", strategy="gda", fire_prob=0.3, seed=0)
    summary = agent.run(75)

A cycle is the list `agent.phases`, read top to bottom; its order is checked
when the agent is made.  Everything the phases share is in `agent.memory`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import IO, Callable

from pathlib import Path

from midca.domain import Domain, Problem, domains_root, resolve_domain
from midca.errors import KbError
from midca.goals import GoalGraph
from midca.memory import Memory
from midca.meta import MetaLevel, ObjectControl
from midca.phases import STRATEGIES, Context, Phase, check_order, object_phases
from midca.planners import PLANNERS
from midca.trace import Trace
from midca.world import SimWorld

def scenarios_root() -> Path:
    return domains_root().parent / "scenarios"


def known_scenarios() -> list[str]:
    return sorted(p.name for p in scenarios_root().iterdir() if p.is_dir())


def scenario_folder(name: str) -> Path:
    """A scenario (a folder under kb/scenarios/) or else a domain, by name or path."""
    folder = scenarios_root() / name
    return folder if folder.is_dir() else resolve_domain(name)


@dataclass
class Agent:
    domain: Domain
    world: SimWorld
    strategy: str = "gda"
    meta: bool = True
    planner: str = "htn"
    trace_out: IO[str] | None = None
    phases: list[Phase] = field(default_factory=object_phases)

    def __post_init__(self):
        if self.strategy not in STRATEGIES:
            raise KbError(f"unknown strategy {self.strategy!r}; known: {', '.join(STRATEGIES)}")
        check_order(self.phases)
        self.memory = Memory()
        self.memory.set("goals", GoalGraph())
        self.memory.set("planner", self.planner)
        self.memory.set("score", 0)
        self.memory.set("towers", 0)
        self.trace = Trace(out=self.trace_out)
        self.ctx = Context(self.domain, self.world, self.strategy)
        self.metalevel = MetaLevel(self.memory, ObjectControl(self.memory, PLANNERS, self.domain),
                                   self.trace)
        self.metalevel.enabled = self.meta
        self.cycle = 0
        self._next_phase = 0

    @classmethod
    def for_scenario(cls, domain: str = "arsonist", strategy: str = "gda", fire_prob: float = 0.3,
                     seed: int = 0, meta: bool = True, trace_out=None, planner: str = "htn") -> "Agent":
        """An agent in the built-in world of a domain or scenario, from its problems/start.pl."""
        folder = scenario_folder(domain)
        d = Domain.load(folder)
        start = folder / "problems" / "start.pl"
        if not start.is_file():
            raise KbError(f"{folder}: no problems/start.pl to start the world from")
        if d.ask(frozenset(), "current_predicate(fire_probability/1)", 1):
            d.ask(frozenset(), f"retractall(fire_probability(_)), assertz(fire_probability({float(fire_prob)}))")
        return cls(d, SimWorld(d, Problem.load(start).init, seed), strategy, meta, planner, trace_out)

    # -- running --------------------------------------------------------------------
    def step(self) -> tuple[str, dict]:
        """Run the next phase (a new cycle starts with the world's events); its name and outputs."""
        if self._next_phase == 0:
            self.cycle += 1
            self.ctx.cycle = self.cycle
            self.world.happen(self.cycle)
        phase = self.phases[self._next_phase]
        view = self.memory.view(phase.reads, phase.writes)
        inputs = {k: self.memory.get(k) for k in phase.reads if k in ("current", "plan", "planner")}
        outputs = phase.run(view, self.ctx)
        record = self.trace.add(self.cycle, "object", phase.name, inputs, outputs)
        self.metalevel.after_phase(record)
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
        goals = self.memory.get("goals")
        return {"score": self.memory.get("score"), "towers": self.memory.get("towers"),
                "fires": sum(1 for _, e in self.world.events if "fire" in e),
                "cycles": self.cycle, "strategy": self.strategy, "meta": self.meta,
                "planner": self.memory.get("planner"),
                "goals": [g for g in goals.log if g["op"] in ("formulate", "achieve", "drop")],
                "meta_actions": list(self.metalevel.actions),
                "actions": len(self.memory.get("actions") or [])}

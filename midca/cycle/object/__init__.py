"""The object level's phases, in the order a cycle runs them.

    Simulate -> Perceive -> Interpret (note, explain, β) -> Evaluate -> Intend -> Plan (φ) -> Act (γ)

Simulate is the world's turn (its events), not the agent's; the others are
the agent's, meeting only in memory.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from midca.cycle.phase import Phase


@dataclass
class Context:
    """What object-level phases may use besides memory: the domain, the world, the settings."""
    domain: Any                               # midca.logic.Domain
    vocabulary: Any                           # midca.logic.vocabulary.Vocabulary of the domain
    world: Any                                # a midca.cycle.world.World
    sources: tuple[str, ...] = ()             # where the strategy takes goals from
    schedule: list = field(default_factory=list)   # the exogenous goals given in turn
    repeats: bool = False                     # ... starting over after the last
    explainer: Any = None                     # a midca.explain.Explainer
    params: dict = field(default_factory=dict)  # the run's parameters, by name
    planner_limits: Any = None
    cycle: int = 0


def object_phases() -> list[Phase]:
    from midca.cycle.object.act import Act
    from midca.cycle.object.evaluate import Evaluate
    from midca.cycle.object.intend import Intend
    from midca.cycle.object.interpret import Interpret
    from midca.cycle.object.perceive import Perceive
    from midca.cycle.object.plan import Plan
    from midca.cycle.object.simulate import Simulate
    return [Simulate(), Perceive(), Interpret(), Evaluate(), Intend(), Plan(), Act()]

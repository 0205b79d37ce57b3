"""The world the agent lives in: the `World` interface, and the built-in world (γ, seeded events).

What happens in the built-in world is the domain's: actions go through its
operators, events through its event/4 and chance/3 (which events may happen
this cycle, with what probability), and what the world does when a goal is
achieved through achieved_effects/3.  Every event that happens is counted by
name, and the latest (`EVENTS_KEPT`) are kept with their cycle and effects, so
that a run can be scored against what really happened (the trace has them all).
The only randomness is the world's own `random.Random`.
"""
from __future__ import annotations

import random
from collections import Counter, deque
from dataclasses import dataclass
from typing import Iterable, Protocol

from midca.logic.domain import Domain, Transition
from midca.logic.vocabulary import Vocabulary

EVENTS_KEPT = 1_000


@dataclass(frozen=True)
class Happening:
    """An event of the world: when, what, and what it changed."""
    cycle: int
    event: str
    deletes: tuple[str, ...]
    adds: tuple[str, ...]

    def as_dict(self) -> dict:
        return {"cycle": self.cycle, "event": self.event, "del": list(self.deletes), "add": list(self.adds)}


class World(Protocol):
    """What the cycle asks of a world; the built-in one and the robot's both offer it."""
    events: list[Happening]

    def happen(self, cycle: int) -> list[Happening]: ...       # this cycle's events (Simulate)
    def receive(self) -> dict[str, list]: ...                  # messages by topic (Perceive)
    def observe(self) -> frozenset: ...                        # the state as perceived
    def operationalise(self, action: str) -> list: ...         # an action's skills (Plan)
    def act(self, action: str, skills=None) -> Transition: ...   # γ (Act); pending: still under way
    def cancel(self) -> None: ...                              # stop the action under way (Act)
    def goal_achieved(self, goal: Iterable[str]) -> frozenset: ...  # the world's answer (Evaluate)
    def change(self, add: Iterable[str] = (), remove: Iterable[str] = ()) -> frozenset: ...


class SimWorld:
    """The built-in world: the true state, changed by the agent's actions and seeded events."""

    def __init__(self, domain: Domain, state: Iterable[str], seed: int = 0):
        self.domain = domain
        self.vocabulary = Vocabulary(domain)
        self.state = frozenset(state)
        self.rng = random.Random(seed)
        self.events: deque[Happening] = deque(maxlen=EVENTS_KEPT)    # the latest
        self.happened: Counter[str] = Counter()                      # all, by event

    def receive(self) -> dict[str, list]:
        """Messages that arrived since the last call, by topic: none, nothing sends this world any."""
        return {}

    def observe(self) -> frozenset:
        return self.state

    def operationalise(self, action: str) -> list:
        """The skills that carry an action out: none here, the operators do it."""
        return []

    def act(self, action: str, skills=None) -> Transition:
        """Do the action; the state it should lead to (γ), which here is the state it does."""
        t = self.domain.apply(self.state, [action])
        if t.ok:
            self.state = t.state
        return t

    def cancel(self) -> None:
        """Nothing is ever under way here: an action is done when act returns."""

    def happen(self, cycle: int) -> list[Happening]:
        """Draw this cycle's events: for each chance(Cycle, P, Events), one of Events with P.

        The events drawn in one cycle happen together: each one's preconditions are those of
        the state the cycle began in, and their effects are applied at once (the deletes of
        all, then the adds of all), so no event of a cycle sees another's effects."""
        start, happened = self.state, []
        for probability, events in self.vocabulary.chances(start, cycle):
            if events and self.rng.random() < probability:
                event = self.rng.choice(events)
                t = self.domain.apply_event(start, event)
                if t.ok:
                    happened.append(Happening(cycle, event, tuple(sorted(start - t.state)),
                                              tuple(sorted(t.state - start))))
        if happened:
            deletes = {a for h in happened for a in h.deletes}
            adds = {a for h in happened for a in h.adds}
            self.state = (start - deletes) | adds
        self.events += happened
        self.happened.update(h.event for h in happened)
        return happened

    def change(self, add: Iterable[str] = (), remove: Iterable[str] = ()) -> frozenset:
        """A change from outside the agent (a person at the console)."""
        self.state = (self.state - set(remove)) | set(add)
        return self.state

    def goal_achieved(self, goal: Iterable[str]) -> frozenset:
        """What the world does when the agent achieves a goal (the domain's achieved_effects/3)."""
        deletes, adds = self.vocabulary.achieved_effects(self.state, tuple(goal))
        if deletes or adds:
            self.state = (self.state - set(deletes)) | set(adds)
        return self.state

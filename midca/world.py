"""The built-in world (γ): the true state, changed by the agent's actions and by seeded events.

What happens is the domain's: actions go through its operators, events
through its event/4 and chance/3 (which events may happen this cycle, with
what probability), and what a world does when a goal is achieved through
achieved_effects/3.  The only randomness is this world's own `random.Random`.
"""
from __future__ import annotations

import random
from typing import Iterable

from midca.domain import Domain, Transition


class SimWorld:
    def __init__(self, domain: Domain, state: Iterable[str], seed: int = 0):
        self.domain = domain
        self.state = frozenset(state)
        self.rng = random.Random(seed)
        self.events: list[tuple[int, str]] = []     # (cycle, event) that happened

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

    def happen(self, cycle: int) -> list[str]:
        """Draw this cycle's events: for each chance(Cycle, P, Events), one of Events with P."""
        happened = []
        for chance in self.domain.ask(self.state, f"chance({cycle}, P, Events)"):
            if self.rng.random() < chance["P"]:
                event = self.rng.choice(chance["Events"])
                t = self.domain.apply_event(self.state, event)
                if t.ok:
                    self.state = t.state
                    happened.append(event)
                    self.events.append((cycle, event))
        return happened

    def change(self, add: Iterable[str] = (), remove: Iterable[str] = ()) -> frozenset:
        """A change from outside the agent (a person at the console)."""
        self.state = (self.state - set(remove)) | set(add)
        return self.state

    def goal_achieved(self, goal: Iterable[str]) -> frozenset:
        """What the world does when the agent achieves a goal (the domain's achieved_effects/3)."""
        answers = self.domain.ask(self.state, f"achieved_effects([{','.join(goal)}], Del, Add)", 1)
        if answers and (answers[0]["Del"] or answers[0]["Add"]):
            self.state = (self.state - set(answers[0]["Del"])) | set(answers[0]["Add"])
        return self.state

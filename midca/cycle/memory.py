"""The agent's memory: declared keys in partitions, read and written through phase views.

A phase names the keys it reads and writes; it sees memory only through a
`View` that refuses any other key, so phases meet in memory, never in each
other's code.  One partition, `inbox`, holds the buffers that message
handlers fill (the robot's messages) and Perceive drains.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

RECENT = 1_000      # of what grows all run long (the actions sent), memory keeps the latest


@dataclass(frozen=True)
class Key:
    name: str
    partition: str
    doc: str


KEYS = [
    # world: what the agent believes about the world
    Key("state", "world", "the perceived state (frozenset of atoms)"),
    Key("expected", "world", "the state the last action should have produced, or None"),
    Key("cycle", "world", "the number of the current cycle"),
    # interpretation
    Key("discrepancies", "interpret", "(expected, observed) literals of this cycle, or None"),
    Key("history", "interpret", "the recent episodes of surprise (explain.Episode), oldest first"),
    Key("explanations", "interpret", "the explanations of the history, best first"),
    Key("unexplained", "interpret", "(cycle, literal) observations set aside as unexplained"),
    # goals and plans
    Key("goals", "goals", "the goal graph"),
    Key("current", "goals", "the goal being pursued, or None"),
    Key("schedule_next", "goals", "how many scheduled goals have been given so far"),
    Key("plan", "plans", "the remaining actions of the current plan"),
    Key("plan_for", "plans", "the goal the stored plan is for"),
    Key("skills", "plans", "the robot skills of each remaining action ([]: the operators do it)"),
    Key("last_plan", "plans", "what the last Plan phase did: plan, impasse, timeout, kept, none"),
    Key("performed", "plans", "the goals whose tasks are done: their plans were carried out"),
    Key("score", "evaluate", "the value of the goals achieved so far"),
    Key("tallies", "evaluate", "the domain's counters (tally/2): name -> count"),
    Key("actions", "act", f"the latest actions sent to the world (at most {RECENT})"),
    Key("actions_sent", "act", "how many actions were sent to the world in all"),
    Key("acting", "act", "the action a world (a robot) is still carrying out, or None"),
    # components the meta level may replace
    Key("planner", "components", "the planner the Plan phase uses"),
    # the meta level
    Key("meta_facts", "meta", "τ1: the trace facts Monitor took from the last object-level phase"),
    Key("meta_pursuit", "meta", "(goal, cycle of its last progress) of the goal being pursued"),
    Key("meta_failed", "meta", "(goal, planners that reached an impasse on it)"),
    Key("meta_anomalies", "meta", "what the meta level noticed against its expectations"),
    Key("meta_beliefs", "meta", "hypotheses about the object level the meta level accepted"),
    Key("meta_goals", "meta", "the meta level's goal graph"),
    Key("meta_current", "meta", "the meta goal being pursued, or None"),
    Key("meta_plan", "meta", "the meta level's remaining plan"),
    Key("meta_actions", "meta", "meta actions carried out, with their cycle and goal"),
    # message buffers, filled by handlers outside the cycle
    Key("inbox", "inbox", "incoming messages by topic"),
]


class Memory:
    """The agent's memory: values under declared keys, each key in a partition."""
    def __init__(self, keys: Iterable[Key] = KEYS):
        self.keys = {k.name: k for k in keys}
        self._values: dict[str, Any] = {}
        self._views: dict[tuple, View] = {}

    def _check(self, key: str) -> None:
        if key not in self.keys:
            raise KeyError(f"unknown memory key {key!r}; known: {', '.join(sorted(self.keys))}")

    def get(self, key: str, default: Any = None) -> Any:
        self._check(key)
        return self._values.get(key, default)

    def set(self, key: str, value: Any) -> None:
        self._check(key)
        self._values[key] = value

    def partition(self, name: str) -> dict[str, Any]:
        return {k: self._values.get(k) for k, spec in self.keys.items() if spec.partition == name}

    def dump(self) -> dict[str, Any]:
        return {k: self._values.get(k) for k in self.keys}

    def view(self, reads: Iterable[str], writes: Iterable[str]) -> "View":
        # A view holds nothing but what it may touch: one per declaration, made once, as
        # every phase asks for its view at every step.
        key = (tuple(reads), tuple(writes))
        view = self._views.get(key)
        if view is None:
            view = self._views[key] = View(self, frozenset(key[0]), frozenset(key[1]))
        return view


class View:
    """What one phase may see of memory: the keys it declared."""

    def __init__(self, memory: Memory, reads: frozenset, writes: frozenset):
        for key in reads | writes:
            memory._check(key)
        self._memory, self._reads, self._writes = memory, reads | writes, writes

    def get(self, key: str, default: Any = None) -> Any:
        if key not in self._reads:
            raise PermissionError(f"a phase read {key!r} without declaring it")
        return self._memory._values.get(key, default)       # a declared key: checked once

    def set(self, key: str, value: Any) -> None:
        if key not in self._writes:
            raise PermissionError(f"a phase wrote {key!r} without declaring it")
        self._memory._values[key] = value

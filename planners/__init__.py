"""Planners behind one interface: `plan(domain, state, goal_or_tasks, limits) -> Plan | Impasse`.

Two planners read the same operators of a domain:

* ``htn``: SHOP2-style total-order HTN decomposition, written in Prolog
  (planners/htn.pl).  A goal is planned as the task ``achieve(Goal)``, for
  which the domain provides methods; tasks may also be given directly.
* ``asp``: planning in clingo, multi-shot with the horizon grown one step at a
  time, so its plans are cheapest by the domain's cost/2 (shortest where actions
  cost alike) (planners/asp.py).

Every planner returns an `Impasse` with a reason rather than hang or raise
on a problem it cannot solve within its `Limits`.  `validate` applies a plan
with the operators (γ) and checks that the goal holds.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Iterable

from midca.logic.domain import Domain, Transition
from midca.errors import UnknownPlanner

PLANNERS = ("htn", "asp")


@dataclass(frozen=True)
class Limits:
    """How far a planner may go before it gives up with an impasse."""
    max_seconds: float = 60.0
    max_nodes: int = 2_000_000      # HTN search nodes
    max_horizon: int = 40           # ASP plan length
    max_stack_gb: float = 1.0       # the HTN search's Prolog stacks


@dataclass(frozen=True)
class Plan:
    """A list of ground actions (texts), with its cost and how it was found.  An empty plan
    (the goal holds already) is a plan all the same: `ok` is True."""
    actions: tuple[str, ...]
    cost: float = 0
    planner: str = ""
    seconds: float = 0.0
    stats: dict = field(default_factory=dict, compare=False)
    decomposition: dict | None = field(default=None, compare=False)   # see htn.plan
    ok = True

    def __bool__(self) -> bool:
        return True

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self):
        return iter(self.actions)


@dataclass(frozen=True)
class Impasse:
    """No plan: the reason says why (no applicable method for a task, a limit reached, ...);
    `timed_out` says that a limit (time, search nodes) stopped the search, which says nothing
    of whether a plan exists."""
    reason: str
    planner: str = ""
    seconds: float = 0.0
    stats: dict = field(default_factory=dict, compare=False)
    timed_out: bool = False
    ok = False

    def __bool__(self) -> bool:       # an impasse is never a usable plan
        return False


class Tasks(tuple):
    """HTN tasks, told apart from a goal (a conjunction of atoms) by their type; `goal`, when
    given, must hold at the end of their decomposition too (an HDDL problem's `:goal`)."""

    def __new__(cls, tasks: Iterable[str] = (), goal: Iterable[str] = ()):
        made = super().__new__(cls, tasks)
        made.goal = tuple(goal)
        return made


def plan(domain: Domain, state: Iterable[str], goal_or_tasks: Iterable[str] | Tasks,
         limits: Limits = Limits(), planner: str = "htn", decomposition: bool = False) -> Plan | Impasse:
    """Plan for a goal (atoms, `not(Atom)` allowed) or for `Tasks`, from `state`; with
    `decomposition`, an HTN plan says how its tasks were decomposed (`Plan.decomposition`)."""
    if planner not in PLANNERS:
        raise UnknownPlanner(f"unknown planner {planner!r}; known: {', '.join(PLANNERS)}")
    started = time.perf_counter()
    if planner == "htn":
        from midca.planners import htn
        result = htn.plan(domain, state, goal_or_tasks, limits, decomposition=decomposition)
    else:
        if isinstance(goal_or_tasks, Tasks):
            return Impasse("the ASP planner plans for goals, not HTN tasks", "asp")
        from midca.planners import asp
        result = asp.plan(domain, state, tuple(goal_or_tasks), limits)
    seconds = time.perf_counter() - started
    if isinstance(result, Plan):
        return Plan(result.actions, result.cost, planner, seconds, result.stats, result.decomposition)
    return Impasse(result.reason, planner, seconds, result.stats, result.timed_out)


@dataclass(frozen=True)
class Validation:
    """Whether a plan is executable from a state and achieves the goal."""
    ok: bool
    transition: Transition
    unmet: tuple[str, ...] = ()

    @property
    def reason(self) -> str:
        if not self.transition.ok:
            t = self.transition
            return f"step {t.failed_step} {t.failed_action}: {t.reason}"
        if self.unmet:
            return "the goal does not hold at the end: " + ", ".join(self.unmet)
        return "ok"


def validate(domain: Domain, state: Iterable[str], actions: Iterable[str],
             goal: Iterable[str] = ()) -> Validation:
    """Apply `actions` from `state` with the domain's operators; check `goal` at the end."""
    t, unmet = domain.validate(state, actions, goal)
    if not t.ok:
        return Validation(False, t)
    return Validation(not unmet, t, tuple(unmet))

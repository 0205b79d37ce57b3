"""Planners behind one interface: `plan(domain, state, goal_or_tasks, limits) -> Plan | Impasse`.

Two planners read the same operators of a domain:

* ``htn``: SHOP2-style total-order HTN decomposition, written in Prolog
  (planners/htn.pl).  A goal is planned as the task ``achieve(Goal)``, for
  which the domain provides methods; tasks may also be given directly.
* ``asp``: planning in clingo, multi-shot with the horizon grown one step at a
  time, so its plans are cheapest by the domain's cost/2 (shortest where actions
  cost alike) (planners/asp.py).

Every planner returns an `Impasse` with a reason rather than hang or raise
on a problem it cannot solve within its `Limits`, which hold for the whole
call: reading the state, grounding, the analysis, the search and the
domain's axioms (an axiom that never ends stops at the deadline, and the
impasse names it), within the memory limit.  `validate` applies a plan
with the operators (γ) and checks that the goal holds, within a time limit.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Iterable

from midca import limits as guard
from midca.logic.domain import Domain, Transition
from midca.errors import UnknownPlanner
from midca.limits import LimitReached

PLANNERS = ("htn", "asp")


@dataclass(frozen=True)
class Limits:
    """How far a planner may go before it gives up with an impasse.  Values out of range
    (not above 0, not finite, not whole where they count) are a `UsageError`."""
    max_seconds: float = 60.0
    max_nodes: int = 2_000_000      # HTN search nodes
    max_horizon: int = 40           # ASP plan length
    max_stack_gb: float = 1.0       # the HTN search's Prolog stacks
    max_memory_gb: float | None = 4.0   # the ASP planner's: Prolog's stacks grounding, then what
    #                                     the process may grow by in the analysis and clingo

    def __post_init__(self) -> None:
        guard.check_seconds("max_seconds", self.max_seconds)
        guard.check_count("max_nodes", self.max_nodes)
        guard.check_count("max_horizon", self.max_horizon, least=0)
        guard.check_gigabytes("max_stack_gb", self.max_stack_gb, least=MIN_STACK_GB)
        if self.max_memory_gb is not None:
            guard.check_gigabytes("max_memory_gb", self.max_memory_gb, least=MIN_MEMORY_GB)


MIN_STACK_GB = 0.001                # 1 MB: less and Prolog cannot start a search
MIN_MEMORY_GB = 0.1                 # less and a thread or a library cannot start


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
    deadline = time.monotonic() + limits.max_seconds
    if planner == "htn":
        from midca.planners import htn
        result = htn.plan(domain, state, goal_or_tasks, limits, decomposition=decomposition,
                          deadline=deadline)
    else:
        if isinstance(goal_or_tasks, Tasks):
            return Impasse("the ASP planner plans for goals, not HTN tasks", "asp")
        from midca.planners import asp
        result = asp.plan(domain, state, tuple(goal_or_tasks), limits, deadline=deadline)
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
             goal: Iterable[str] = (), max_seconds: float | None = None) -> Validation:
    """Apply `actions` from `state` with the domain's operators; check `goal` at the end.
    With `max_seconds`, the domain's rules have that long (a `LimitReached` beyond)."""
    if max_seconds is None:
        t, unmet = domain.validate(state, actions, goal)
    else:
        t, unmet = _validate_within(domain, state, tuple(actions), tuple(goal), max_seconds)
    if not t.ok:
        return Validation(False, t)
    return Validation(not unmet, t, tuple(unmet))


def _validate_within(domain: Domain, state, actions: tuple, goal: tuple, seconds: float):
    """domain.validate, with an alarm around the call into the domain's rules (remembered as
    domain.validate remembers, but never when the limit stopped it)."""
    from midca.logic import prolog
    from midca.logic.domain import _transition, joined, lines
    if seconds <= 0:
        raise LimitReached("limit reached: wall time, before the plan could be checked")

    def answer():
        r = prolog.once("catch(midca_limits:with_time_limit(T, M, kb_validate(M, S, As, G, _R)), _E, true), "
                        "( var(_E) -> R = _R, L = '' ; midca_limits:limit_text(_E, L) -> R = none "
                        "; throw(_E) )", T=float(seconds), M=domain.module, S=joined(state),
                        As=lines(actions), G=list(goal))
        if r["L"]:
            return r["L"]
        return _transition(r["R"]), tuple(r["R"]["unmet"]) if r["R"]["ok"] == "true" else ()

    found = domain.recall(("validate", state, actions, goal), answer,
                          keep=lambda value: not isinstance(value, str))
    if isinstance(found, str):
        raise LimitReached(f"limit reached while checking the plan: {found}")
    t, unmet = found
    return t, list(unmet)

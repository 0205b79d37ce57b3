"""The ASP planner: the domain's operators, grounded in Prolog, planned by clingo multi-shot.

The horizon grows one step at a time (`step(t)` and `check(t)` of
planners/asp.lp are grounded for each new t and the goal is asked for with
the external `query(t)`), so the first plan found is a shortest one.
"""
from __future__ import annotations

import time
from importlib.resources import files
from typing import Iterable

import clingo

from midca.logic import prolog
from midca.logic.literals import Literal
from midca.logic.domain import Domain
from midca.planners import Impasse, Limits, Plan

ENCODING = files("midca.planners") / "asp.lp"


class _Numbering:
    """Atoms and actions as integers in ASP; texts on the Python side."""

    def __init__(self) -> None:
        self.ids: dict[str, int] = {}

    def __call__(self, text: str) -> int:
        return self.ids.setdefault(text, len(self.ids))


def plan(domain: Domain, state: Iterable[str], goal: tuple[str, ...], limits: Limits) -> Plan | Impasse:
    """A shortest plan for `goal` from `state`, within the limits."""
    state = frozenset(state)
    domain.set_state(state, goal)          # checks the goal's atoms against the domain
    r = prolog.once("ground_actions(M, _R), (_R = actions(As) -> E = [] ; _R = error(E), As = [])",
                    M=domain.module)
    if r["E"]:
        return Impasse(str(r["E"]))
    atom = _Numbering()
    facts: list[str] = []
    names: dict[int, str] = {}
    # Each ground instance is an action of its own, even where two share a name (an action
    # split by its conditional effects; a precondition binding a variable the head lacks).
    for i, a in enumerate(r["As"]):
        names[i] = a["name"]
        facts.append(f"action({i}).")
        for key in ("pre", "pre_not", "del", "add"):
            facts += [f"{key}({i},{atom(f)})." for f in a[key]]
    changing = set(atom.ids)               # atoms some action reads or writes
    facts += [f"init({atom(f)})." for f in state if f in changing]
    for g in goal:
        literal = Literal(g)
        negated, body = not literal.positive, literal.atom
        if body in changing:
            facts.append(f"{'goal_not' if negated else 'goal'}({atom(body)}).")
        elif (body in state) == negated:   # a fact no action changes decides it
            return Impasse(f"goal {g} can never hold: no action changes {body}")
    return _solve(facts, names, limits)


def _solve(facts: list[str], names: dict[int, str], limits: Limits) -> Plan | Impasse:
    deadline = time.monotonic() + limits.max_seconds
    ctl = clingo.Control(["--warn=none"])
    ctl.load(str(ENCODING))
    ctl.add("base", [], "\n".join(facts))
    ctl.ground([("base", [])])
    for t in range(limits.max_horizon + 1):
        parts = [("check", [clingo.Number(t)])]
        if t > 0:
            parts.insert(0, ("step", [clingo.Number(t)]))
        ctl.ground(parts)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)
        found: list[clingo.Symbol] = []
        with ctl.solve(on_model=lambda m: found.extend(m.symbols(shown=True)) or False,
                       async_=True) as handle:
            if not handle.wait(max(0.0, deadline - time.monotonic())):
                handle.cancel()
                return Impasse(f"search limit reached: wall time ({limits.max_seconds:g} s) "
                               f"at horizon {t}", stats={"horizon": t}, timed_out=True)
            if handle.get().satisfiable:
                steps = sorted((s.arguments[1].number, s.arguments[0].number) for s in found)
                return Plan(tuple(names[a] for _, a in steps), len(steps), stats={"horizon": t})
        ctl.release_external(clingo.Function("query", [clingo.Number(t)]))
    return Impasse(f"no plan of at most {limits.max_horizon} steps (the horizon limit)",
                   stats={"horizon": limits.max_horizon})

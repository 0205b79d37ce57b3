"""The object level's phases: Perceive, Interpret (β), Evaluate, Intend, Plan (φ), Act (γ).

Each phase declares the memory keys it reads and writes, and the phases it
must come after; `check_order` refuses a cycle that breaks one of those
orders.  A phase returns what it did, for the trace.  Domain knowledge is
asked of the domain's logic files (tower goals, learned goal rules,
priorities, points), never written here.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from midca.goals import GoalGraph
from midca.memory import View

STRATEGIES = ("exogenous", "statistical", "gda")


class OrderError(Exception):
    """A cycle whose phases break an order one of them depends on."""


class Phase:
    name = ""
    reads: tuple = ()
    writes: tuple = ()
    after: tuple = ()            # phases that must run before this one in a cycle

    def run(self, mem: View, ctx: "Context") -> dict:
        raise NotImplementedError


def check_order(phases: list[Phase]) -> None:
    seen: list[str] = []
    for p in phases:
        missing = [a for a in p.after if a not in seen]
        if missing:
            raise OrderError(f"phase {p.name} must come after {', '.join(missing)} "
                             f"(the cycle is {' -> '.join(x.name for x in phases)})")
        seen.append(p.name)


@dataclass
class Context:
    """What phases may use besides memory: the domain, the world, the settings."""
    domain: Any
    world: Any
    strategy: str = "gda"
    cycle: int = 0
    planner_limits: Any = None
    history_cycles: int = 10


def goal_text(goal) -> str:
    return ", ".join(goal)


def priority(ctx: Context, goal: tuple, default: int = 1) -> int:
    answers = ctx.domain.ask(frozenset(), f"goal_priority([{','.join(goal)}], P)", 1)
    return answers[0]["P"] if answers else default


# --- Perceive ------------------------------------------------------------------------

class Perceive(Phase):
    name = "perceive"
    reads = ("expected", "state")
    writes = ("state", "discrepancies", "cycle", "inbox")

    def run(self, mem, ctx):
        """This cycle's messages into the inbox, then the state and what differs from the expected."""
        mem.set("cycle", ctx.cycle)
        inbox = ctx.world.receive()
        mem.set("inbox", inbox)
        state = frozenset(ctx.world.observe())
        expected = mem.get("expected")
        if expected is None:
            expected = mem.get("state")
        found = None
        if expected is not None:
            gone, new = sorted(expected - state), sorted(state - expected)
            if gone or new:
                found = ([*gone, *(f"not({a})" for a in new)],
                         [*(f"not({a})" for a in gone), *new])
        mem.set("state", state)
        mem.set("discrepancies", found)
        out = {"atoms": len(state), "discrepancy": found}
        if inbox:           # counts for the trace, not the messages; none: the trace as before
            out["messages"] = {topic: len(messages) for topic, messages in inbox.items()}
        return out


# --- Interpret: note, assess, guide (β) --------------------------------------------

class Interpret(Phase):
    name = "interpret"
    reads = ("state", "discrepancies", "history", "goals", "exogenous_next")
    writes = ("goals", "history", "explanations", "exogenous_next")
    after = ("perceive",)

    def run(self, mem, ctx):
        from midca.explain import explain
        graph: GoalGraph = mem.get("goals")
        state = mem.get("state")
        out: dict[str, Any] = {"formulated": []}

        def formulate(goal, source, reason, prio=None):
            goal = tuple(goal)
            if ctx.domain.unmet(state, goal) and graph.formulate(
                    goal, prio if prio is not None else priority(ctx, goal), source, reason, ctx.cycle):
                out["formulated"].append({"goal": list(goal), "source": source, "reason": reason})

        # exogenous goals: the next tower goal when none is pending (β(s, ∅) -> g)
        if not any(e.source == "exogenous" for e in graph.pending()):
            towers = ctx.domain.ask(frozenset(), "tower_goal(N, G)")
            if towers:
                n = mem.get("exogenous_next") or 0
                mem.set("exogenous_next", n + 1)
                tower = towers[n % len(towers)]
                formulate(tower["G"], "exogenous", f"tower goal {tower['N']}")
        found = mem.get("discrepancies")
        history = list(mem.get("history") or [])
        if found:
            history = (history + [(ctx.cycle, found)])[-ctx.history_cycles:]
            mem.set("history", history)
        if ctx.strategy == "statistical":
            for answer in ctx.domain.ask(state, "learned_goal(G)"):
                formulate([answer["G"]], "learned rule", "a learned rule fires in this state")
        elif ctx.strategy == "gda" and found:
            earlier = [d for c, d in history if c != ctx.cycle]
            result = explain(ctx.domain, state, found[0], found[1], earlier, limit=1)
            mem.set("explanations", result)
            out["explained"] = bool(result)
            out["unexplained"] = result.unexplained
            if result:
                best = result[0]
                out["explanation"] = [h for h, _ in best.hypotheses]
                for g in best.goals:
                    formulate([g.goal], "explanation",
                              f"{', '.join(h for h, _ in best.hypotheses)} explains "
                              f"{', '.join(best.observations)}", g.priority)
        return out


# --- Evaluate: score, then drop ----------------------------------------------------

class Score(Phase):
    """Credit achieved goals; must run before Drop, which forgets them."""
    name = "score"
    reads = ("state", "goals", "score", "towers", "plan_for")
    writes = ("goals", "score", "towers", "state", "expected")
    after = ("interpret",)

    def run(self, mem, ctx):
        graph: GoalGraph = mem.get("goals")
        state = mem.get("state")
        achieved = []
        for e in graph.pending():
            if not ctx.domain.unmet(state, e.goal):
                points = ctx.domain.ask(state, f"points([{','.join(e.goal)}], P)", 1)
                p = points[0]["P"] if points else 0
                mem.set("score", (mem.get("score") or 0) + p)
                if ctx.domain.ask(state, f"tower([{','.join(e.goal)}])", 1):
                    mem.set("towers", (mem.get("towers") or 0) + 1)
                graph.achieve(e.goal, ctx.cycle, f"holds in the state; {p} points")
                achieved.append({"goal": list(e.goal), "points": p})
                state = frozenset(ctx.world.goal_achieved(e.goal))
        if achieved:                      # the world's answer to an achievement is expected
            mem.set("state", state)
            mem.set("expected", state)
        return {"achieved": achieved}


class Drop(Phase):
    name = "drop"
    reads = ("goals", "current", "plan_for")
    writes = ("goals", "current", "plan", "plan_for")
    after = ("score",)

    def run(self, mem, ctx):
        current = mem.get("current")
        graph: GoalGraph = mem.get("goals")
        if current is not None and graph.find(current) is None:
            mem.set("current", None)
            mem.set("plan", [])
            mem.set("plan_for", None)
            return {"dropped": list(current)}
        return {}


# --- Intend ------------------------------------------------------------------------------

class Intend(Phase):
    name = "intend"
    reads = ("goals", "current")
    writes = ("goals", "current")
    after = ("drop",)

    def run(self, mem, ctx):
        entry = mem.get("goals").select(ctx.cycle)
        mem.set("current", entry.goal if entry else None)
        return {"selected": list(entry.goal) if entry else None,
                "priority": entry.priority if entry else None}


# --- Plan (φ) ----------------------------------------------------------------------------

class Plan(Phase):
    name = "plan"
    reads = ("current", "state", "plan", "plan_for", "planner")
    writes = ("plan", "plan_for", "last_plan", "skills")
    after = ("intend",)

    def run(self, mem, ctx):
        from midca.planners import Impasse, Limits, plan, validate
        goal = mem.get("current")
        if goal is None:
            mem.set("last_plan", "none")
            return {"goal": None}
        state, stored = mem.get("state"), mem.get("plan") or []
        planner = mem.get("planner") or "htn"
        if mem.get("plan_for") == goal and stored and validate(ctx.domain, state, stored, goal).ok:
            mem.set("last_plan", "kept")
            return {"goal": list(goal), "kept": len(stored), "planner": planner}
        result = plan(ctx.domain, state, goal, ctx.planner_limits or Limits(max_seconds=10),
                      planner=planner)
        if isinstance(result, Impasse):
            mem.set("plan", [])
            mem.set("skills", [])
            mem.set("plan_for", None)
            timed_out = "wall time" in result.reason or "search nodes" in result.reason
            mem.set("last_plan", "timeout" if timed_out else "impasse")
            return {"goal": list(goal), "impasse": result.reason, "planner": planner,
                    "timed_out": timed_out}
        mem.set("plan", list(result.actions))
        mem.set("plan_for", goal)
        mem.set("last_plan", "plan")
        out = {"goal": list(goal), "plan": list(result.actions), "planner": planner}
        # Operationalise: each action as the world's skills (a robot's; none for the built-in
        # world, where the operators carry actions out).
        skills = [ctx.world.operationalise(a) for a in result.actions]
        mem.set("skills", skills)
        if any(skills):
            out["skills"] = skills
        return out


# --- Act (γ) -------------------------------------------------------------------------------

class Act(Phase):
    name = "act"
    reads = ("plan", "state", "actions", "skills")
    writes = ("plan", "expected", "actions", "skills")
    after = ("plan",)

    def run(self, mem, ctx):
        steps = mem.get("plan") or []
        if not steps:
            mem.set("expected", mem.get("state"))
            return {"action": None}
        action, rest = steps[0], steps[1:]
        skills = mem.get("skills") or []
        aligned = len(skills) == len(steps)          # else the world operationalises it now
        t = ctx.world.act(action, skills[0] if aligned else None)
        mem.set("skills", skills[1:] if aligned else [])
        mem.set("actions", (mem.get("actions") or []) + [action])
        if not t.ok:                               # the world refused: plan again next cycle
            mem.set("plan", [])
            mem.set("expected", mem.get("state"))
            return {"action": action, "failed": t.reason}
        mem.set("plan", rest)
        mem.set("expected", t.state)             # γ's prediction; Perceive compares what is seen
        return {"action": action}


def object_phases() -> list[Phase]:
    return [Perceive(), Interpret(), Score(), Drop(), Intend(), Plan(), Act()]

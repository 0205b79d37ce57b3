"""Interpret: note what differs from the expected, explain it, and formulate goals (β).

The paper's note-assess-guide.  Note: the literals on which the perceived
state and the expected one (γ's prediction) disagree.  Assess: each such
cycle is an episode of the history; the history is explained as a whole, by
abduction over the domain's events and patterns, so that every observation
is explained at its own time.  Guide: β(s, g) -> g', the goals the state
calls for, from each goal source of the strategy:

  exogenous     the domain's schedule (scheduled_goal/2, or the start
                problem's goal), given one at a time, and its exogenous_goal/2
  learned       the learned rules (learned_goal/1) that hold in the state
  explanation   the goals the best explanation of the history calls for
"""
from __future__ import annotations

from typing import Any, Callable, Iterable

from midca.cycle.goals import GoalGraph
from midca.cycle.phase import Phase
from midca.logic.literals import differences

Candidate = tuple[tuple, str, str, "int | None"]      # goal, source, reason, priority (None: ask)


class Interpret(Phase):
    """Note a discrepancy, explain the history of them, formulate goals (β)."""
    name = "interpret"
    reads = ("state", "expected", "history", "goals", "schedule_next")
    writes = ("discrepancies", "history", "explanations", "goals", "schedule_next")
    after = ("perceive",)

    def run(self, mem, ctx):
        state, expected = mem.get("state"), mem.get("expected")
        found = differences(expected, state) if expected is not None and expected != state else None
        mem.set("discrepancies", found)
        out: dict[str, Any] = {"discrepancy": [found[0], found[1]] if found else None}
        explanations = None
        if found:
            from midca.explain import Episode
            episode = Episode(ctx.cycle, expected, tuple(found[1]), tuple(found[0]))
            history = [*(mem.get("history") or []), episode][-ctx.params.get("history", 10):]
            mem.set("history", history)
            if "explanation" in ctx.sources:
                explanations = ctx.explainer.explain(history, limit=1)
                mem.set("explanations", explanations)
                out["explained"] = explanations.complete
                out["unexplained"] = [list(u) for u in explanations.unexplained]
                if explanations:
                    best = explanations[0]
                    out["explanation"] = {"cycles": [e.cycle for e in history],
                                          "hypotheses": [h for h, _ in best.hypotheses],
                                          "events": [[c, e] for c, e, _ in best.events]}
        out["formulated"] = beta(state, mem, ctx, explanations)
        return out


def beta(state: frozenset, mem, ctx, explanations) -> list[dict]:
    """β(s, g) -> g': formulate what each goal source of the strategy offers in state s."""
    graph: GoalGraph = mem.get("goals")
    formulated = []
    for source in ctx.sources:
        for goal, origin, reason, priority in SOURCES[source](state, mem, ctx, explanations):
            goal = tuple(goal)
            if priority is None:
                priority = ctx.vocabulary.priority(state, goal)
            if ctx.domain.unmet(state, goal) and graph.formulate(goal, priority, origin, reason, ctx.cycle):
                formulated.append({"goal": list(goal), "source": origin, "reason": reason})
    return formulated


def exogenous(state, mem, ctx, _explanations) -> Iterable[Candidate]:
    """The next scheduled goal when none is pending (β(s, ∅) -> g), and exogenous_goal/2's."""
    graph: GoalGraph = mem.get("goals")
    if ctx.schedule and not any(e.source == "schedule" for e in graph.pending()):
        n = mem.get("schedule_next") or 0
        if ctx.repeats or n < len(ctx.schedule):
            mem.set("schedule_next", n + 1)
            yield ctx.schedule[n % len(ctx.schedule)], "schedule", f"scheduled goal {n % len(ctx.schedule) + 1}", None
    for goal in ctx.vocabulary.exogenous(state, ctx.cycle):
        yield goal, "exogenous", f"exogenous_goal/2 in cycle {ctx.cycle}", None


def learned(state, mem, ctx, _explanations) -> Iterable[Candidate]:
    """The goals of the learned rules that hold in this state."""
    for goal in ctx.vocabulary.learned(state):
        yield goal, "learned rule", "a learned rule holds in this state", None


def explained(state, mem, ctx, explanations) -> Iterable[Candidate]:
    """The goals of the best explanation of the history, with the patterns' priorities."""
    if not explanations:
        return
    best = explanations[0]
    because = ", ".join(best.assumptions())
    seen = ", ".join(o for _, o in best.observations)
    verb = "explains" if len(best.assumptions()) == 1 else "explain"
    for g in best.goals:
        yield (g.goal,), "explanation", f"{because} {verb} {seen}", g.priority


SOURCES: dict[str, Callable[..., Iterable[Candidate]]] = {
    "exogenous": exogenous, "learned": learned, "explanation": explained}

"""Evaluate: credit each goal that now holds, then forget it, and the plan of one that ended."""
from __future__ import annotations

from midca.cycle.goals import GoalGraph, split
from midca.cycle.phase import Phase


class Evaluate(Phase):
    """Score the goals achieved (the domain's goal_value/2 and tally/2), let the world answer
    (achieved_effects/3, which the agent then expects), and drop a current goal that is no
    longer pending, with its plan.  Scoring comes first: dropping forgets what was achieved."""
    name = "evaluate"
    reads = ("state", "goals", "score", "tallies", "current", "performed")
    writes = ("goals", "score", "tallies", "state", "expected", "current", "plan", "plan_for")
    after = ("interpret",)

    def run(self, mem, ctx):
        graph: GoalGraph = mem.get("goals")
        state = mem.get("state")
        achieved = []
        for e in graph.pending():
            tasks, literals = split(e.goal)
            if (tasks and e.goal not in (mem.get("performed") or ())) or ctx.domain.unmet(state, literals):
                continue
            value = ctx.vocabulary.value(state, e.goal)
            mem.set("score", (mem.get("score") or 0) + value)
            tallies = dict(mem.get("tallies") or {})
            for name in ctx.vocabulary.counted(state, "achieved", e.goal):
                tallies[name] = tallies.get(name, 0) + 1
            mem.set("tallies", tallies)
            how = ("its tasks are done" + (" and the rest holds" if literals else "")) if tasks \
                else "holds in the state"
            graph.achieve(e.goal, ctx.cycle, f"{how}; worth {value:g}")
            achieved.append({"goal": list(e.goal), "value": value})
            state = frozenset(ctx.world.goal_achieved(e.goal))
        if achieved:                      # the world's answer to an achievement is expected
            mem.set("state", state)
            mem.set("expected", state)
        out = {"achieved": achieved}
        current = mem.get("current")
        if current is not None and graph.find(current) is None:
            mem.set("current", None)
            mem.set("plan", [])
            mem.set("plan_for", None)
            out["dropped"] = list(current)
        return out

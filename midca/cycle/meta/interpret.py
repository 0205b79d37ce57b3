"""Interpret (meta): what broke the expectations, why, and the meta goals that would fix it."""
from __future__ import annotations

from midca.cycle.goals import GoalGraph
from midca.cycle.meta import STATE_KEYS, meta_state
from midca.cycle.phase import Phase
from midca.logic.literals import Literal


class Interpret(Phase):
    """Check τ1's facts against the expectations; explain the anomalies (Table 1, right
    column), believe the best explanation's hypotheses, formulate the goals it calls for."""
    name = "interpret"
    reads = STATE_KEYS + ("meta_goals",)
    writes = ("meta_anomalies", "meta_beliefs", "meta_goals")

    def run(self, mem, ctx):
        from midca.explain import Episode
        anomalies = ctx.expectations.anomalies(mem.get("meta_facts") or ())
        mem.set("meta_anomalies", anomalies)
        if not anomalies:
            return None
        expected = [Literal(a).negated() for a in anomalies]
        result = ctx.explainer.explain([Episode.of(meta_state(mem, ctx), expected, anomalies,
                                                   ctx.cycle)], limit=1)
        out = {"anomalies": anomalies, "explained": bool(result)}
        if result:
            best = result[0]
            mem.set("meta_beliefs", frozenset(mem.get("meta_beliefs") or ()) | {h for h, _ in best.hypotheses})
            graph: GoalGraph = mem.get("meta_goals")
            because = ", ".join(h for h, _ in best.hypotheses)
            for g in best.goals:
                graph.formulate((g.goal,), g.priority, "meta explanation",
                                f"{because} explains {', '.join(anomalies)}", ctx.cycle)
            out["explanation"] = [h for h, _ in best.hypotheses]
            out["goals"] = [g.goal for g in best.goals]
        return out

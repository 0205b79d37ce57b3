"""The meta level's phases, in the order a meta cycle runs them, after each object-level phase.

    Monitor -> Interpret -> Evaluate -> Intend -> Plan -> Control

Monitor takes the trace record of the object level's last phase (τ1) and
turns it into trace facts; the meta cycle goes on only when the meta
level's expectations (kb/meta/expect.lp) speak of that phase.  Interpret
checks the facts against the expectations and explains what broke them with
the same explainer as the object level, over kb/meta/explain.lp; Evaluate,
Intend and Plan handle meta goals with the meta domain's operators
(kb/meta/domain.pl); Control carries the plan out through `ObjectControl`,
the only way the meta level touches the object level.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from midca.cycle.phase import Phase
from midca.logic.literals import indicator


@dataclass
class MetaContext:
    """What meta-level phases may use besides memory."""
    domain: Any                  # the meta domain, kb/meta/
    explainer: Any               # a midca.explain.Explainer over it
    expectations: Any            # midca.cycle.meta.monitor.Expectations
    control: Any                 # midca.cycle.meta.control.ObjectControl
    trace: Any                   # the trace Monitor reads
    params: dict
    cycle: int = 0


STATE_KEYS = ("meta_facts", "meta_beliefs", "meta_failed")


def meta_state(mem, ctx: MetaContext) -> frozenset:
    """The meta level's state: facts about the object level's components (the planners, which
    one is in use, whether one is left to try on the current goal), the trace facts that the
    meta domain declares, and the hypotheses the meta level has accepted."""
    in_use = ctx.control.planner()
    facts = {f"planner({p})" for p in ctx.control.planners} | {f"in_use({in_use})"}
    _, failed = mem.get("meta_failed") or (None, frozenset())
    untried = set(ctx.control.planners) - {in_use} - set(failed)
    facts.add("alternative_planner" if untried else "no_planner_left")
    declared = ctx.domain.declared()
    facts |= {f for f in mem.get("meta_facts") or () if indicator(f) in declared}
    beliefs = set(mem.get("meta_beliefs") or ())
    if "unattainable" in beliefs and ctx.control.weaker_goal() is not None:
        facts.add("weaker_known")
    return frozenset(facts | beliefs)


def meta_phases() -> list[Phase]:
    from midca.cycle.meta.control import Control
    from midca.cycle.meta.evaluate import Evaluate
    from midca.cycle.meta.intend import Intend
    from midca.cycle.meta.interpret import Interpret
    from midca.cycle.meta.monitor import Monitor
    from midca.cycle.meta.plan import Plan
    return [Monitor(), Interpret(), Evaluate(), Intend(), Plan(), Control()]

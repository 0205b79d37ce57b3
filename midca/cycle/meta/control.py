"""Control: the meta plan carried out on the object level, through `ObjectControl` only."""
from __future__ import annotations

import clingo

from midca.cycle.meta import STATE_KEYS, meta_state
from midca.cycle.phase import Phase


class ObjectControl:
    """What the meta level may do to the object level, and nothing more.

    One method per operator of kb/meta/domain.pl, found by the operator's name: a new meta
    operator needs a method here and nothing else.  Each takes the operator's arguments (as
    texts) and the cycle, and changes the object level's memory."""

    def __init__(self, memory, planners: tuple[str, ...], vocabulary=None):
        self._memory, self.planners, self.vocabulary = memory, planners, vocabulary

    def planner(self) -> str:
        return self._memory.get("planner")

    def weaker_goal(self) -> tuple | None:
        """The weaker goal the object domain offers for the current goal (weaker_goal/2)."""
        current = self._memory.get("current")
        if current is None or self.vocabulary is None:
            return None
        return self.vocabulary.weaker(self._memory.get("state") or (), current)

    def perform(self, action: str, cycle: int) -> None:
        """Carry out a meta action, e.g. `replace(htn,asp)`."""
        term = clingo.parse_term(action)
        method = getattr(self, f"do_{term.name}", None)
        if method is None:
            raise ValueError(f"no control for the meta operator {term.name}")
        method(*(str(a) for a in term.arguments), cycle=cycle)

    def _forget_plan(self) -> None:
        self._memory.set("plan", [])
        self._memory.set("plan_for", None)

    # -- one method per meta operator ---------------------------------------------------------
    def do_replace(self, old: str, new: str, cycle: int) -> None:
        """Put another planner in the Plan phase; plan again with it."""
        if new not in self.planners:
            raise ValueError(f"unknown planner {new!r}; known: {', '.join(self.planners)}")
        self._memory.set("planner", new)
        self._forget_plan()

    def do_drop_goal(self, cycle: int) -> None:
        """Give up the current goal."""
        current = self._memory.get("current")
        if current is not None:
            self._memory.get("goals").drop(current, cycle, "the meta level judged it unattainable")

    def do_transform_goal(self, cycle: int) -> None:
        """Replace the current goal by the weaker one the domain offers."""
        current, weaker = self._memory.get("current"), self.weaker_goal()
        if current is not None and weaker is not None:
            self._memory.get("goals").change(current, weaker, cycle, "the meta level judged it "
                                             "unattainable; a weaker goal will do")
            self._memory.set("current", weaker)
            self._forget_plan()

    def do_set_aside(self, cycle: int) -> None:
        """Record what the object level could not explain, and take it out of the history it
        explains, so that the rest is explained without it."""
        explanations = self._memory.get("explanations")
        left = list(explanations.unexplained) if explanations else []
        if not left:
            return
        self._memory.set("unexplained", (self._memory.get("unexplained") or []) + left)
        by_cycle: dict[int, list[str]] = {}
        for c, literal in left:
            by_cycle.setdefault(c, []).append(literal)
        history = [e.without(by_cycle.get(e.cycle, ())) for e in self._memory.get("history") or []]
        self._memory.set("history", [e for e in history if e.observed])


class Control(Phase):
    """Apply each action of the meta plan to the meta state (γ of the meta domain), then do it
    to the object level; an action whose preconditions fail ends the plan."""
    name = "control"
    reads = STATE_KEYS + ("meta_plan", "meta_current", "meta_actions")
    writes = ("meta_plan", "meta_beliefs", "meta_actions")

    def run(self, mem, ctx):
        steps, goal = list(mem.get("meta_plan") or []), mem.get("meta_current")
        if not steps:
            return None
        done, out = [], {}
        while steps:
            action = steps.pop(0)
            t = ctx.domain.apply(meta_state(mem, ctx), [action])
            if not t.ok:
                out["failed"] = {"action": action, "reason": t.reason}
                steps = []
                break
            ctx.control.perform(action, ctx.cycle)
            mem.set("meta_beliefs", frozenset(b for b in mem.get("meta_beliefs") or () if b in t.state))
            mem.set("meta_actions", (mem.get("meta_actions") or []) +
                    [{"cycle": ctx.cycle, "action": action, "for": list(goal or ())}])
            done.append(action)
        mem.set("meta_plan", steps)
        out["done"] = done
        return out

"""The meta level: Monitor, Interpret, Evaluate, Intend, Plan, Control, over the object level's trace.

After each object-level phase, Monitor takes that phase's trace record (τ1)
and turns it into trace facts; Interpret checks them against the meta
level's expectations (kb/meta/expect.lp, in clingo) and explains what broke
them with the same explainer as the object level (kb/meta/explain.lp);
Intend and Plan choose and plan a meta goal with the meta domain's
operators (kb/meta/domain.pl: replace a planner, transform or drop a goal); Control carries the plan out through the
object level's control interface, the only way the meta level touches it.
"""
from __future__ import annotations

from importlib.resources import files

import clingo

from midca.domain import Domain
from midca.goals import GoalGraph
from midca.trace import Record

EXPECTATIONS = files("midca.kb") / "meta" / "expect.lp"
PURSUED_TOO_LONG = 25        # cycles on one goal before the meta level calls it stalled


class ObjectControl:
    """What the meta level may do to the object level, and nothing more."""

    def __init__(self, memory, planners: tuple[str, ...], domain=None):
        self._memory, self.planners, self.domain = memory, planners, domain

    def planner(self) -> str:
        return self._memory.get("planner")

    def replace_planner(self, new: str) -> None:
        if new not in self.planners:
            raise ValueError(f"unknown planner {new!r}; known: {', '.join(self.planners)}")
        self._memory.set("planner", new)
        self._memory.set("plan", [])            # plan again with the new one
        self._memory.set("plan_for", None)

    def drop_current_goal(self, cycle: int, reason: str) -> None:
        current = self._memory.get("current")
        if current is not None:
            self._memory.get("goals").drop(current, cycle, reason)

    def weaker_goal(self) -> tuple | None:
        """The weaker goal the object domain's weaker_goal/2 offers for the current goal."""
        current = self._memory.get("current")
        if current is None or self.domain is None:
            return None
        answers = self.domain.ask(frozenset(), "current_predicate(weaker_goal/2), "
                                  f"weaker_goal([{','.join(current)}], W)", 1)
        return tuple(answers[0]["W"]) if answers else None

    def transform_current_goal(self, cycle: int, reason: str) -> None:
        current, weaker = self._memory.get("current"), self.weaker_goal()
        if current is not None and weaker is not None:
            self._memory.get("goals").change(current, weaker, cycle, reason)
            self._memory.set("current", weaker)
            self._memory.set("plan", [])
            self._memory.set("plan_for", None)


class Expectations:
    """kb/meta/expect.lp, grounded once; each check switches the trace-fact externals."""

    def __init__(self):
        self.control = clingo.Control(["--warn=none"])
        self.control.load(str(EXPECTATIONS))
        self.control.ground([("base", [])])
        self.facts = [a.symbol.arguments[0] for a in self.control.symbolic_atoms.by_signature("fact", 1)]
        self.phases = {f.arguments[0].name for f in self.facts if f.name == "phase"}

    def anomalies(self, facts: set[str]) -> list[str]:
        for f in self.facts:
            self.control.assign_external(clingo.Function("fact", [f]), str(f) in facts)
        found: list[str] = []
        self.control.solve(on_model=lambda m: found.extend(
            f"not({s.arguments[0].arguments[0]})" if s.arguments[0].name == "neg" else str(s.arguments[0])
            for s in m.symbols(shown=True)))
        return sorted(found)


class MetaLevel:
    def __init__(self, memory, control: ObjectControl, trace):
        self.memory, self.control, self.trace = memory, control, trace
        self.domain = Domain.load("meta")
        self.expectations = Expectations()
        self.goals = GoalGraph()
        self.beliefs: set[str] = set()          # hypotheses the meta level accepted
        self.plan: list[str] = []
        self.actions: list[dict] = []
        self.pursuit = (None, 0)                # (goal, since cycle)
        self.failed = (None, set())             # (goal, the planners that reached an impasse on it)
        self.enabled = True

    # -- the meta state: trace facts about the object level's components --------------
    def state(self, record: Record | None = None) -> frozenset:
        in_use = self.control.planner()
        facts = {f"planner({p})" for p in self.control.planners} | {f"in_use({in_use})"}
        untried = set(self.control.planners) - {in_use} - self.failed[1]
        facts.add("alternative_planner" if untried else "no_planner_left")
        if record is not None and record.phase == "plan" and record.outputs.get("timed_out"):
            facts.add(f"timed_out({record.outputs.get('planner')})")
        if "unattainable" in self.beliefs and self.control.weaker_goal() is not None:
            facts.add("weaker_known")
        return frozenset(facts | self.beliefs)

    def monitor(self, record: Record) -> set[str]:
        """τ1: the trace facts of the last object-level phase."""
        facts = {f"phase({record.phase})"}
        out = record.outputs
        if record.phase == "plan" and out.get("goal") is not None:
            facts.add("goal_selected")
            goal = tuple(out["goal"])
            if goal != self.failed[0]:
                self.failed = (goal, set())
            if "plan" in out or "kept" in out:
                facts.add("plan_found")
            elif not out.get("timed_out"):              # out of time says nothing of the goal
                self.failed[1].add(out.get("planner"))
        if record.phase == "interpret" and "explained" in out:
            facts.add("discrepancy")
            if out["explained"]:
                facts.add("discrepancy_explained")
        if record.phase == "intend":
            goal = tuple(out["selected"]) if out.get("selected") else None
            if goal != self.pursuit[0]:
                self.pursuit = (goal, record.cycle)
            elif goal is not None and record.cycle - self.pursuit[1] > PURSUED_TOO_LONG:
                facts.add("pursued_long")
        return facts

    def after_phase(self, record: Record) -> None:
        """One meta cycle: Monitor, Interpret, Evaluate, Intend, Plan, Control."""
        if not self.enabled or record.phase not in self.expectations.phases:
            return
        from midca.explain import explain
        from midca.planners import Plan, plan
        cycle = record.cycle
        facts = self.monitor(record)
        anomalies = self.expectations.anomalies(facts)
        self.trace.add(cycle, "meta", "monitor", {"record": record.index}, {"facts": facts})
        if anomalies:                                          # Interpret
            observed = anomalies
            expected = [a[4:-1] for a in anomalies if a.startswith("not(")]
            result = explain(self.domain, self.state(record), expected, observed, limit=1)
            out = {"anomalies": anomalies, "explained": bool(result)}
            if result:
                best = result[0]
                self.beliefs |= {h for h, _ in best.hypotheses}
                for g in best.goals:
                    self.goals.formulate((g.goal,), g.priority, "meta explanation",
                                         f"{', '.join(h for h, _ in best.hypotheses)} explains "
                                         f"{', '.join(observed)}", cycle)
                out["explanation"] = [h for h, _ in best.hypotheses]
                out["goals"] = [g.goal for g in best.goals]
            self.trace.add(cycle, "meta", "interpret", {"facts": facts}, out)
        state = self.state(record)
        for e in self.goals.pending():                         # Evaluate
            if not self.domain.unmet(state, e.goal):
                self.goals.achieve(e.goal, cycle, "the object level no longer shows the fault")
                self.trace.add(cycle, "meta", "evaluate", {}, {"achieved": list(e.goal)})
        entry = self.goals.select(cycle)                       # Intend
        if entry is None:
            return
        if not self.plan:                                      # Plan
            result = plan(self.domain, state, entry.goal)
            self.plan = list(result.actions) if isinstance(result, Plan) else []
            self.trace.add(cycle, "meta", "plan", {"goal": entry.goal},
                           {"plan": self.plan} if self.plan else {"impasse": result.reason})
            if not self.plan:
                self.goals.drop(entry.goal, cycle, f"no meta plan: {result.reason}")
                return
        while self.plan:                                       # Control
            self.control_action(self.plan.pop(0), entry.goal, cycle)

    def control_action(self, action: str, goal, cycle: int) -> None:
        before = self.state()
        t = self.domain.apply(before, [action])
        if not t.ok:
            self.trace.add(cycle, "meta", "control", {"action": action}, {"failed": t.reason})
            self.plan = []
            return
        name = action.split("(")[0]
        if name == "replace":
            old, new = action[len("replace("):-1].split(",")
            self.control.replace_planner(new)
        elif name == "drop_goal":
            self.control.drop_current_goal(cycle, "the meta level judged it unattainable")
        elif name == "transform_goal":
            self.control.transform_current_goal(cycle, "the meta level judged it unattainable; "
                                                       "a weaker goal will do")
        self.beliefs = {b for b in self.beliefs if b in t.state}
        self.actions.append({"cycle": cycle, "action": action, "for": list(goal)})
        self.trace.add(cycle, "meta", "control", {"action": action}, {"done": True})

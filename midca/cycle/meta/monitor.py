"""Monitor: τ -> τ1, the trace facts of the object level's last phase (kb/meta/expect.lp)."""
from __future__ import annotations

import threading
from importlib.resources import files

import clingo

from midca.cycle.phase import Phase
from midca.logic import stamps

EXPECTATIONS = files("midca.kb") / "meta" / "expect.lp"


class Expectations:
    """kb/meta/expect.lp, grounded once; each check switches the trace-fact externals.

    `phases` are the object-level phases the expectations speak of (its phase_name/1)."""

    _SHARED: dict[tuple[str, str], "Expectations"] = {}

    @classmethod
    def shared(cls, path=EXPECTATIONS) -> "Expectations":
        """The one instance of this process for the file as it is now: its answers depend
        on the file and the facts alone, so the agents of a process (an experiment's runs)
        share its grounding and the answers it found (a lock keeps their checks apart)."""
        key = (str(path), stamps.digest(str(path)))
        found = cls._SHARED.get(key)
        if found is None:
            found = cls._SHARED[key] = cls(path)
        return found

    def __init__(self, path=EXPECTATIONS):
        self._lock = threading.Lock()
        self.control = clingo.Control(["--warn=none"])
        self.control.load(str(path))
        self.control.ground([("base", [])])
        facts = [a.symbol.arguments[0] for a in self.control.symbolic_atoms.by_signature("fact", 1)]
        self.externals = {str(f): clingo.Function("fact", [f]) for f in facts}
        self.phases = {f.arguments[0].name for f in facts if f.name == "phase"}
        self._true: frozenset[str] = frozenset()
        self._answers: dict[frozenset, tuple[str, ...]] = {}

    def anomalies(self, facts) -> list[str]:
        """The literals observed against expectation, given the trace facts (texts).  The
        answer depends on the facts alone, and few sets of them occur (at most one per subset
        of the externals), so each set is solved once."""
        true = frozenset(self.externals.keys() & set(facts))
        known = self._answers.get(true)
        if known is None:
            with self._lock:
                known = self._answers.get(true)
                if known is None:
                    known = self._answers[true] = self._solve(true)
        return list(known)

    def _solve(self, true: frozenset) -> tuple[str, ...]:
        from midca.explain.abduce import to_text
        for f in self._true - true:
            self.control.assign_external(self.externals[f], False)
        for f in true - self._true:
            self.control.assign_external(self.externals[f], True)
        self._true = true
        found: list[str] = []
        self.control.solve(on_model=lambda m: found.extend(
            to_text(s.arguments[0]) for s in m.symbols(shown=True)))
        return tuple(sorted(found))


class Monitor(Phase):
    """Take the last object-level record and make its trace facts; only for the phases the
    expectations speak of (otherwise the meta cycle stops here).

    It also keeps, across records, what no single record says: how long the current goal has
    gone without progress (its plan kept, that is, advancing as γ predicted) and which
    planners reached an impasse on it."""
    name = "monitor"
    reads = ("meta_pursuit", "meta_failed")
    writes = ("meta_facts", "meta_pursuit", "meta_failed")

    def run(self, mem, ctx):
        record = ctx.trace.last("object")
        if record is None or record.phase not in ctx.expectations.phases:
            return None
        facts = {f"phase({record.phase})"}
        out = record.outputs
        goal = tuple(out["goal"]) if out.get("goal") else None
        if record.phase == "plan" and goal is not None:
            facts.add("goal_selected")
            failed_on, failed = mem.get("meta_failed") or (None, frozenset())
            if goal != failed_on:
                failed_on, failed = goal, frozenset()
            if "plan" in out or "kept" in out:
                facts.add("plan_found")
            elif out.get("timed_out"):                # out of time says nothing of the goal
                facts.add(f"timed_out({out['planner']})")
            else:
                failed |= {out["planner"]}
            mem.set("meta_failed", (failed_on, failed))
            pursued, _ = mem.get("meta_pursuit") or (None, 0)
            if "kept" in out and goal == pursued:      # the plan advances: progress
                mem.set("meta_pursuit", (goal, record.cycle))
        if record.phase == "interpret" and "explained" in out:
            facts.add("discrepancy")
            if out["explained"]:
                facts.add("discrepancy_explained")
        if record.phase == "intend":
            selected = tuple(out["selected"]) if out.get("selected") else None
            pursued, since = mem.get("meta_pursuit") or (None, 0)
            if selected != pursued:
                mem.set("meta_pursuit", (selected, record.cycle))
            elif selected is not None and record.cycle - since > ctx.params["patience"]:
                facts.add("pursued_long")
        mem.set("meta_facts", frozenset(facts))
        return {"record": record.index, "facts": sorted(facts)}

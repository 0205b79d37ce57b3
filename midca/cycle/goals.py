"""The goal graph: goals with priorities and a life cycle, every change with its reason.

A goal is a tuple of literals (a conjunction).  A literal `performed(Task)`
asks for a task to be done, as an HDDL problem's task network does: the
HTN planner decomposes the goal's tasks (reaching its other literals on the
way), and the task counts as done once the plan made for it has been carried
out.  Operations: formulate, select, change (transform), achieve, drop; each
is logged with the cycle and the reason, so a user can ask why the agent
wanted what it wanted.
"""
from __future__ import annotations

from dataclasses import dataclass, field

Goal = tuple  # of literal texts

PERFORMED = "performed("


def task_goal(tasks, literals=()) -> Goal:
    """The goal of doing `tasks` (in order) and reaching `literals`."""
    return tuple(f"{PERFORMED}{t})" for t in tasks) + tuple(literals)


def split(goal: Goal) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(the tasks a goal asks to perform, its other literals)."""
    tasks = tuple(g[len(PERFORMED):-1] for g in goal if g.startswith(PERFORMED) and g.endswith(")"))
    return tasks, tuple(g for g in goal if not (g.startswith(PERFORMED) and g.endswith(")")))


@dataclass
class Entry:
    goal: Goal
    priority: int
    order: int                        # formulation order: ties go to the older goal
    source: str                       # exogenous, explanation, learned rule, meta ...
    reason: str
    status: str = "pending"           # pending, selected, achieved, dropped


@dataclass
class GoalGraph:
    """The goals of one level, with their life cycles: pending ones are ordered by priority,
    then by age (the paper's comparator), and every operation is logged with its reason."""
    entries: list[Entry] = field(default_factory=list)
    log: list[dict] = field(default_factory=list)

    def _note(self, cycle: int, op: str, goal: Goal, reason: str) -> None:
        self.log.append({"cycle": cycle, "op": op, "goal": list(goal), "reason": reason})

    def pending(self) -> list[Entry]:
        """Goals not yet achieved or dropped, most urgent first."""
        live = [e for e in self.entries if e.status in ("pending", "selected")]
        return sorted(live, key=lambda e: (-e.priority, e.order))

    def find(self, goal: Goal) -> Entry | None:
        return next((e for e in self.pending() if e.goal == goal), None)

    def formulate(self, goal: Goal, priority: int, source: str, reason: str, cycle: int) -> bool:
        """Add a goal unless it is already pending; True when it is new."""
        if self.find(goal):
            return False
        self.entries.append(Entry(goal, priority, len(self.entries), source, reason))
        self._note(cycle, "formulate", goal, f"{source}: {reason}")
        return True

    def select(self, cycle: int) -> Entry | None:
        top = self.pending()
        if not top:
            return None
        for e in top:
            if e.status == "selected" and e is not top[0]:
                e.status = "pending"
        if top[0].status != "selected":
            top[0].status = "selected"
            self._note(cycle, "select", top[0].goal, f"priority {top[0].priority}")
        return top[0]

    def achieve(self, goal: Goal, cycle: int, reason: str) -> None:
        e = self.find(goal)
        if e:
            e.status = "achieved"
            self._note(cycle, "achieve", goal, reason)

    def drop(self, goal: Goal, cycle: int, reason: str) -> None:
        e = self.find(goal)
        if e:
            e.status = "dropped"
            self._note(cycle, "drop", goal, reason)

    def change(self, old: Goal, new: Goal, cycle: int, reason: str) -> None:
        e = self.find(old)
        if e:
            e.goal = new
            self._note(cycle, "change", new, f"from {', '.join(old)}: {reason}")

    def dot(self) -> str:
        """The graph for Graphviz: goals by priority, an edge from each to the next in line."""
        lines = ["digraph goals {", "  rankdir=LR; node [shape=box];"]
        live = self.pending()
        for i, e in enumerate(live):
            label = "\\n".join(e.goal) + f"\\npriority {e.priority} ({e.source})"
            style = ", style=bold" if e.status == "selected" else ""
            lines.append(f'  g{i} [label="{label}"{style}];')
        lines += [f"  g{i} -> g{i + 1};" for i in range(len(live) - 1)]
        lines.append("}")
        return "\n".join(lines)

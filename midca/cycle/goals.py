"""The goal graph: goals with priorities and a life cycle, every change with its reason.

A goal is a tuple of literals (a conjunction).  A literal `performed(Task)`
asks for a task to be done, as an HDDL problem's task network does: the
HTN planner decomposes the goal's tasks (reaching its other literals on the
way), and the task counts as done once the plan made for it has been carried
out.  Operations: formulate, select, change (transform), achieve, drop; each
is logged with the cycle and the reason, so a user can ask why the agent
wanted what it wanted.

A long run formulates goals without end, so a graph keeps only what is live: a goal
achieved or dropped leaves it (every operation is counted in `counts`), and its log keeps
the last `LOG_KEPT` operations (`left_out` says how many older ones it let go).
"""
from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass, field

Goal = tuple  # of literal texts

PERFORMED = "performed("
LOG_KEPT = 1_000          # the operations a goal graph's log keeps: the last ones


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
    """The live goals of one level, with their life cycles: pending ones are ordered by
    priority, then by age (the paper's comparator), and every operation is logged with its
    reason.  `entries` are the goals pending or selected; `counts` the operations of the
    whole run by name (formulate, select, change, achieve, drop); `log` the last `log_kept`."""
    entries: list[Entry] = field(default_factory=list)
    log_kept: int = LOG_KEPT
    counts: Counter = field(default_factory=Counter)

    def __post_init__(self):
        self.log: deque[dict] = deque(maxlen=self.log_kept)

    @property
    def left_out(self) -> int:
        """How many operations, the oldest, the log no longer holds."""
        return sum(self.counts.values()) - len(self.log)

    def _note(self, cycle: int, op: str, goal: Goal, reason: str) -> None:
        self.counts[op] += 1
        self.log.append({"cycle": cycle, "op": op, "goal": list(goal), "reason": reason})

    def _retire(self, e: Entry, status: str) -> None:
        """An achieved or dropped goal leaves the graph."""
        e.status = status
        self.entries = [x for x in self.entries if x is not e]

    def pending(self) -> list[Entry]:
        """Goals not yet achieved or dropped, most urgent first."""
        return sorted(self.entries, key=lambda e: (-e.priority, e.order))

    def find(self, goal: Goal) -> Entry | None:
        """The most urgent live entry of `goal`, if any."""
        return min((e for e in self.entries if e.goal == goal), key=lambda e: (-e.priority, e.order),
                   default=None)

    def formulate(self, goal: Goal, priority: int, source: str, reason: str, cycle: int) -> bool:
        """Add a goal unless it is already pending; True when it is new."""
        if self.find(goal):
            return False
        self.entries.append(Entry(goal, priority, self.counts["formulate"], source, reason))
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
            self._retire(e, "achieved")
            self._note(cycle, "achieve", goal, reason)

    def drop(self, goal: Goal, cycle: int, reason: str) -> None:
        e = self.find(goal)
        if e:
            self._retire(e, "dropped")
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

"""`midca console`: step the agent a phase at a time and look into it.

A line session (`midca.ui.session`), like the explanation shell: every command is a
method `do_<name>(arg) -> text`, so a test drives the console line by line as a
person does.  An empty line runs the next phase.
"""
from __future__ import annotations

import json
from pathlib import Path

from midca.cycle.agent import Agent
from midca.cycle.trace import plain
from midca.ui.session import Session, split_atoms
from midca.ui.show import draw_stacks


class Console(Session):
    """An agent stepped by hand, with commands to look at and change what it works on."""
    banner = "midca console: Enter runs the next phase; type help for the commands"
    doc_header = "commands (Enter alone runs the next phase):"

    def __init__(self, agent: Agent, stdin=None, stdout=None):
        super().__init__(stdin=stdin, stdout=stdout)
        self.agent = agent

    def prompt_text(self) -> str:
        return f"[cycle {self.agent.cycle}] "

    def emptyline(self) -> str:
        """An empty line (Enter) runs the next phase and answers with its outputs."""
        name, outputs = self.agent.step()
        return f"cycle {self.agent.cycle} {name}: {json.dumps(plain(outputs))}"

    def do_skip(self, args):
        """skip [N]: run N whole cycles (default 1)."""
        try:
            n = int(args or 1)
        except ValueError:
            return f"skip N: N must be a whole number, not {args!r}"
        if n < 1:
            return "skip N: N must be at least 1"
        for _ in range(n):
            self.agent.run_cycle()
        return f"cycle {self.agent.cycle}: {counts(self.agent.summary())}"

    def do_show(self, _):
        """show: the world as the domain draws it, and the rest of what holds in it."""
        return "\n".join(picture(self.agent.domain, self.agent.world.observe()))

    def do_memory(self, args):
        """memory [KEY]: the agent's memory, or one key of it."""
        memory = self.agent.memory
        if args:
            if args not in memory.keys:
                return f"unknown memory key {args!r}; known: {', '.join(sorted(memory.keys))}"
            value = memory.get(args)
            return f"{args} = {json.dumps(plain(_printable(value)))}"
        return "\n".join(f"{k:<15} {memory.keys[k].partition:<10} {json.dumps(plain(_printable(memory.get(k))))[:90]}"
                         for k in sorted(memory.keys))

    def do_trace(self, args):
        """trace [N]: the last N trace records (default 10)."""
        try:
            n = int(args or 10)
        except ValueError:
            return f"trace N: N must be a whole number, not {args!r}"
        return "\n".join(f"#{r.index} cycle {r.cycle} {r.level} {r.phase}: {json.dumps(r.outputs)}"
                         for r in self.agent.trace.tail(n)) or "(no trace yet)"

    def do_goals(self, args):
        """goals [--dot FILE]: the pending goals as text, or the goal graph for Graphviz."""
        graph = self.agent.memory.get("goals")
        if args.startswith("--dot"):
            path = args[len("--dot"):].strip()
            if not path:
                return "goals --dot FILE: say which file"
            Path(path).write_text(graph.dot() + "\n")
            return f"wrote {path}"
        lines = [f"{e.status:<9} priority {e.priority}  {', '.join(e.goal)}   ({e.source}: {e.reason})"
                 for e in graph.pending()]
        return "\n".join(lines) or "no pending goals"

    def do_change(self, args):
        """change +ATOM -ATOM ...: change the world (add or remove atoms)."""
        atoms = split_atoms(args)
        if not atoms or any(a[0] not in "+-" or len(a) < 2 for a in atoms):
            return "change +ATOM -ATOM ...: each atom with + (add) or - (remove)"
        bad = self.agent.domain.bad_literals([a[1:] for a in atoms])
        if bad:
            return "\n".join(bad)
        self.agent.world.change(add=[a[1:] for a in atoms if a[0] == "+"],
                                remove=[a[1:] for a in atoms if a[0] == "-"])
        return f"changed the world: {' '.join(atoms)}"

    def do_meta(self, args):
        """meta on|off: switch the meta level."""
        if args not in ("on", "off"):
            return "meta on|off"
        self.agent.meta = args == "on"
        return f"meta level {args}"

    def do_explain(self, _):
        """explain: why the agent formulated its latest goal."""
        log = [g for g in self.agent.memory.get("goals").log if g["op"] == "formulate"]
        if not log:
            return "no goal formulated yet"
        g = log[-1]
        return f"cycle {g['cycle']}: formulated {', '.join(g['goal'])} because {g['reason']}"


def counts(summary: dict) -> str:
    """The score and the domain's counters of a summary, in one line."""
    return ", ".join([f"score {summary['score']:g}"] + [f"{n} {summary[n]}" for n in summary["counters"]])


def picture(domain, state) -> list[str]:
    """The state as the domain draws it (picture/1, or stacks/1 drawn here), then the atoms
    the drawing does not show."""
    lines, rest = domain.picture(state)
    if not lines:
        stacks = domain.stacks(state)
        lines = draw_stacks(stacks) if stacks is not None else []
    return lines + (["also: " + ", ".join(rest)] if rest else [])


def _printable(value):
    from midca.cycle.goals import GoalGraph
    from midca.explain import Explanations
    if isinstance(value, GoalGraph):
        return [{"goal": e.goal, "priority": e.priority, "status": e.status} for e in value.entries]
    if isinstance(value, Explanations):
        return value.as_dict()
    return value

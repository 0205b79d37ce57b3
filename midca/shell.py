"""`midca explain DOMAIN -i`: an interactive shell for authors of explanation patterns.

Every command is a method `do_<name>(args) -> text`, so a test can drive the
shell line by line (`handle`) exactly as a person at the terminal does; midca.repl reads the lines.
A bad line gets one line of answer and the shell stays up; a reload that
finds errors keeps the last good knowledge base.
"""
from __future__ import annotations

import re
import sys

from midca import explain as explainer
from midca.logic.domain import Domain, Problem
from midca.errors import KbError
from midca.explain.text import render
from midca.repl import dispatch, serve

HELP = """\
commands (atoms as in Prolog, negation as not(Atom)):
  state                 show the state            +ATOM / -ATOM   add / remove an atom
  load FILE             take the state (init/1) and history (discrepancy/2) of a file
  expect [ATOM ...]     set (or show) what was expected
  observe [ATOM ...]    set (or show) what was observed
  explain               explain the observations (and the loaded history), best first
  why ATOM              explain ATOM alone
  goals                 the goals the current explanations call for
  patterns              the causal rules of the domain's pattern files
  abducibles            what may be assumed, at what cost
  reload                read the domain's files again (a broken file keeps the old ones)
  forget                drop the expectations, observations and history
  help, quit"""


def split_atoms(text: str) -> list[str]:
    """Atoms separated by spaces (or commas) outside parentheses."""
    atoms, depth, current = [], 0, ""
    for ch in text:
        if ch in " \t," and depth == 0:
            if current:
                atoms.append(current)
            current = ""
            continue
        depth += (ch == "(") - (ch == ")")
        current += ch
    if current:
        atoms.append(current)
    return atoms


class ExplainShell:
    def __init__(self, domain: Domain, state=(), expected=(), observed=(), history=()):
        self.domain = domain
        self.state = set(state)
        self.expected = list(expected)
        self.observed = list(observed)
        self.history = list(history)

    # -- the loop ------------------------------------------------------------
    def handle(self, line: str) -> str | None:
        """The answer to one line; None to quit."""
        line = line.strip()
        if not line or line.startswith("%"):
            return ""
        if line[0] in "+-":
            return self.change(line[0], line[1:])
        try:
            return dispatch(self, line)
        except KbError as e:
            return "\n".join(str(f).lstrip(": ") for f in e.findings)

    def run(self, stdin=sys.stdin, stdout=sys.stdout) -> int:
        return serve(self.handle, lambda: f"{self.domain.name}> ",
                     f"midca explain: {self.domain.name}; type help for the commands",
                     self.complete, stdin, stdout)

    # -- completion ------------------------------------------------------------
    def words(self) -> list[str]:
        """What completion offers: commands, predicate names, object names."""
        commands = self.commands()
        predicates = [p.split("/")[0] for p in self.domain.describe()["predicates"]]
        objects = set()
        for atom in self.state:
            objects.update(re.findall(r"[(,]\s*([a-z]\w*)", atom))
        return sorted(set(commands) | set(predicates) | objects | {"not"})

    def complete(self, text: str, n: int, first: bool = False) -> str | None:
        """The n-th completion of `text`; a command (the first word) comes with its space."""
        words = self.commands() if first else self.words()
        matches = [w + " " if first else w for w in words if w.startswith(text)]
        return matches[n] if n < len(matches) else None

    def commands(self) -> list[str]:
        return sorted([m[3:] for m in dir(self) if m.startswith("do_")] + ["quit"])

    # -- commands ------------------------------------------------------------
    def do_help(self, _args: str) -> str:
        return HELP

    def change(self, sign: str, args: str) -> str:
        atoms = split_atoms(args)
        if not atoms:
            return f"{sign}ATOM: say which atom"
        bad = self.domain.bad_literals(atoms)
        bad += [f"{a}: the state holds atoms; a negation belongs to observe"
                for a in atoms if a.startswith("not(")]
        if bad:
            return "\n".join(bad)
        for a in atoms:
            (self.state.add if sign == "+" else self.state.discard)(a)
        return f"{'added' if sign == '+' else 'removed'} {', '.join(atoms)}"

    def do_state(self, _args: str) -> str:
        return "\n".join(sorted(self.state)) or "(the state is empty)"

    def do_load(self, args: str) -> str:
        if not args:
            return "load FILE: say which file"
        problem = Problem.load(args, need_init=False)
        if problem.init:
            self.state = set(problem.init)
        self.history = list(problem.history)
        return f"loaded {args}: {len(self.state)} atoms, {len(self.history)} earlier discrepancies"

    def _literals(self, args: str, kind: str, current: list) -> tuple[list, str]:
        atoms = split_atoms(args)
        if not atoms:
            return current, f"{kind}: " + (", ".join(current) or "nothing")
        bad = self.domain.bad_literals(atoms)
        if bad:
            return current, "\n".join(bad)
        return atoms, f"{kind}: {', '.join(atoms)}"

    def do_expect(self, args: str) -> str:
        self.expected, answer = self._literals(args, "expected", self.expected)
        return answer

    def do_observe(self, args: str) -> str:
        self.observed, answer = self._literals(args, "observed", self.observed)
        return answer

    def do_forget(self, _args: str) -> str:
        self.expected, self.observed, self.history = [], [], []
        return "no expectations, observations or history"

    def _explain(self, observed) -> explainer.Explanations:
        return explainer.explain(self.domain, self.state, self.expected, observed, self.history,
                                 limit=20)

    def do_explain(self, _args: str) -> str:
        if not self.observed and not self.history:
            return "nothing observed: say what with observe ATOM ..."
        return "\n".join(render(self._explain(self.observed)))

    def do_why(self, args: str) -> str:
        atoms = split_atoms(args)
        if len(atoms) != 1:
            return "why ATOM: say which one atom"
        bad = self.domain.bad_literals(atoms)
        return "\n".join(bad) if bad else "\n".join(render(
            explainer.explain(self.domain, self.state, self.expected, atoms, limit=20)))

    def do_goals(self, _args: str) -> str:
        if not self.observed and not self.history:
            return "nothing observed, so no goals"
        result = self._explain(self.observed)
        if not result:
            return "no explanation, so no goals"
        lines = []
        for i, e in enumerate(result, 1):
            goals = ", ".join(f"{g.goal} (priority {g.priority})" for g in e.goals) or "none"
            lines.append(f"{i}. cost {e.cost}: {goals}")
        return "\n".join(lines)

    def do_patterns(self, _args: str) -> str:
        rows = explainer.patterns(self.domain, ("cause", "if", "requires", "symptom", "counter"))
        return "\n".join(f"{where}: {text}" for where, text in rows) or "no pattern files (*.lp)"

    def do_abducibles(self, _args: str) -> str:
        rows = explainer.patterns(self.domain, ("abducible",))
        return "\n".join(f"{where}: {text}" for where, text in rows) or "no abducibles"

    def do_reload(self, _args: str) -> str:
        try:
            new = self.domain.reload()
        except KbError as e:
            return "\n".join([str(f).lstrip(": ") for f in e.findings]
                             + ["kept the last good knowledge base"])
        explainer.forget(self.domain)
        self.domain = new
        return f"reloaded {new.folder}"

"""`midca explain DOMAIN -i`: an interactive shell for authors of explanation patterns.

A line session (`midca.ui.session`): every command is a method `do_<name>(arg) -> text`,
so a test drives the shell line by line (`handle`) exactly as a person at the terminal
does.  A reload that finds errors keeps the last good knowledge base.
"""
from __future__ import annotations

import re

from midca import explain as explainer
from midca.logic.domain import Domain, Problem
from midca.errors import KbError
from midca.explain.text import render
from midca.logic.literals import Literal
from midca.ui.session import Session, split_atoms


class ExplainShell(Session):
    """The state, expectations, observations and history an author explains, and the
    domain whose patterns explain them."""
    doc_header = ("commands (atoms as in Prolog, negation as not(Atom); "
                  "+ATOM and -ATOM add and remove atoms):")

    def __init__(self, domain: Domain, state=(), expected=(), observed=(), history=(),
                 stdin=None, stdout=None):
        super().__init__(stdin=stdin, stdout=stdout)
        self.domain = domain
        self.state = set(state)
        self.expected = list(expected)
        self.observed = list(observed)
        self.history = list(history)
        self.banner = f"midca explain: {domain.name}; type help for the commands"

    def prompt_text(self) -> str:
        return f"{self.domain.name}> "

    def precmd(self, line: str) -> str:
        """A comment (%) is no command; +ATOM and -ATOM are short for add and remove."""
        line = super().precmd(line)
        if line.startswith("%"):
            return ""
        if line.startswith(("+", "-")):
            return ("add " if line[0] == "+" else "remove ") + line[1:]
        return line

    # -- completion ------------------------------------------------------------
    def words(self) -> list[str]:
        """What completion offers after the command: commands, predicate names, object names."""
        predicates = [p.split("/")[0] for p in self.domain.describe()["predicates"]]
        objects = set()
        for atom in self.state:
            objects.update(re.findall(r"[(,]\s*([a-z]\w*)", atom))
        return sorted(set(self.commands()) | set(predicates) | objects | {"not"})

    def completedefault(self, text: str, line: str, begidx: int, endidx: int) -> list[str]:
        return [w for w in self.words() if w.startswith(text)]

    # -- commands ------------------------------------------------------------
    def do_state(self, _args: str) -> str:
        """state: show the state."""
        return "\n".join(sorted(self.state)) or "(the state is empty)"

    def do_add(self, args: str) -> str:
        """add ATOM ...: add atoms to the state (+ATOM says the same)."""
        return self._change(args, self.state.add, "added")

    def do_remove(self, args: str) -> str:
        """remove ATOM ...: remove atoms from the state (-ATOM says the same)."""
        return self._change(args, self.state.discard, "removed")

    def _change(self, args: str, change, done: str) -> str:
        atoms = split_atoms(args)
        if not atoms:
            return "+ATOM or -ATOM: say which atom"
        bad = self.domain.bad_literals(atoms)
        bad += [f"{a}: the state holds atoms; a negation belongs to observe"
                for a in atoms if not Literal(a).positive]
        if bad:
            return "\n".join(bad)
        for a in atoms:
            change(a)
        return f"{done} {', '.join(atoms)}"

    def do_load(self, args: str) -> str:
        """load FILE: take the state (init/1) and the history (discrepancy/3) of a file."""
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
        """expect [ATOM ...]: set (or show) what was expected."""
        self.expected, answer = self._literals(args, "expected", self.expected)
        return answer

    def do_observe(self, args: str) -> str:
        """observe [ATOM ...]: set (or show) what was observed."""
        self.observed, answer = self._literals(args, "observed", self.observed)
        return answer

    def _explain(self, observed) -> explainer.Explanations:
        return explainer.explain(self.domain, explainer.history(self.state, self.expected, observed,
                                                                self.history),
                                 limit=20)

    def do_explain(self, _args: str) -> str:
        """explain: explain the observations (and the loaded history), best first."""
        if not self.observed and not self.history:
            return "nothing observed: say what with observe ATOM ..."
        return "\n".join(render(self._explain(self.observed)))

    def do_why(self, args: str) -> str:
        """why ATOM: explain ATOM alone."""
        atoms = split_atoms(args)
        if len(atoms) != 1:
            return "why ATOM: say which one atom"
        bad = self.domain.bad_literals(atoms)
        return "\n".join(bad) if bad else "\n".join(render(
            explainer.explain_now(self.domain, self.state, self.expected, atoms, limit=20)))

    def do_goals(self, _args: str) -> str:
        """goals: the goals the current explanations call for."""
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
        """patterns: the causal rules of the domain's pattern files."""
        rows = explainer.patterns(self.domain, ("cause", "if", "requires", "symptom", "counter"))
        return "\n".join(f"{where}: {text}" for where, text in rows) or "no pattern files (*.lp)"

    def do_events(self, _args: str) -> str:
        """events: the domain's events (event/4), the causes that patterns make abducible."""
        from midca.errors import shown_path
        from midca.logic import prolog
        rows = prolog.once("kb_events(M, Es)", M=self.domain.module)["Es"]
        return "\n".join(f"{shown_path(e['file'])}:{e['line']}: {e['name']} adds "
                         f"{', '.join(e['adds']) or 'nothing'}, deletes {', '.join(e['dels']) or 'nothing'}"
                         for e in rows) or "the domain has no events"

    def do_abducibles(self, _args: str) -> str:
        """abducibles: what may be assumed, at what cost."""
        rows = explainer.patterns(self.domain, ("abducible",))
        return "\n".join(f"{where}: {text}" for where, text in rows) or "no abducibles"

    def do_reload(self, _args: str) -> str:
        """reload: read the domain's files again (a broken file keeps the old ones)."""
        try:
            new = self.domain.reload()
        except KbError as e:
            return f"{e}\nkept the last good knowledge base"
        self.domain = new
        return f"reloaded {new.folder}"

    def do_forget(self, _args: str) -> str:
        """forget: drop the expectations, observations and history."""
        self.expected, self.observed, self.history = [], [], []
        return "no expectations, observations or history"

"""Domains and problems: logic files loaded into SWI-Prolog, errors as `file:line: message`.

A domain is a folder under `kb/domains/` (or any folder) of Prolog files in
the vocabulary of `kb/README.md`, and optionally ASP files.  `Domain.load`
reads it into a Prolog module of its own; a state is a set of ground atoms,
exchanged with Prolog as text in canonical Prolog syntax (`p(a,b)`).
"""
from __future__ import annotations

import functools
import hashlib
import os
from contextlib import contextmanager
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import ClassVar, Iterable

from midca.logic import asp_check, prolog, stamps
from midca.errors import Finding, KbError, UnknownDomain

State = frozenset  # of atom texts, e.g. frozenset({"at(p1,hall)", "free_hands"})


@functools.cache
def domains_root() -> Path:
    """The folder of the domains that ship with midca (where the package is: fixed for
    the process)."""
    return Path(str(files("midca.kb"))) / "domains"


META = "meta"   # the meta level's knowledge: kb/meta/, loaded like a domain


def shipped_domains() -> dict[str, Path]:
    """The domain folders that ship with midca, by name: the domains under kb/domains/,
    the scenarios under kb/scenarios/ (domains set up to show one behaviour, such as
    broken-planner) and `meta`, the meta level's knowledge in kb/meta/."""
    kb = domains_root().parent
    found = {name: root / name for root in (kb / "domains", kb / "scenarios")
             for name in stamps.subfolders(root) if not name.startswith(("_", "."))}
    return {**found, META: kb / META}


def known_domains() -> list[str]:
    return sorted(shipped_domains())


def resolve_domain(spec: str | os.PathLike) -> Path:
    """A domain folder from a path, or from the name of a domain, scenario or `meta` that
    ships with midca: the one resolver of `--domain` (and of its other name `--scenario`)."""
    path = Path(spec)
    if path.is_dir():
        return path.resolve()
    shipped = shipped_domains()
    if str(spec) in shipped:
        return shipped[str(spec)]
    raise UnknownDomain(f"unknown domain {str(spec)!r}: not a folder, and not one of "
                        f"{', '.join(sorted(shipped))}")


TRUST = "MIDCA_TRUST"      # set to 1 by `midca --trust`; inherited by midca's child processes


def trusting() -> bool:
    """Whether the user trusts the domains midca loads (`midca --trust`)."""
    return os.environ.get(TRUST) == "1"


# Answers that depend only on a domain's files, the parameters its rules read and the
# question (γ, the unmet literals of a goal, a plan), kept for the domains that ask to
# `remember`: an agent asks the same of the same states again and again, within a run and
# across the runs of an experiment in one process.  Each is kept with the names and values
# of the parameters its rules read while answering (agent_reads_end/3): with those the
# same, the rules take the same path to the same answer, whatever the other parameters
# are (a plan does not change with the chance of an event), so an experiment's runs with
# other values of its parameter share it.  Forgotten all at once when full (deterministic).
_ANSWERS: dict = {}
ANSWERS_KEPT = 20_000      # at most a few MB (a long run asks new questions every cycle)
_DEFAULT = ("not set since the domain was loaded",)     # the value of a parameter not set


def _frozen(question: tuple) -> tuple:
    """A question as a key: its sets as frozensets, its other collections as tuples."""
    return tuple(frozenset(x) if isinstance(x, (set, frozenset)) else
                 tuple(x) if isinstance(x, (list, tuple)) else x for x in question)


def _fingerprint(paths: Iterable[str | Path], trusted: bool) -> str:
    """What a loaded domain's answers depend on: its files' contents, and trust."""
    return _files_digest(paths, b"trusted" if trusted else b"sandboxed")


# Loaded modules of untrusted domains, emptied (kb_idle/2), by fingerprint: loading the
# same files again takes one instead of reading and compiling them (5 to 10 ms), as an
# experiment's runs each load their domain.  A module whose dynamic predicates changed
# beyond its state, or whose files (included ones too) changed since, is not kept.
_IDLE: dict[str, list[tuple[str, tuple[str, ...], str, list[Finding]]]] = {}
IDLE_KEPT = 8              # modules at most, the oldest unloaded first


def _files_digest(paths: Iterable[str | Path], salt: bytes = b"") -> str:
    """One digest of the files' paths and contents (stamps.digest: not read again while
    unchanged)."""
    h = hashlib.sha1(salt)
    for path in paths:
        h.update(str(path).encode() + b"\0" + stamps.digest(path).encode() + b"\0")
    return h.hexdigest()


def _keep_idle(module: str, fingerprint: str, findings: list[Finding]) -> bool:
    if not fingerprint or any(f.severity == "error" for f in findings):
        return False
    r = prolog.query_once("kb_idle(M, Fs)", {"M": module})
    if r.get("truth") is not True:
        return False
    files = tuple(r["Fs"])
    _IDLE.setdefault(fingerprint, []).append((module, files, _files_digest(files), findings))
    while sum(len(v) for v in _IDLE.values()) > IDLE_KEPT:
        oldest = next(iter(_IDLE))
        prolog.once("kb_unload(M)", M=_IDLE[oldest].pop(0)[0])
        if not _IDLE[oldest]:
            del _IDLE[oldest]
    return True


def _take_idle(fingerprint: str) -> tuple[str, list[Finding]] | None:
    """A kept module loaded from the same files, or None."""
    while _IDLE.get(fingerprint):
        module, files, digest, findings = _IDLE[fingerprint].pop()
        if not _IDLE[fingerprint]:
            del _IDLE[fingerprint]
        if _files_digest(files) == digest:
            return module, list(findings)
        prolog.once("kb_unload(M)", M=module)
    return None


def joined(state: Iterable[str]) -> str:
    """A state as one Prolog list text: read in one go, four times faster than atom by atom."""
    return "[" + ",".join(state) + "]"


def lines(actions: Iterable[str]) -> str | list[str]:
    """Actions as one text, an action a line, which kb_apply/4 reads in one go (and does not
    read at all when it is the plan the HTN planner just gave); a list if one holds a newline."""
    actions = list(actions)
    if any("\n" in a for a in actions):
        return actions
    return "".join(a + "\n" for a in actions)


def _atoms(state) -> frozenset:
    """A state from Prolog: one text, an atom a line (kb_apply/4), or a list of texts."""
    if isinstance(state, str):
        return frozenset(state.split("\n")[:-1])
    return frozenset(state)


def _transition(r: dict) -> "Transition":
    if r["ok"] == "true":
        return Transition(True, _atoms(r["state"]))
    return Transition(False, _atoms(r["state"]), r["step"], r["action"], r["reason"])


def _findings(dicts) -> list[Finding]:
    return [Finding(str(d["file"]), int(d["line"]), str(d["message"]), str(d["severity"]))
            for d in dicts]


@dataclass
class Domain:
    """A loaded domain: its folder, its Prolog module and what loading found."""
    name: str
    folder: Path
    module: str
    findings: list[Finding] = field(default_factory=list)
    cache: dict = field(default_factory=dict, compare=False, repr=False)   # what others derive once
    fingerprint: str = ""           # its files and trust, for remembered answers
    settings: dict = field(default_factory=dict, compare=False)   # parameters set since loading
    remember: bool = False          # keep answers to pure questions (see recall)
    _reads: int = field(default=0, compare=False, repr=False)   # recall's open _reading()s
    # Whether this process asks the same questions under other values of the parameters
    # (an experiment's worker): then recall notes the parameters each answer read, two
    # calls into Prolog an answer, so that runs with other values share it; else an answer
    # is kept for the settings it was given under.
    parameters_vary: ClassVar[bool] = False

    @classmethod
    def load(cls, spec: str | os.PathLike, strict: bool = True, trust: bool | None = None) -> "Domain":
        """Load a domain; with `strict`, raise KbError when any file has an error.

        A domain is someone else's code: unless `trust` (default: whether the user said so,
        `midca --trust`), loading it runs none of its code and its rules may not reach
        outside midca (kb/README.md, "Trust")."""
        folder = resolve_domain(spec)
        pl_files = sorted(str(p) for p in folder.glob("*.pl"))
        if not pl_files:
            raise KbError(f"{folder}: no Prolog files (*.pl): not a domain folder")
        trusted = trusting() if trust is None else trust
        patterns = sorted(folder.glob("*.lp"))
        fingerprint = _fingerprint(pl_files + patterns, trusted)
        idle = _take_idle(fingerprint)
        if idle is not None:
            module, found = idle
        else:
            r = prolog.once("kb_load(N, Fs, [trust(T)], M, Found)", N=folder.name, Fs=pl_files,
                            T="true" if trusted else "false")
            module, found = r["M"], sorted(_findings(r["Found"]) + asp_check.check_files(patterns))
        domain = cls(folder.name, folder, module, found, fingerprint=fingerprint)
        if strict and domain.errors:
            domain.unload()
            raise KbError(domain.errors)
        prolog.once("agent_init_parameters(M)", M=domain.module)
        return domain

    def unload(self) -> None:
        """Forget the domain's Prolog module (the Domain is of no use after).  The module of
        a domain not trusted is kept, emptied, for the next load of the same files."""
        module, self.module = self.module, ""
        if module and not _keep_idle(module, self.fingerprint, self.findings):
            prolog.once("kb_unload(M)", M=module)

    @property
    def errors(self) -> list[Finding]:
        return [f for f in self.findings if f.severity == "error"]

    def reload(self) -> "Domain":
        """A fresh load of the same folder (the old module is kept if the new one fails)."""
        new = Domain.load(self.folder)
        self.unload()
        return new

    def describe(self) -> dict:
        """The domain's declared predicates, operators and compound tasks."""
        d = prolog.once("kb_describe(M, D)", M=self.module)["D"]
        return {k: list(v) for k, v in d.items()}

    def declared(self) -> frozenset:
        """name/arity of the predicates and types a state of the domain may hold."""
        if "declared" not in self.cache:
            self.cache["declared"] = frozenset(self.describe()["predicates"])
        return self.cache["declared"]

    def changing_predicates(self) -> list[str]:
        """name/arity of the predicates some operator or event adds or deletes."""
        return prolog.once("changing_predicates(M, _Ps), maplist(term_text, _Ps, Ts)",
                           M=self.module)["Ts"]

    def event_predicates(self) -> list[str]:
        """name/arity of the changing predicates that some event reads or changes."""
        return prolog.once("event_predicates(M, _Ps), maplist(term_text, _Ps, Ts)",
                           M=self.module)["Ts"]

    def ground_events(self, state: Iterable[str]) -> list[dict]:
        """The ground instances of the domain's events reachable from `state` (through its
        operators and events), each a dict: name, pre, pre_not, del, add."""
        self.set_state(state)
        r = prolog.once("ground_events(M, _R), (_R = events(Es) -> E = [] ; _R = error(E), Es = [])",
                        M=self.module)
        if r["E"]:
            raise KbError(f"domain {self.name}: {r['E']}")
        return r["Es"]

    def events_for(self, state: Iterable[str], literals: Iterable[str]) -> list[dict]:
        """The ground instances of the domain's events that could bring about one of
        `literals` (add an atom, or delete one for not(Atom)) with their preconditions met in
        `state`, each a dict as ground_events gives them."""
        self.set_state(state)
        r = prolog.once("ground_events_for(M, Ls, _R), (_R = events(Es) -> E = [] ; _R = error(E), Es = [])",
                        M=self.module, Ls=list(literals))
        if r["E"]:
            raise KbError(f"domain {self.name}: {r['E']}")
        return r["Es"]

    def generate(self, size: int, seed: int = 0) -> str:
        """A random problem file of the given size from the domain's generate/3."""
        try:
            r = prolog.once("kb_generate(M, N, S, R)", M=self.module, N=size, S=seed)["R"]
        except prolog.QueryError as e:    # no generate/3, or it failed or raised
            raise KbError(f"domain {self.name}: {e}") from None
        return r["text"]

    def recall(self, question: tuple, answer, keep=lambda value: True):
        """answer(), or what it gave before for the same question (a hashable tuple) of a
        domain with the same files and the same values of the parameters its rules read
        then, when the domain is to `remember`.  Only for answers that depend on nothing
        else; `keep(value)` says whether this one does (a search stopped by its time limit
        does not)."""
        if not self.remember:
            return answer()
        key = (self.fingerprint, _frozen(question))
        kept = _ANSWERS.get(key, ())
        for names, values, value in kept:
            if self._values(names) == values:
                return value
        if not Domain.parameters_vary:
            value, read = answer(), _Read(None)           # kept for these settings only
        else:
            with self._reading() as read:
                value = answer()
        if not keep(value):
            return value
        if len(_ANSWERS) >= ANSWERS_KEPT:
            _ANSWERS.clear()
            kept = ()
        _ANSWERS[key] = (*kept, (read.names, self._values(read.names), value))
        return value

    def _values(self, names: tuple[str, ...] | None) -> tuple:
        """The values of the parameters `names` (None: all), as set since loading."""
        if names is None:
            return tuple(sorted(self.settings.items()))
        return tuple(self.settings.get(n, _DEFAULT) for n in names)

    @contextmanager
    def _reading(self):
        """Note the parameters the domain's rules read (`.names` after: sorted, or None for
        any); nested, the inner ones note what the outermost noted so far (more than they
        read: an answer is then kept for fewer settings, never for a wrong one)."""
        read = _Read()
        if self._reads == 0:
            prolog.once("agent_reads_begin(M)", M=self.module)
        self._reads += 1
        try:
            yield read
        finally:
            self._reads -= 1
            names = prolog.once("agent_reads_end(M, S, Ns)", M=self.module,
                                S="true" if self._reads == 0 else "false")["Ns"]
            read.names = None if "*" in names else tuple(sorted(names))

    # -- state ---------------------------------------------------------------
    def set_state(self, state: Iterable[str], goal: Iterable[str] = ()) -> None:
        """Make `state` the module's current state and `goal` its goal/1 facts.  Each is read
        as one text (the state's is remembered: the same text again is not read again); when
        that fails, atom by atom, to say which atoms are bad."""
        atoms, literals = list(state), list(goal)
        bad = prolog.once("kb_set_state(M, S, N, E)", M=self.module, S=joined(atoms), N=len(atoms))["E"]
        if bad:
            bad = prolog.once("kb_set_state(M, S, E)", M=self.module, S=atoms)["E"]
        bad_goal = prolog.once("kb_set_goal(M, G, N, E)", M=self.module, G=joined(literals), N=len(literals))["E"]
        if bad_goal:
            bad_goal = prolog.once("kb_set_goal(M, G, E)", M=self.module, G=literals)["E"]
        bad += bad_goal
        if bad:
            raise KbError([Finding("", 0, f"bad atom {_short(text)}: {why}") for text, why in bad])

    def check_types(self, problem: "Problem") -> None:
        """Every object a problem's atoms use in a typed place has a type fact (`room(r1)`
        for `at(p,r1)`), else a KbError names them: planned for without them, the problem
        would get a plan that checking it then refuses."""
        self.set_state(problem.init)               # remembered: planning it costs nothing more
        missing = prolog.once("kb_untyped(M, X)", M=self.module)["X"]
        if missing:
            raise KbError([Finding(str(problem.file), 0, "objects without their type facts in init/1: "
                                   + "; ".join(missing))])

    def bad_literals(self, literals: Iterable[str]) -> list[str]:
        """One line for each literal (atom or not(Atom)) that is no ground atom of a declared predicate."""
        bad = prolog.once("kb_check_atoms(M, Ls, E)", M=self.module, Ls=list(literals))["E"]
        return [f"bad atom {_short(text)}: {why}" for text, why in bad]

    def state(self) -> State:
        """The module's current state (what the last query over a state left in it)."""
        return frozenset(prolog.once("kb_state(M, S)", M=self.module)["S"])

    def apply(self, state: Iterable[str], actions: Iterable[str]) -> "Transition":
        """γ: apply actions in order with the domain's operators."""
        return self.recall(("apply", state, actions), lambda: self._apply(state, actions))

    def ask_rules(self, query: str, must: bool = True, **inputs) -> dict | None:
        """The first answer of a query about this domain (M) that runs the domain's own rules
        (None when there is none and `must` is false): an error raised in them, or a rule
        stopped at its limit (limits.pl), is a KbError naming the domain and the rule."""
        try:
            r = prolog.query_once(query, {"M": self.module, **inputs})
        except prolog.QueryError as e:
            raise KbError(f"domain {self.name}: {e}") from None
        if r.get("truth") is not True:
            if must:
                raise RuntimeError(f"internal error: the Prolog query {query!r} failed")
            return None
        return r

    def _apply(self, state: Iterable[str], actions: Iterable[str]) -> "Transition":
        r = self.ask_rules("kb_apply(M, S, As, R)", S=joined(state), As=lines(actions))["R"]
        return _transition(r)

    def apply_event(self, state: Iterable[str], event: str) -> "Transition":
        """γ for an exogenous event (event/4 of the domain)."""
        r = self.ask_rules("kb_apply_event(M, S, E, R)", S=joined(state), E=event)["R"]
        return _transition(r)

    def ask(self, state: Iterable[str], query: str, most: int = 1000) -> list[dict]:
        """The solutions of a Prolog query over `state`, as dicts of its variables' values."""
        try:
            return prolog.once("kb_ask(M, S, Q, N, A)", M=self.module, S=joined(state), Q=query,
                               N=most)["A"]
        except prolog.QueryError as e:
            raise KbError(f"{self.name}: the query {query} failed: {e}") from None

    def stacks(self, state: Iterable[str]) -> list[list[str]] | None:
        """The state as stacks (bottom first), if the domain defines stacks/1 to draw it."""
        r = self.ask_rules("kb_stacks(M, S, T)", S=joined(state), must=False)
        return r["T"] if r is not None else None      # None: a domain without stacks/1

    def picture(self, state: Iterable[str]) -> tuple[list[str], list[str]]:
        """(lines, rest): the domain's picture/1 of the state ([] without one), and the atoms
        that neither it nor the stacks show (pictured/1 says which they show)."""
        r = self.ask_rules("kb_picture(M, S, L, R)", S=sorted(state))
        return list(r["L"]), sorted(r["R"])

    def unmet(self, state: Iterable[str], goal: Iterable[str]) -> list[str]:
        """The literals of `goal` that do not hold in `state`."""
        return list(self.recall(("unmet", state, goal), lambda: tuple(self.ask_rules(
            "kb_unmet(M, S, G, U)", S=joined(state), G=list(goal))["U"])))

    def validate(self, state: Iterable[str], actions: Iterable[str], goal: Iterable[str]):
        """γ over the actions, then the goal's unmet literals, in one call: (Transition, unmet)."""
        t, unmet = self.recall(("validate", state, actions, goal),
                               lambda: self._validate(state, actions, goal))
        return t, list(unmet)

    def _validate(self, state: Iterable[str], actions: Iterable[str], goal: Iterable[str]):
        r = self.ask_rules("kb_validate(M, S, As, G, R)", S=joined(state),
                        As=lines(actions), G=list(goal))["R"]
        return _transition(r), tuple(r["unmet"]) if r["ok"] == "true" else ()


@dataclass(frozen=True)
class Transition:
    """The outcome of applying actions: the final state, or where and why it stopped."""
    ok: bool
    state: State
    failed_step: int = 0           # 1-based index of the action that failed
    failed_action: str = ""
    reason: str = ""
    pending: bool = False          # a world (a robot) is still carrying the action out


Discrepancy = tuple  # (cycle or None, expected literals, observed literals)


@dataclass
class _Read:
    names: tuple[str, ...] | None = ()


def _short(text: str, most: int = 120) -> str:
    """A user's text quoted in a message: a huge one by its start and end."""
    return text if len(text) <= most else f"{text[:most - 40]}[...]{text[-30:]}"


@dataclass(frozen=True)
class Problem:
    """A problem file: an initial state and a goal (atoms) or HTN tasks; or a history file
    of earlier discrepancies, `discrepancy(Cycle, Expected, Observed)` facts, oldest first."""
    file: Path
    init: State
    goal: tuple[str, ...] = ()
    tasks: tuple[str, ...] = ()
    history: tuple[Discrepancy, ...] = ()

    @classmethod
    def load(cls, path: str | os.PathLike, need_init: bool = True) -> "Problem":
        p = Path(path)
        r = prolog.once("kb_read_problem(F, P)", F=str(p.resolve()))["P"]
        found = [f for f in _findings(r["findings"]) if f.severity == "error"]
        if need_init and r["has_init"] != "true" and not found:
            found.append(Finding(str(p), 0, "no init/1 fact: a problem needs its initial state"))
        if found:
            raise KbError(found)
        history = tuple((None if d["cycle"] == "none" else d["cycle"], tuple(d["expected"]),
                         tuple(d["observed"])) for d in r["history"])
        return cls(p, frozenset(r["init"]), tuple(r["goal"]), tuple(r["tasks"]), history)


START = Path("problems", "start.pl")


def start_problem(folder: Path, problem: str | os.PathLike | None = None) -> Path:
    """The problem a domain's agent starts from: `problem`, else the domain's problems/start.pl."""
    path = Path(problem) if problem is not None else folder / START
    if not path.is_file():
        if problem is not None:
            raise KbError(f"no such problem file: {problem}")
        raise KbError([Finding(str(folder), 0, f"no {START} to start the agent from "
                               "(give one with --problem FILE)")])
    return path


def default_domain() -> str:
    """The domain `midca run` runs when none is named: kb/defaults.pl's default_domain/1."""
    r = prolog.once("setup_call_cleanup(open(F, read, _S), read_term(_S, _T, []), close(_S)), "
                    "(_T = default_domain(_D) -> term_text(_D, D) ; D = none)",
                    F=str(domains_root().parent / "defaults.pl"))
    if r["D"] == "none":
        raise KbError(f"{domains_root().parent / 'defaults.pl'}: no default_domain(Name) fact")
    return r["D"]

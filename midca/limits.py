"""Limits that hold: the range of every numeric limit, the process's memory, and a watchdog.

The planners and the explainer take limits of wall time, search nodes and memory, and
each must hold however a domain's rules behave.  Time inside Prolog is held by an alarm
(midca/logic/pl/limits.pl), time inside Python by deadline checks between steps; memory
by the address-space limit of the process (`memory_limit`), which makes an allocation
beyond it fail (a `MemoryError`, in clingo as in Python) instead of taking the machine.
What neither can stop is one call into clingo's grounder that never returns (grounding
cannot be interrupted): there the command line's `watchdog` ends the process with a
message once the deadline has passed by a grace.

The `check_*` functions say in one line what is wrong with an option's value (a
`UsageError`: `midca` exits 2).
"""
from __future__ import annotations

import contextlib
import math
import os
import resource
import sys
import threading
import time

from midca.errors import MidcaError, UsageError

class LimitReached(MidcaError):
    """A limit stopped a check or an explanation before it ended: the message says which
    limit, and the domain's rule or file that was at work (`midca` exits 1: the job failed)."""


MAX_SECONDS = 10**7                  # about four months: anything more is a mistake
MAX_GB = 2**20                       # a petabyte


def check_seconds(option: str, value: float) -> float:
    """A wall-time limit: a finite number of seconds above 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 < value <= MAX_SECONDS):
        raise UsageError(f"{option} must be above 0 and finite: seconds, at most {MAX_SECONDS:,}; "
                         f"not {_shown(value)}")
    return float(value)


def check_count(option: str, value: int, least: int = 1) -> int:
    """A count (search nodes, a horizon): a whole number of at least `least`."""
    if not isinstance(value, int) or value < least:
        raise UsageError(f"{option} must be a whole number of at least {least:,}, not {_shown(value)}")
    return value


def check_gigabytes(option: str, value: float, least: float) -> float:
    """A size in GB: a finite number of at least `least` GB."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and least <= value <= MAX_GB):
        raise UsageError(f"{option} must be above 0 and finite: GB, from {least:g} to {MAX_GB:,}; "
                         f"not {_shown(value)}")
    return float(value)


def _shown(value) -> str:
    return f"{value:g}" if isinstance(value, float) else repr(value)


def gb_text(gb: float) -> str:
    return f"{gb:g} GB"


# --- memory ----------------------------------------------------------------------------

def address_space() -> int:
    """The process's virtual memory now, in bytes (Linux's /proc; 0 where there is none)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[0]) * resource.getpagesize()
    except (OSError, ValueError, IndexError):
        return 0


_guard = threading.Lock()
_depth = 0


@contextlib.contextmanager
def memory_limit(gb: float | None):
    """While inside, the process may grow by at most `gb` GB of address space: an allocation
    beyond fails (Python's and clingo's with MemoryError, Prolog's with a resource error).
    Nested guards keep the outer one; None: no limit.  The limit is the soft RLIMIT_AS,
    process-wide, set back when the block ends."""
    global _depth
    if gb is None or address_space() == 0:
        yield
        return
    with _guard:
        _depth += 1
        outer = _depth > 1
        if not outer:
            soft, hard = resource.getrlimit(resource.RLIMIT_AS)
            want = address_space() + int(gb * 2**30)
            if hard != resource.RLIM_INFINITY:
                want = min(want, hard)
            if soft == resource.RLIM_INFINITY or want < soft:
                resource.setrlimit(resource.RLIMIT_AS, (want, hard))
    try:
        yield
    finally:
        with _guard:
            _depth -= 1
            if not outer:
                resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def out_of_memory(error: BaseException) -> bool:
    """Whether an error is an allocation that failed (clingo's std::bad_alloc, Python's
    MemoryError, Prolog's resource error for memory)."""
    if isinstance(error, MemoryError):
        return True
    text = str(error)
    return "bad_alloc" in text or "Not enough resources: memory" in text or "resource_error(memory)" in text


# --- time in Prolog over several calls --------------------------------------------------

LIMIT_TEXT = "limit reached: "       # how Prolog's message of a limit begins (limits.pl)


@contextlib.contextmanager
def prolog_time_limit(seconds: float, shown: float, module: str = "user"):
    """While inside, what this thread does in Prolog ends `seconds` from now: the query then
    running (a `prolog.QueryError` whose text begins with LIMIT_TEXT, naming `shown` seconds
    and the rule of `module` that was running) is stopped.  For calls into Prolog that are
    not midca's to wrap one by one (setting a state, grounding events)."""
    from midca.logic import prolog
    if seconds <= 0:
        raise LimitReached(f"{LIMIT_TEXT}wall time ({shown:g} s)")
    key = prolog.once("midca_limits:alarm_begin(S, W, M, K)", S=float(seconds), W=shown, M=module)["K"]
    try:
        yield
    finally:
        for _ in range(2):           # the alarm, if it went off between queries, is raised here
            try:
                prolog.once("midca_limits:alarm_end(K)", K=key)
                break
            except prolog.QueryError:
                continue


def limit_message(error: BaseException) -> str | None:
    """What limit a Prolog error says was reached (`wall time (2 s), in p/1 (d.pl:3)`), or None."""
    text = str(error)
    return text[len(LIMIT_TEXT):] if text.startswith(LIMIT_TEXT) else None


# --- the watchdog of a command -----------------------------------------------------------

class Watchdog:
    """A thread that ends the process when a command outlives its deadline by `grace`
    seconds, for the one thing no limit inside can stop: a call into C that does not return
    (clingo's grounder).  It prints one line, `midca VERB: limit reached: ...`, and exits 1
    at once, without a traceback.  `what` is called then for what was going on (by default
    what `doing` says)."""

    def __init__(self, verb: str, seconds: float, grace: float | None = None, what=None):
        self.verb, self.seconds = verb, seconds
        self.grace = grace if grace is not None else max(2.0, 0.2 * seconds)
        self.what = what or now_doing
        self.deadline = time.monotonic() + seconds
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="midca-watchdog", daemon=True)

    def __enter__(self) -> "Watchdog":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._done.set()

    def _watch(self) -> None:
        if self._done.wait(max(0.0, self.deadline + self.grace - time.monotonic())):
            return
        doing = self.what()
        print(f"midca {self.verb}: limit reached: wall time ({self.seconds:g} s)"
              + (f", {doing}" if doing else "")
              + f"; stopped {self.grace:g} s after the limit", file=sys.stderr, flush=True)
        try:
            sys.stdout.flush()
        except Exception:               # noqa: BLE001 -- leaving anyway
            pass
        os._exit(1)


# --- what is being done, for the watchdog's message ----------------------------------------

_doing: list[str] = []


@contextlib.contextmanager
def doing(what: str):
    """Say what the process is doing while inside (`while grounding in clingo`), which the
    watchdog names if it has to stop the process then."""
    _doing.append(what)
    try:
        yield
    finally:
        _doing.pop()


def now_doing() -> str:
    return _doing[-1] if _doing else ""


# --- a call at a deadline, from a thread of its own ------------------------------------------

class _Clock:
    """One thread for every `call_at`: arming and disarming cost a lock, not a thread."""

    def __init__(self) -> None:
        self._lock = threading.Condition()
        self._armed: dict[int, tuple[float, object]] = {}
        self._next = 0
        self._thread: threading.Thread | None = None

    def arm(self, deadline: float, fn) -> int:
        with self._lock:
            self._next += 1
            self._armed[self._next] = (deadline, fn)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="midca-clock", daemon=True)
                self._thread.start()
            self._lock.notify()
            return self._next

    def disarm(self, key: int) -> None:
        with self._lock:
            self._armed.pop(key, None)

    def _run(self) -> None:
        while True:
            with self._lock:
                now = time.monotonic()
                due = [k for k, (d, _) in self._armed.items() if d <= now]
                calls = [self._armed.pop(k)[1] for k in due]
                if not calls:
                    soonest = min((d for d, _ in self._armed.values()), default=None)
                    self._lock.wait(None if soonest is None else soonest - now)
                    continue
            for fn in calls:
                try:
                    fn()
                except Exception:        # noqa: BLE001 -- a late call on what has ended
                    pass


_clock = _Clock()


@contextlib.contextmanager
def call_at(deadline: float, fn):
    """Call fn() (from another thread) if the block is still running at `deadline`, a
    time.monotonic() value: to interrupt a clingo solve that is not asynchronous."""
    if deadline == math.inf:
        yield
        return
    key = _clock.arm(deadline, fn)
    try:
        yield
    finally:
        _clock.disarm(key)


# --- a deadline for everything below ---------------------------------------------------------

_within: list[tuple[float, float]] = []          # (deadline, seconds)


@contextlib.contextmanager
def within(seconds: float):
    """While inside, `time_left()` says what is left of `seconds` from now (the innermost
    such block counts): for code far below a command that needs a limit and is given none,
    such as the check of a domain's pattern files when it is loaded."""
    _within.append((time.monotonic() + seconds, seconds))
    try:
        yield
    finally:
        _within.pop()


def time_left(default: float) -> float:
    """What is left of the innermost `within` block, else `default` seconds."""
    return _within[-1][0] - time.monotonic() if _within else default


def time_limit(default: float) -> float:
    """The seconds of the innermost `within` block (the limit a message names), else `default`."""
    return _within[-1][1] if _within else default


# --- ASP grounding that may never end ----------------------------------------------------------

_GROWING: dict[tuple, list] = {}      # the files (path, size, time) -> their growing rules


def growing_rules(paths) -> list:
    """The rules of the ASP files `paths` that make a new term for their head from a body atom
    whose predicate depends on the head's own: `p(X+1) :- p(X).`, or `q(f(X)) :- r(X).` where
    r depends on q.  Grounding such recursion may never end; a bound in the body (`X < 10`)
    may stop it, which only grounding tells.  One `Finding` a rule, at its file and line;
    none for files that do not parse (grounding them says why).  Remembered for files
    unchanged since (each run of an experiment loads the domain again: parsing its files
    took 0.09 s a run)."""
    key = tuple((str(p), st.st_size, st.st_mtime_ns) for p in paths for st in [os.stat(p)])
    if key not in _GROWING:
        _GROWING[key] = _growing_rules(paths)
    return list(_GROWING[key])


def _growing_rules(paths) -> list:
    import clingo.ast as ast
    from midca.errors import Finding
    rules: list[tuple[set, set, object]] = []            # growing heads, body atoms, the rule
    feeds: dict[tuple, set] = {}                        # a predicate -> those whose rules read it

    def visit(stm):
        if stm.ast_type != ast.ASTType.Rule:
            return
        heads, grows = set(), set()
        for node in _walk(stm.head):
            if node.ast_type == ast.ASTType.SymbolicAtom and node.symbol.ast_type == ast.ASTType.Function:
                sig = (node.symbol.name, len(node.symbol.arguments))
                heads.add(sig)
                if any(_builds(a) for a in node.symbol.arguments):
                    grows.add(sig)
        body = set()
        for lit in stm.body:
            for node in _walk(lit):
                if (node.ast_type == ast.ASTType.Literal and node.sign == ast.Sign.NoSign
                        and node.atom.ast_type == ast.ASTType.SymbolicAtom
                        and node.atom.symbol.ast_type == ast.ASTType.Function):
                    body.add((node.atom.symbol.name, len(node.atom.symbol.arguments)))
        for b in body:
            feeds.setdefault(b, set()).update(heads)
        if grows:
            rules.append((grows, body, stm))

    try:
        ast.parse_files([str(p) for p in paths], visit)
    except RuntimeError:
        return []
    found = []
    for grows, body, stm in rules:
        if any(h == b or (h in _reached(feeds, b) and b in _reached(feeds, h)) for h in grows for b in body):
            where = stm.location.begin
            found.append(Finding(where.filename, where.line,
                                 f"the rule {str(stm).rstrip('.')} makes new terms from its own "
                                 "results (recursion through arithmetic or a function symbol)"))
    return found


def _walk(node):
    import clingo.ast as ast
    yield node
    for key in node.child_keys:
        child = getattr(node, key)
        if isinstance(child, ast.AST):
            yield from _walk(child)
        elif child is not None and not isinstance(child, (str, int)):
            for c in child:
                if isinstance(c, ast.AST):
                    yield from _walk(c)


def _builds(term) -> bool:
    """A head's argument computes a new term from a variable (X+1, f(X), -X)."""
    import clingo.ast as ast
    kinds = {ast.ASTType.BinaryOperation, ast.ASTType.UnaryOperation, ast.ASTType.Function}
    return any(node.ast_type in kinds and (node.ast_type != ast.ASTType.Function or node.arguments)
               and any(n.ast_type == ast.ASTType.Variable for n in _walk(node))
               for node in _walk(term))


def _reached(feeds: dict, start) -> set:
    seen, todo = set(), [start]
    while todo:
        for nxt in feeds.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


_PROBE = """
import json, resource, sys
import clingo
limit, parts = int(sys.argv[1]), json.loads(sys.argv[2])
if limit:
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
ctl = clingo.Control(["--warn=none"])
try:
    for f in sys.argv[3:]:
        ctl.load(f)
    ctl.add("base", [], sys.stdin.read())
    ctl.ground([(name, [clingo.Number(a) for a in args]) for name, args in parts])
except MemoryError:
    sys.exit(3)
except RuntimeError:
    sys.exit(4)
"""


def probe_grounding(paths, facts: str = "", parts=(("base", ()),), seconds: float = 10.0,
                    memory_gb: float | None = 4.0, shown: float | None = None) -> str | None:
    """Ground the ASP files `paths` with `facts` (their `parts`, each (name, [integers])) in a
    process of its own, stopped after `seconds`: None if grounding ended (or failed with an
    error, which grounding them here will say), else the limit it reached, as text
    (`wall time (2 s)`, with `shown` seconds if given; `memory (4 GB)`).  About 0.1 s when it
    ends at once: only for programs with `growing_rules`."""
    import json
    import subprocess
    timed_out = f"wall time ({shown if shown is not None else seconds:.4g} s)"
    if seconds <= 0:
        return timed_out
    limit = int(memory_gb * 2**30) + 2**30 if memory_gb is not None else 0   # a child's own, and Python
    try:
        done = subprocess.run([sys.executable, "-c", _PROBE, str(limit),
                               json.dumps([[n, list(a)] for n, a in parts]), *map(str, paths)],
                              input=facts, capture_output=True, text=True, timeout=seconds)
    except subprocess.TimeoutExpired:
        return timed_out
    return f"memory ({gb_text(memory_gb)})" if done.returncode == 3 else None

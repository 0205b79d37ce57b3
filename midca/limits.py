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
        raise UsageError(f"{option} must be a number of seconds above 0 and at most {MAX_SECONDS:g}, "
                         f"not {value}")
    return float(value)


def check_count(option: str, value: int, least: int = 1) -> int:
    """A count (search nodes, a horizon): a whole number of at least `least`."""
    if not isinstance(value, int) or value < least:
        raise UsageError(f"{option} must be a whole number of at least {least}, not {value}")
    return value


def check_gigabytes(option: str, value: float, least: float) -> float:
    """A size in GB: a finite number of at least `least` GB."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and least <= value <= MAX_GB):
        raise UsageError(f"{option} must be a number of GB from {least:g} to {MAX_GB:g}, not {value}")
    return float(value)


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

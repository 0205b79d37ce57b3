"""Ctrl-C that stops midca whatever it is doing, within a second.

Python runs a signal handler only between two of its own bytecodes, so while SWI-Prolog
(a domain's rule that loops, a deep search) or clingo holds the main thread, Ctrl-C would
wait for them.  And a KeyboardInterrupt raised while janus is building Python objects out
of Prolog terms crashes the process, so it must not be raised there.  Hence:

- while the main thread is inside Prolog (`inside_prolog()`), the Python handler only
  notes the interrupt; a watcher thread, woken at once by the C-level handler through
  `signal.set_wakeup_fd`, makes midca's Prolog threads throw, and the call into Prolog
  then raises KeyboardInterrupt in Python (midca.logic.prolog);
- anywhere else the handler raises KeyboardInterrupt, as Python's own does;
- whatever holds on (clingo's grounding cannot be interrupted), the watcher ends the
  process `GRACE` seconds after Ctrl-C, or at a second Ctrl-C, with exit 130.
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

GRACE = 1.0       # seconds after Ctrl-C by which the process has ended, one way or another
EXIT = 130        # 128 + SIGINT, as a shell reports a job Ctrl-C ended

_requested = threading.Event()
_installed = threading.Event()
_escalating = threading.Event()
_prolog_depth = 0   # calls into Prolog under way in the main thread


def requested() -> bool:
    """Whether Ctrl-C was pressed: an error raised while midca stops is the interrupt's."""
    return _requested.is_set()


@contextlib.contextmanager
def inside_prolog():
    """Mark a call into Prolog from the main thread (where a KeyboardInterrupt must wait)."""
    global _prolog_depth
    main = threading.current_thread() is threading.main_thread()
    if main:
        _prolog_depth += 1
    try:
        yield
    finally:
        if main:
            _prolog_depth -= 1


def install() -> None:
    """Watch for Ctrl-C in this process (from its main thread; later calls do nothing)."""
    if threading.current_thread() is not threading.main_thread() or _installed.is_set():
        return
    _installed.set()
    r, w = os.pipe()
    os.set_blocking(w, False)
    signal.set_wakeup_fd(w, warn_on_full_buffer=False)
    signal.signal(signal.SIGINT, _handler)
    threading.Thread(target=_watch, args=(r,), name="midca-interrupt", daemon=True).start()


def _handler(signum, frame) -> None:
    _requested.set()
    if _prolog_depth == 0:
        raise KeyboardInterrupt


def _watch(r: int) -> None:
    while True:
        got = os.read(r, 64)
        if not got:
            return
        if signal.SIGINT not in got:
            continue
        if _escalating.is_set():                    # a second Ctrl-C: at once
            _end()
        _requested.set()
        _escalating.set()
        threading.Thread(target=_escalate, name="midca-interrupt-escalate", daemon=True).start()


def _escalate() -> None:
    if _prolog_depth:
        _stop_prolog()
    threading.main_thread().join(GRACE)
    if threading.main_thread().is_alive():
        _end()


def _stop_prolog() -> None:
    """Make midca's Prolog threads throw at their next inference."""
    janus = sys.modules.get("janus_swi")
    if janus is None:
        return
    try:
        janus.query_once("forall(( member(T, [main, midca_worker]),"
                         "         catch(thread_property(T, status(running)), _, fail) ),"
                         "       catch(thread_signal(T, throw(midca_interrupted)), _, true))")
    except Exception:                               # Prolog itself is stuck: _end() follows
        pass


def _end() -> None:
    try:
        sys.stderr.write("midca: interrupted\n")
        sys.stderr.flush()
    finally:
        os._exit(EXIT)

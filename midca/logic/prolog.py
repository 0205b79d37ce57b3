"""The one gateway to SWI-Prolog: find it, start it in-process, load midca's Prolog code.

janus-swi embeds the SWI-Prolog it was built against.  On Debian 12 that is a
project-local copy (see scripts/setup.sh), so before `janus_swi` is imported
this module points SWI_HOME_DIR at it and loads its libswipl first, which lets
`.venv/bin/midca` run from any folder without sourcing anything.
"""
from __future__ import annotations

import ctypes
import functools
import os
import sys
import threading
from importlib.resources import files
from pathlib import Path

from midca import interrupt

HOME_FILE = Path(sys.prefix) / "midca-swi-home"   # written by scripts/setup.sh
MIN_VERSION = 90112


class PrologUnavailable(RuntimeError):
    """SWI-Prolog or janus-swi cannot be started; the message says how to fix it."""


def swi_home() -> Path | None:
    """The SWI-Prolog home midca uses: $MIDCA_SWI_HOME, else the one setup recorded."""
    if os.environ.get("MIDCA_SWI_HOME"):
        return Path(os.environ["MIDCA_SWI_HOME"])
    if HOME_FILE.is_file():
        return Path(HOME_FILE.read_text().strip())
    return None


def _preload(home: Path) -> None:
    os.environ["SWI_HOME_DIR"] = str(home)
    # The libswipl beside that home must win over any older system copy.
    for lib in sorted(home.glob("lib/*/libswipl.so.*")) or sorted(
            home.parent.parent.glob("lib/*/libswipl.so.*")):
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        return


def _start_with_signals() -> None:
    """Start SWI-Prolog before janus does, with its signal handling on.

    janus starts it with --no-signals, and then a term nested too deep for the C stack
    (20,000 levels, in a domain file or an argument) crashes the process: SWI-Prolog
    turns that overflow into an error only from its SIGSEGV handler.  janus's own start
    afterwards finds Prolog running and goes on.  The handlers Python had (Ctrl-C,
    SIGPIPE, SIGTERM, SIGHUP) are put back, so that only Prolog's own stay Prolog's."""
    import importlib.util
    import signal
    spec = importlib.util.find_spec("janus_swi")
    if spec is None or not spec.origin:
        return
    kept = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGPIPE, signal.SIGTERM, signal.SIGHUP)}
    args = [b"swipl", b"-g", b"true", b"-p", f"library={Path(spec.origin).parent}".encode()]
    argv = (ctypes.c_char_p * (len(args) + 1))(*args, None)
    if not ctypes.CDLL(None).PL_initialise(len(args), argv):
        raise PrologUnavailable("SWI-Prolog could not be started")
    for sig, handler in kept.items():
        if handler is not None and threading.current_thread() is threading.main_thread():
            signal.signal(sig, handler)


@functools.cache
def janus():
    """The janus_swi module, with SWI-Prolog started and midca's Prolog libraries loaded."""
    home = swi_home()
    if home is not None:
        if not home.is_dir():
            raise PrologUnavailable(f"SWI-Prolog home {home} is missing; run scripts/setup.sh")
        _preload(home)
        _start_with_signals()
    try:
        import janus_swi
    except ImportError as e:
        raise PrologUnavailable(f"janus-swi cannot be imported ({e}); run scripts/setup.sh") from e
    version = janus_swi.query_once("current_prolog_flag(version, V)")["V"]
    if version < MIN_VERSION:
        raise PrologUnavailable(f"SWI-Prolog {version} is older than 9.1.12; run scripts/setup.sh")
    # The Prolog modules find each other through these aliases, wherever the
    # install put the folders: midca_pl(util) is midca/logic/pl/util.pl, and a
    # domain's :- include(kb(Path)) reads midca's own kb/Path.
    for alias, folder in (("midca_pl", files("midca") / "logic" / "pl"),
                          ("midca_kb", files("midca.kb"))):
        janus_swi.query_once("retractall(user:file_search_path(A, _)), "
                             "assertz(user:file_search_path(A, D))", {"A": alias, "D": str(folder)})
    # Python calls only the exports of these three (kb.pl re-exports the rest).
    for path in (files("midca") / "logic" / "pl" / "kb.pl", files("midca.planners") / "htn.pl",
                 files("midca") / "learn" / "foil.pl"):
        janus_swi.query_once("use_module(F)", {"F": str(path)})
    return janus_swi


class QueryError(RuntimeError):
    """A Prolog query raised an error; the message is SWI-Prolog's, on one line."""


def once(query: str, **inputs) -> dict:
    """The bindings of the first answer of `query`.

    An error that the query raises becomes a QueryError (what SWI-Prolog says about
    it, never the raw error term); a query that fails is a bug in midca.
    """
    r = query_once(query, inputs)
    if r.get("truth") is not True:
        raise RuntimeError(f"internal error: the Prolog query {query!r} failed")
    return r


def query_once(query: str, inputs: dict) -> dict:
    """janus's query_once, with its errors as QueryError; Ctrl-C ends it (midca.interrupt)."""
    jn = janus()
    try:
        with interrupt.inside_prolog():
            r = jn.query_once(query, inputs)
        if interrupt.requested():              # a rule that caught the interrupt as an error
            raise KeyboardInterrupt
        return r
    except jn.PrologError as e:
        if interrupt.requested():
            raise KeyboardInterrupt from None
        lines = [line.strip() for line in str(e).splitlines() if line.strip()]
        raise QueryError(lines[0] if lines else "an error without a message") from e


def version() -> str:
    """SWI-Prolog's version as text, e.g. '9.2.9'."""
    v = janus().query_once("current_prolog_flag(version, V)")["V"]
    return f"{v // 10000}.{v // 100 % 100}.{v % 100}"

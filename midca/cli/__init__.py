"""The `midca` command line: one verb per job, output for people or (--json) for programs.

Each verb is a module of this package with a one-line `HELP` (and, if it needs more
room, a `DESCRIPTION` for its own --help), its `EXAMPLES`,
`add_arguments(parser)` and `run(args) -> exit code`; `run` calls a library function
and renders its one result.  A verb imports the library inside `run`, so that
`midca --help` answers at once and `midca doctor` works when a part is missing.

Exit codes: 0 success, 1 the job failed (an impasse, errors in a file), 2 bad usage.
An error's type carries its code (`midca.errors`); `main` only maps types to codes.
"""
from __future__ import annotations

import argparse
import os
import sys

from midca import __version__
from midca import interrupt
from midca.cli import (check, console, doctor, experiment, explain, gen, learn, plan, robot, ros, run,
                       trace, validate, view)
from midca.errors import KbError, MidcaError
from midca.logic.prolog import PrologUnavailable

VERBS = {m.__name__.rpartition(".")[2]: m
         for m in (run, console, trace, view, robot, ros, experiment, plan, validate, check, explain, learn, gen,
                   doctor)}
VERBS["import"] = __import__("midca.cli.import_", fromlist=["run"])   # `import` is a keyword: no module is named so


def examples(*lines: str) -> str:
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="midca",
        description="midca: a goal-reasoning agent with a metacognitive level, "
                    "over knowledge bases in SWI-Prolog and ASP.",
        epilog=examples("midca run", "midca plan blocksworld problem.pl --planner asp",
                        "midca explain gridworld --observe trapped",
                        "midca check kb/domains/gridworld", "midca doctor"),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"midca {__version__}")
    p.add_argument("--trust", action="store_true",
                   help="trust the domains this command loads: run their directives and let their "
                        "rules call anything (a domain is someone else's code: only for authors "
                        "you trust)")
    verbs = p.add_subparsers(dest="verb", metavar="VERB")
    for name, verb in VERBS.items():
        sub = verbs.add_parser(name, help=verb.HELP, description=getattr(verb, "DESCRIPTION", verb.HELP),
                               epilog=examples(*verb.EXAMPLES),
                               formatter_class=argparse.RawDescriptionHelpFormatter)
        verb.add_arguments(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return 2
    if args.trust:                     # child processes (a robot node, experiment workers) too
        from midca.logic.domain import TRUST
        os.environ[TRUST] = "1"
    interrupt.install()
    try:
        return VERBS[args.verb].run(args)
    except BaseException as e:
        if isinstance(e, KeyboardInterrupt) or interrupt.requested():
            print("midca: interrupted", file=sys.stderr)
            return interrupt.EXIT
        return _failed(args.verb, e)


def _failed(verb: str, error: BaseException) -> int:
    """The exit code of an error, and its one line on stderr."""
    try:
        raise error
    except KbError as e:               # its findings name the file and line
        print(_clipped(str(e)), file=sys.stderr)
        return e.exit_code
    except MidcaError as e:
        print(_clipped(f"midca {verb}: {e}"), file=sys.stderr)
        return e.exit_code
    except PrologUnavailable as e:
        print(f"midca: {e}", file=sys.stderr)
        return 1
    except BrokenPipeError:            # the reader went away (| head): not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as e:             # a bug in midca: one line, the traceback on request
        if os.environ.get("MIDCA_DEBUG"):
            raise
        print(_clipped(f"midca {verb}: internal error: {e.__class__.__name__}: {e}")
              + " (set MIDCA_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


def _clipped(text: str, most: int = 400) -> str:
    """Each line at most `most` characters: an error that quotes a user's huge term (a
    problem's state, a term nested thousands deep) shows its start and end."""
    return "\n".join(line if len(line) <= most else f"{line[:most - 100]} [...] {line[-80:]}"
                     for line in text.splitlines())

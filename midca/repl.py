"""The read-answer loop that the explanation shell and the console share.

On a terminal: a prompt, line editing and a history kept across sessions
(readline), tab completion when the caller gives a completer.  Through a
pipe: no prompt, one answer a line, so a test can drive it.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable

HISTORY = Path(os.environ.get("MIDCA_HISTORY", "~/.midca_history")).expanduser()


QUIT = ("quit", "exit", "q")


def dispatch(target, line: str) -> str | None:
    """Run the command a line names, as target.do_<name>(args); None for quit."""
    name, _, args = line.strip().partition(" ")
    if name in QUIT:
        return None
    method = getattr(target, f"do_{name}", None)
    if method is None:
        return f"unknown command {name!r}; type help for the commands"
    return method(args.strip())


def serve(handle: Callable[[str], str | None], prompt: Callable[[], str], banner: str,
          completer: Callable | None = None, stdin=sys.stdin, stdout=sys.stdout) -> int:
    """Answer lines with `handle` until it returns None or the input ends."""
    interactive = stdin.isatty()
    if interactive:
        _readline(completer)
        print(banner, file=stdout)
    try:
        while True:
            if interactive:
                try:
                    line = input(prompt())
                except EOFError:
                    break
            else:
                line = stdin.readline()
                if line == "":
                    break
            answer = handle(line)
            if answer is None:
                break
            if answer:
                print(answer, file=stdout, flush=True)
    finally:
        if interactive:
            _save_history()
    return 0


def _readline(completer) -> None:
    try:
        import readline
    except ImportError:                # pragma: no cover - Debian's Python has it
        return
    if completer is not None:
        readline.set_completer(lambda text, n: completer(text, n, readline.get_begidx() == 0))
        readline.set_completer_delims(" \t()[],+-")
        readline.parse_and_bind("tab: complete")
    readline.set_history_length(1000)
    if HISTORY.is_file():
        try:
            readline.read_history_file(str(HISTORY))
        except OSError:
            pass


def _save_history() -> None:
    try:
        import readline
        readline.write_history_file(str(HISTORY))
    except (ImportError, OSError):
        pass

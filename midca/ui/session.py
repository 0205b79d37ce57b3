"""Line sessions on the standard library's `cmd.Cmd`: the console and the explanation shell.

A command is a method `do_<name>(arg) -> str` whose docstring is its help (the first
line `usage: what it does`); `handle(line)` is the answer to one line, so a test drives
a session line by line exactly as a person types.  A bad line gets one line of answer
and the session stays up.  On a terminal, `run()` gives a prompt, line editing, tab
completion and a history kept across sessions in $MIDCA_HISTORY (default
~/.midca_history); through a pipe, no prompt and one answer a line.
"""
from __future__ import annotations

import cmd
import contextlib
import inspect
import os
from pathlib import Path

from midca.errors import MidcaError

QUIT = ("quit", "exit", "q", "EOF")      # cmd.Cmd reads the end of the input as EOF


def split_atoms(text: str) -> list[str]:
    """Atoms separated by spaces (or commas) outside parentheses, each as typed."""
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


class Session(cmd.Cmd):
    """A `cmd.Cmd` whose commands answer text, printed by the loop: the shared part of
    the console and the explanation shell."""
    banner = ""                          # said once, on a terminal
    doc_header = "commands:"

    def handle(self, line: str) -> str | None:
        """The answer to one line ("" for none); None when the line ends the session."""
        return self.onecmd(self.precmd(line))

    def run(self) -> int:
        """Answer the lines of standard input until `quit` or the end of the input."""
        self.use_rawinput = self.stdin.isatty()
        if self.use_rawinput:
            with _history():
                self.cmdloop(self.banner)
        else:
            self.cmdloop("")
        return 0

    def prompt_text(self) -> str:
        """The prompt on a terminal."""
        return "> "

    @property
    def prompt(self) -> str:              # what cmd.Cmd writes before each line
        return self.prompt_text() if self.use_rawinput else ""

    # -- cmd.Cmd's hooks -------------------------------------------------------
    def precmd(self, line: str) -> str:
        line = line.strip()
        return "quit" if line in QUIT else line

    def onecmd(self, line: str) -> str | None:
        try:
            return super().onecmd(line)
        except MidcaError as e:            # a bad file or atom: its lines, and the session stays
            return str(e)

    def postcmd(self, answer: str | None, line: str) -> bool:
        if answer:
            print(answer, file=self.stdout, flush=True)
        return answer is None

    def completenames(self, text: str, *ignored) -> list[str]:
        """A command at the start of the line comes with its space (readline adds none)."""
        return [name + " " for name in super().completenames(text, *ignored)]

    def emptyline(self) -> str:           # (cmd.Cmd's would repeat the last command)
        return ""

    def default(self, line: str) -> str:
        return f"unknown command {line.split()[0]!r}; type help for the commands"

    # -- the commands every session has -----------------------------------------
    def do_help(self, arg: str) -> str:
        """help [COMMAND]: the commands, or all that one command does."""
        if arg:
            method = getattr(self, f"do_{arg}", None)
            return inspect.getdoc(method) if method else self.default(arg)
        usages = [_first_line(getattr(self, f"do_{name}")).partition(": ")[::2]
                  for name in self.commands()]
        width = max(len(usage) for usage, _ in usages)
        return "\n".join([self.doc_header] + [f"  {usage:<{width}}  {what}" for usage, what in usages])

    def do_quit(self, arg: str) -> None:
        """quit: end the session (so do exit, q and the end of the input)."""
        return None

    def commands(self) -> list[str]:
        """The command names, in the order the classes define them, the session's own last."""
        names = []
        for klass in type(self).__mro__:
            names += [n[3:] for n in vars(klass) if n.startswith("do_") and n[3:] not in names]
        return names


def _first_line(method) -> str:
    return next(iter((inspect.getdoc(method) or "").splitlines()), "")


@contextlib.contextmanager
def _history():
    """The terminal's line history, read from its file and written back at the end."""
    import readline
    readline.set_history_length(1000)
    path = Path(os.environ.get("MIDCA_HISTORY", "~/.midca_history")).expanduser()
    with contextlib.suppress(OSError):
        if path.is_file():
            readline.read_history_file(path)
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            readline.write_history_file(path)

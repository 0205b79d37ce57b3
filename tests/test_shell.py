"""The explanation shell, driven line by line as a person would: through a pipe and a terminal."""
from __future__ import annotations

import os
import pty
import select
import subprocess
import time

import pytest

from midca.logic.domain import Domain, domains_root
from midca.ui.shell import ExplainShell, split_atoms

from conftest import MIDCA, edit, line_of

START = str(domains_root() / "arsonist" / "problems" / "start.pl")
PATTERNS = domains_root() / "arsonist" / "explain.lp"


@pytest.fixture
def shell(arsonist):
    return ExplainShell(arsonist)


def test_a_session_explains_and_formulates_goals(shell):
    assert shell.handle(f"load {START}") == f"loaded {START}: 18 atoms, 0 earlier discrepancies"
    assert shell.handle("expect not(onfire(c))") == "expected: not(onfire(c))"
    assert shell.handle("observe onfire(c)") == "observed: onfire(c)"
    answer = shell.handle("explain")
    assert answer.splitlines()[:4] == ["observed onfire(c): contradiction", "",
                                       "1. cost 2: catchfire(c)",
                                       "   onfire(c)   by the event catchfire(c), cost 2"]
    assert "2. cost 3: at_work(arsonist), lightonfire(arsonist,c)" in answer
    assert shell.handle("goals") == ("1. cost 2: not(onfire(c)) (priority 2)\n"
                                     "2. cost 3: not(free(arsonist)) (priority 3)")


def test_changing_the_state_changes_the_explanations(shell):
    shell.handle(f"load {START}")
    shell.handle("observe onfire(c)")
    assert shell.handle("-free(arsonist)") == "removed free(arsonist)"
    assert "at_work" not in shell.handle("explain")          # no arsonist at large any more
    assert shell.handle("+free(arsonist)") == "added free(arsonist)"
    assert "at_work(arsonist)" in shell.handle("explain")


def test_why_explains_one_atom(shell):
    shell.handle(f"load {START}")
    answer = shell.handle("why onfire(a)")
    assert "onfire(a)   by the event catchfire(a), cost 2" in answer and "at_work(arsonist)" in answer


def test_patterns_and_abducibles_name_their_lines(shell):
    abducibles = shell.handle("abducibles").splitlines()
    assert abducibles[0] == (f"explain.lp:{line_of(PATTERNS, '^abducible[(]catchfire')}: "
                             "abducible(catchfire(X),2) :- event(catchfire(X))")
    assert len(abducibles) == 3
    line = line_of(PATTERNS, "^requires[(]lightonfire")
    assert (f"explain.lp:{line}: requires(lightonfire(P,X),at_work(P)) :- event(lightonfire(P,X))"
            in shell.handle("patterns"))
    events = shell.handle("events").splitlines()
    domain = domains_root() / "arsonist" / "domain.pl"
    assert events[0].endswith(f"domain.pl:{line_of(domain, '^event[(]catchfire')}: catchfire/1 adds "
                              "onfire/1, deletes nothing")


def test_a_bad_line_gets_one_clear_line(shell):
    assert shell.handle("explian") == "unknown command 'explian'; type help for the commands"
    assert shell.handle("+ontabel(a)").startswith("bad atom ontabel(a): unknown predicate ontabel/1")
    assert shell.handle("observe on(a,").startswith("bad atom on(a,: cannot be read")
    assert shell.handle("+not(clear(a))") == ("not(clear(a)): the state holds atoms; "
                                              "a negation belongs to observe")
    assert shell.handle("explain") == "nothing observed: say what with observe ATOM ..."
    assert shell.handle("load nowhere.pl").endswith("nowhere.pl: no such file")
    assert shell.handle("quit") is None


def test_reload_takes_edits_and_keeps_the_last_good_knowledge_base(domain_copy):
    folder = domain_copy("arsonist")
    sh = ExplainShell(Domain.load(folder))
    sh.handle(f"load {START}")
    sh.handle("observe onfire(c)")
    patterns = folder / "explain.lp"
    edit(patterns, ("abducible(catchfire(X), 2)", "abducible(catchfire(X), 7)"))
    assert sh.handle("reload") == f"reloaded {folder}"
    assert "1. cost 3: at_work(arsonist)" in sh.handle("explain")      # the accident costs more now
    edit(patterns, ("abducible(catchfire(X), 7) :- event(catchfire(X)).",
                    "abducible(catchfire(X), 7) :- event(catchfire(X))"))
    answer = sh.handle("reload").splitlines()
    assert answer[-1] == "kept the last good knowledge base"
    where = f"explain.lp:{line_of(patterns, '^abducible[(]catchfire') + 1}"    # found on the next line
    assert any(where in line and "syntax error" in line for line in answer), answer
    assert "1. cost 3: at_work(arsonist)" in sh.handle("explain")      # still the good one


def test_completion_offers_commands_predicates_and_objects(shell):
    shell.handle(f"load {START}")
    words = shell.words()
    assert {"explain", "observe", "onfire", "clear", "arsonist", "cellar", "d"} <= set(words)
    # cmd.Cmd completes the first word of a line as a command (with its space), any later
    # word from words().
    assert shell.completenames("obs", "obs", 0, 3) == ["observe "]
    assert shell.completedefault("cel", "observe not(cel", 12, 15) == ["cellar"]


def test_split_atoms_keeps_arguments_together():
    assert split_atoms("on(a, b) not(clear(c)),handempty") == ["on(a, b)", "not(clear(c))", "handempty"]


def test_piped_session_through_the_command(tmp_path):
    lines = ["observe onfire(c)", "explian", "explain", "quit"]
    r = subprocess.run([str(MIDCA), "explain", "arsonist", "-i"], input="\n".join(lines) + "\n",
                       capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[:2] == ["observed: onfire(c)",
                                         "unknown command 'explian'; type help for the commands"]
    assert "1. cost 2: catchfire(c)" in r.stdout


def read_until(fd, text: str, seconds: float = 20) -> str:
    out, deadline = b"", time.monotonic() + seconds
    while text.encode() not in out and time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            try:
                out += os.read(fd, 4096)
            except OSError:
                break
    return out.decode(errors="replace")


def wait_or_kill(pid: int, seconds: float = 10) -> int:
    """The child's exit code; a child still running after `seconds` is killed (and fails)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        time.sleep(0.1)
    os.kill(pid, 9)
    os.waitpid(pid, 0)
    return -9


def test_terminal_session_completes_with_tab_and_keeps_history(tmp_path):
    history = tmp_path / "history"
    pid, fd = pty.fork()
    if pid == 0:                                   # the child: the shell on a terminal
        os.environ["MIDCA_HISTORY"] = str(history)
        os.execv(str(MIDCA), [str(MIDCA), "explain", "arsonist", "-i"])
    try:
        assert "arsonist> " in read_until(fd, "arsonist> ")
        os.write(fd, b"obs\tnot(clear(c))\r")       # tab completes "observe "
        assert "observed: not(clear(c))" in read_until(fd, "observed: not(clear(c))")
        os.write(fd, b"quit\r")
        read_until(fd, "\n", 5)
    finally:
        code = wait_or_kill(pid)
        os.close(fd)
    assert code == 0
    assert history.read_text().splitlines()[-2:] == ["observe not(clear(c))", "quit"]

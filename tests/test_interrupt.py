"""Ctrl-C stops midca while a domain's rule loops in Prolog, a planner searches, or Python
runs: exit 130, one line, no traceback (midca/interrupt.py).

Each test waits until the command is where it should be (the looping rule says so on
stderr; a trusted domain may print), then sends SIGINT as a terminal does.  The bound on
the time to stop is generous (the machine may be loaded); without the watcher the command
would not stop at all."""
from __future__ import annotations

import signal
import subprocess

import pytest

from conftest import MIDCA, edit

BOUND = 30.0       # seconds: a hang, not a slow stop, is what fails


def start(*args: str) -> subprocess.Popen:
    return subprocess.Popen([str(MIDCA), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def wait_for_line(stream, text: str) -> None:
    for line in stream:                   # ends at EOF: the command ended before it got there
        if text in line:
            return
    pytest.fail(f"the command ended before printing {text!r}")


def interrupt(p: subprocess.Popen) -> tuple[int, str]:
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=BOUND)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail(f"Ctrl-C did not stop midca within {BOUND:g} s")
    return p.returncode, err


@pytest.fixture
def looping_arsonist(domain_copy):
    """The arsonist world whose goal_priority/2 says so on stderr, then loops for ever."""
    d = domain_copy("arsonist")
    edit(d / "agent.pl", ("goal_priority(_, 1).",
                          "goal_priority(_, _) :- format(user_error, 'looping now~n', []),\n"
                          "                       flush_output(user_error), spin.\n"
                          "spin :- spin."))
    return d


def test_ctrl_c_stops_a_run_whose_domain_rule_loops(looping_arsonist):
    p = start("--trust", "run", "--domain", str(looping_arsonist), "--cycles", "100")
    wait_for_line(p.stderr, "looping now")
    code, err = interrupt(p)
    assert code == 130
    assert err.strip().splitlines()[-1] == "midca: interrupted"
    assert "Traceback" not in err


def test_ctrl_c_stops_the_htn_planner_in_its_worker_thread(domain_copy):
    """A method's precondition loops: the search runs in Prolog's worker thread, not main."""
    d = domain_copy("blocksworld")
    edit(d / "methods.pl", ("% --- methods ---",
                            "method(achieve(_), stuck, [noisy_spin], []).\n"
                            "noisy_spin :- format(user_error, 'looping now~n', []),\n"
                            "              flush_output(user_error), spin.\n"
                            "spin :- spin.\n"
                            "% --- methods ---"))
    p = start("--trust", "plan", str(d), str(d / "problems" / "sussman.pl"), "--max-seconds", "600")
    wait_for_line(p.stderr, "looping now")
    code, err = interrupt(p)
    assert code == 130, err
    assert err.strip().splitlines()[-1] == "midca: interrupted"
    assert "Traceback" not in err

"""Bad input, generated: broken domain and problem files, bad option values, junk atoms.

Whatever a user hands midca, the answer is a clear error (or a result), never a traceback,
a crash or a hang: each case asserts the exit code, that no traceback and no "internal
error" is printed, that errors about a file name the file, and that the case ends within a
bound.  The cases are drawn by hypothesis with a fixed seed (`derandomize`), so the suite
draws the same ones on every run; they run in this process (`midca.cli.main`), a few
milliseconds each, so that some hundreds fit in CI's budget.
"""
from __future__ import annotations

import faulthandler
import math
import shutil
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from midca.cli import main
from midca.logic.domain import domains_root

CASES = settings(max_examples=50, derandomize=True, database=None, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
HANG = 120          # seconds: a case still running then is a hang; the process is ended with a traceback

JUNK = ["(", ")", "[", "]", "{", "}", ",", ".", ":-", "|", "'", '"', "`", "%", "/*", "0'", "\\", "-->",
        "\u00e9", "\u2200", "\x00", "\t", "\n", "X", "_", "42", "1.5e309", "f(", "op(200, xfy, ^)",
        ":- halt.", ":- shell(true).", ":- include('/etc/hostname').", "p :- p.", "[a|b]"]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """midca ARGV in this process: exit code, stdout, stderr; ended by faulthandler on a hang."""
    faulthandler.dump_traceback_later(HANG, exit=True, file=sys.__stderr__)
    try:
        code = main(list(argv))
    except SystemExit as e:            # argparse's own usage errors
        code = e.code if isinstance(e.code, int) else 2
    finally:
        faulthandler.cancel_dump_traceback_later()
    out, err = capsys.readouterr()
    return code, out, err


def clear(code: int, out: str, err: str, allowed=(0, 1, 2)) -> None:
    assert code in allowed, (code, out[-500:], err[-500:])
    assert "Traceback" not in err and "internal error" not in err, err[-1000:]


@st.composite
def mutated(draw, text: str) -> str:
    """text with a few random edits: junk put in, a span cut out, the end cut off."""
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(text)))
        edit = draw(st.sampled_from(["insert", "cut", "truncate"]))
        if edit == "insert":
            text = text[:at] + draw(st.sampled_from(JUNK)) + text[at:]
        elif edit == "cut":
            text = text[:at] + text[at + draw(st.integers(1, 40)):]
        else:
            text = text[:at]
    return text


@pytest.fixture(scope="module")
def blocks_source() -> dict[str, str]:
    folder = domains_root() / "blocksworld"
    return {name: (folder / name).read_text() for name in ("domain.pl", "methods.pl")}


@pytest.fixture(scope="module")
def sussman() -> str:
    return (domains_root() / "blocksworld" / "problems" / "sussman.pl").read_text()


@CASES
@given(data=st.data())
def test_a_broken_domain_file_gets_findings_at_its_lines(tmp_path_factory, capsys, blocks_source, data):
    folder = tmp_path_factory.mktemp("broken") / "blocksworld"
    shutil.copytree(domains_root() / "blocksworld", folder)
    name = data.draw(st.sampled_from(sorted(blocks_source)))
    (folder / name).write_text(data.draw(mutated(blocks_source[name])))
    code, out, err = run(capsys, "check", str(folder))
    clear(code, out, err, allowed=(0, 1))
    for line in out.splitlines():      # a finding names its file (and line) first
        if "error" in line or "warning" in line:
            assert line.split(":")[0].endswith(".pl") or line.startswith("blocksworld"), line


@CASES
@given(data=st.data())
def test_broken_explanation_patterns_get_findings_not_a_crash(tmp_path_factory, capsys, data):
    folder = tmp_path_factory.mktemp("patterns") / "arsonist"
    shutil.copytree(domains_root() / "arsonist", folder)
    lp = folder / "explain.lp"
    lp.write_text(data.draw(mutated(lp.read_text())))
    code, out, err = run(capsys, "check", str(folder))
    clear(code, out, err, allowed=(0, 1))


@CASES
@given(data=st.data())
def test_a_broken_problem_file_is_an_error_or_a_plan(tmp_path_factory, capsys, sussman, data):
    problem = tmp_path_factory.mktemp("problem") / "p.pl"
    problem.write_text(data.draw(mutated(sussman)))
    code, out, err = run(capsys, "plan", "blocksworld", str(problem), "--max-seconds", "20")
    clear(code, out, err, allowed=(0, 1))
    if code == 1 and "impasse" not in out + err and "INVALID" not in out:
        assert "p.pl" in err, err


NUMBERS = st.one_of(st.integers(-10**12, 10**12).map(str), st.sampled_from(
    ["0", "-1", "nan", "inf", "-inf", "1e309", "-0", "0.0", "", " ", "ten", "1,5", "0x10", "1_0"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr))


@CASES
@given(option=st.sampled_from(["--max-seconds", "--max-nodes", "--max-stack", "--max-horizon"]),
       value=NUMBERS)
def test_a_bad_plan_limit_is_a_usage_error(capsys, option, value):
    problem = str(domains_root() / "blocksworld" / "problems" / "sussman.pl")
    code, out, err = run(capsys, "plan", "blocksworld", problem, option, value)
    clear(code, out, err)
    if code == 2:
        assert err.strip(), "a usage error says what is wrong"
    else:                               # accepted: a sensible number
        number = float(value)
        assert math.isfinite(number) and number >= 0, (option, value, code)


@CASES
@given(option=st.sampled_from(["--cycles", "--seed", "--act-wait"]), value=NUMBERS)
def test_a_bad_run_option_is_a_usage_error(capsys, option, value):
    assume(not (option == "--cycles" and _number(value) > 50))     # a long run, as asked: not bad input
    assume(not (option == "--act-wait" and _number(value) > 1))    # (it would wait)
    code, out, err = run(capsys, "run", "--cycles", "3", option, value)
    clear(code, out, err)
    if code == 0 and option != "--seed":
        number = float(value)
        assert math.isfinite(number) and number >= 0, (option, value)


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


@CASES
@given(name=st.sampled_from(["fire_probability", "patience", "history", "fire_prob", "", "=", "x y"]),
       value=st.one_of(NUMBERS, st.text(max_size=8)))
def test_a_bad_parameter_value_is_a_usage_error(capsys, name, value):
    assume(not (name == "patience" and _number(value) > 5))    # (a valid patience: a long wait)
    code, out, err = run(capsys, "run", "--cycles", "3", "--set", f"{name}={value}")
    clear(code, out, err)
    if code != 0:
        assert err.strip() and len(err.strip().splitlines()) == 1, err


ATOMS = st.one_of(st.text(max_size=30), st.builds(lambda a, b: f"{a}({b})", st.sampled_from(
    ["onfire", "on", "free", "not", "f", "X", "'q'", "1"]), st.text(max_size=10)))


@CASES
@given(observed=st.lists(ATOMS, min_size=1, max_size=3), expected=st.lists(ATOMS, max_size=2))
def test_junk_observations_are_refused_or_explained(capsys, observed, expected):
    argv = ["explain", "arsonist", "--observe", *observed]
    if expected:
        argv += ["--expect", *expected]
    code, out, err = run(capsys, *argv)
    clear(code, out, err)

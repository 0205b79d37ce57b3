"""Shared fixtures: the shipped domains, random problems, copies of domains to break, and
the tests' own ROS 2 network."""
from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from midca.logic import prolog
from midca.logic.domain import Domain, domains_root

ROOT = Path(__file__).resolve().parent.parent
MIDCA = Path(sys.executable).with_name("midca")      # the console script of this venv

# The tests' ROS 2 traffic: a domain of this run's own (not midca's default 42, where a
# user's robot may be), on loopback, whatever the caller's environment says.  Set before
# anything starts rclpy, so every robot node and agent the tests start inherits it.
# Under pytest-xdist (scripts/test runs the suite on two workers) each worker takes a
# domain of its own beside its siblings': its number among them, the run's from the
# controller's pid.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER", "")
_RUN = os.getppid() if _WORKER else os.getpid()
os.environ["ROS_DOMAIN_ID"] = str(1 + _RUN % 25 * 4 + int(_WORKER[2:] or 0) % 4)   # 1..100
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
_ROS_PARTS = ("rclpy", "sensor_msgs", "baxter_core_msgs", "midca_msgs")
ROS_MISSING = ", ".join(m for m in _ROS_PARTS if importlib.util.find_spec(m) is None)
needs_ros = pytest.mark.skipif(
    bool(ROS_MISSING), reason=f"ROS 2 is not set up here ({ROS_MISSING} missing): scripts/setup.sh "
                              "installs rclpy and builds midca's interfaces")


@pytest.fixture(scope="session")
def blocksworld() -> Domain:
    return Domain.load("blocksworld")


@pytest.fixture(scope="session")
def arsonist() -> Domain:
    return Domain.load("arsonist")


def random_problem(domain: Domain, blocks: int, seed: int) -> tuple[list[str], list[str]]:
    """(init, goal) of a random blocks-world problem drawn by the domain's generator."""
    r = prolog.janus().query_once(
        "set_random(seed(S)), M:generate(N, _I, _G), maplist(term_text, _I, I), maplist(term_text, _G, G)",
        {"M": domain.module, "N": blocks, "S": seed})
    return r["I"], r["G"]


@pytest.fixture
def domain_copy(tmp_path):
    """Copy a shipped domain into tmp_path, to edit or break it."""
    def copy(name: str) -> Path:
        dest = tmp_path / name
        shutil.copytree(domains_root() / name, dest)
        return dest
    return copy


def edit(path: Path, *replacements: tuple[str, str]) -> None:
    """Replace text in a file; each old text must be there, so that no edit silently misses."""
    text = path.read_text()
    for old, new in replacements:
        assert old in text, f"{old!r} is not in {path}"
        text = text.replace(old, new)
    path.write_text(text)


def line_of(path: Path, pattern: str) -> int:
    """The 1-based line of the first line of `path` matching `pattern`."""
    for i, line in enumerate(path.read_text().splitlines(), 1):
        if re.search(pattern, line):
            return i
    raise AssertionError(f"{pattern!r} not in {path}")


def midca(*args: str, cwd: Path | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run the installed `midca` command as a user would."""
    return subprocess.run([str(MIDCA), *args], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)

"""Shared fixtures: the shipped domains, random problems, and copies of domains to break."""
from __future__ import annotations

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

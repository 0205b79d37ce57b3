"""Packaging and set-up: the import namespace, the logic files found at run time, a quick re-run."""
from __future__ import annotations

import importlib.util
import subprocess
import sys
from importlib.resources import files

from conftest import ROOT


def test_folders_map_under_the_midca_namespace_only():
    for name in ("midca.planners", "midca.explain", "midca.robot", "midca.kb"):
        assert importlib.util.find_spec(name) is not None, name
    for taken in ("planners", "explain", "robot", "kb"):
        code = f"import importlib.util, sys; sys.exit(importlib.util.find_spec({taken!r}) is not None)"
        r = subprocess.run([sys.executable, "-c", code], cwd="/")
        assert r.returncode == 0, f"a top-level {taken!r} package is installed"


def test_logic_files_ship_as_package_data():
    kb = files("midca.kb")
    assert (kb / "README.md").is_file()
    assert (kb / "domains" / "blocksworld" / "domain.pl").is_file()
    assert (files("midca.planners") / "htn.pl").is_file()
    assert (files("midca.planners") / "asp.lp").is_file()
    library = files("midca") / "logic" / "pl"
    for name in ("kb", "load", "source", "state", "gamma", "compile", "lint", "problem", "ground",
                 "util", "agent"):
        assert (library / f"{name}.pl").is_file(), name
    assert (files("midca") / "learn" / "foil.pl").is_file()


def test_setup_again_is_idempotent():
    r = subprocess.run(["bash", str(ROOT / "scripts" / "setup.sh")], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""                  # nothing to install: it says nothing

"""`midca doctor`: is every part midca needs installed, and does it work?

Each part is imported or started here, one at a time, so that a missing part is
reported with its fix rather than ending the command.
"""
from __future__ import annotations

import argparse
import importlib
import importlib.metadata as metadata
import sys

from midca.cli import table
from midca.robot.host import quiet

HELP = "check that every part midca needs is installed and works"
EXAMPLES = ["midca doctor"]
SETUP = "run scripts/setup.sh in the midca repository"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """doctor takes no options."""


def run(args: argparse.Namespace) -> int:
    rows = report()
    table.show(["part", "version"],
               [[name, f"MISSING  {fix}" if fix else version] for name, version, fix in rows])
    ok = not any(fix for _, _, fix in rows)
    print("all required parts work" if ok else "some parts are missing: see above", file=sys.stderr)
    return 0 if ok else 1


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "?"


def _module(name: str, dist: str, fix: str = SETUP) -> tuple[str, str, str]:
    try:
        with quiet():                  # pybullet prints its build time
            importlib.import_module(name)
    except Exception as e:             # any failure to import is what doctor reports
        return name, "", f"cannot import {name} ({e.__class__.__name__}: {e}); {fix}"
    return name, _version(dist), ""


def _swi() -> list[tuple[str, str, str]]:
    from midca.logic import prolog
    try:
        prolog.janus()
        return [("SWI-Prolog", prolog.version(), ""), ("janus-swi", _version("janus-swi"), "")]
    except Exception as e:             # PrologUnavailable, or janus's own errors
        return [("SWI-Prolog", "", f"{e}; {SETUP}")]


def _rclpy() -> tuple[str, str, str]:
    try:
        importlib.import_module("rclpy")
        return "rclpy", "present (ROS 2 transport)", ""
    except Exception:
        return "rclpy", "absent (optional: Cyclone DDS speaks ROS 2's wire protocol instead)", ""


def _robot_options() -> list[tuple[str, str, str]]:
    """The robot's optional parts: the mesh model, and a display for the window."""
    from midca.robot import host, models
    share = models.find_full()
    rows = [("meshes", f"present (Baxter for --model full, example-robot-data {_version('example-robot-data')})"
             if share else "absent (optional, Baxter for --model full: pip install 'example-robot-data==6.0.0')", "")]
    try:
        host.check_display()
        rows.append(("display", "present (--gui)", ""))
    except host.GuiUnavailable as e:
        rows.append(("display", f"absent (optional, for --gui): {e}", ""))
    return rows


def report() -> list[tuple[str, str, str]]:
    """(part, version, fix) for each part; fix is empty when the part works."""
    rows = [("Python", sys.version.split()[0],
             "" if sys.version_info >= (3, 11) else "midca needs Python >= 3.11")]
    rows += _swi()
    rows.append(_module("clingo", "clingo"))
    rows.append(_module("numpy", "numpy"))
    rows.append(_module("pybullet", "pybullet"))
    rows.append(_module("cyclonedds", "cyclonedds"))
    rows.append(_rclpy())
    rows += _robot_options()
    return rows

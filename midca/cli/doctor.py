"""`midca doctor`: is every part midca needs installed, and does it work?

Each part is imported or started here, one at a time (ROS 2's in a child process),
so that a missing part is reported with its fix rather than ending the command.
"""
from __future__ import annotations

import argparse
import importlib
import importlib.metadata as metadata
import json
import os
import re
import subprocess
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


# midca's interface packages (robot/interfaces/, built into the venv by scripts/setup.sh),
# each with its types as `msg.Name` or `action.Name`.
INTERFACES = {"baxter_core_msgs": ["msg.JointCommand"],
              "midca_msgs": ["action.Skill", "msg.ObjectsSeen"]}
ROS_CHILD = "import json; from midca.cli import doctor; print(json.dumps(doctor.ros_rows()))"


def _ros() -> list[tuple[str, str, str]]:
    """rclpy's rows, found by a child process of this venv's Python.

    rcl ends the process that loads it when RMW_IMPLEMENTATION names a middleware it
    was not given, and doctor must outlive that.  The child's discovery stays on
    loopback, in a domain of its own, so that no other ROS 2 process sees the check.
    """
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(100 + os.getpid() % 100)}
    try:
        r = subprocess.run([sys.executable, "-c", ROS_CHILD], env=env, capture_output=True,
                           text=True, timeout=60)
        if r.returncode == 0:
            return [tuple(row) for row in json.loads(r.stdout.splitlines()[-1])]
        said = (r.stderr.strip().splitlines() or [f"exit code {r.returncode}"])[-1]
        said = re.sub(r"^\[\w+\] \[[\d.]+\] \[[\w.]+\]: ", "", said)    # ROS 2's log prefix
    except subprocess.TimeoutExpired:
        said = "no answer within 60 s"
    asked = os.environ.get("RMW_IMPLEMENTATION")
    fix = (f"unset RMW_IMPLEMENTATION={asked} to use rmw_fastrtps_cpp, the one scripts/setup.sh installs"
           if asked else SETUP)
    return [("rclpy", _version("ros-jazzy-rclpy"), ""),
            ("middleware", "", f"ROS 2 does not start: {said}; {fix}")]


def ros_rows() -> list[tuple[str, str, str]]:
    """rclpy, whether its middleware starts, and midca's interface packages (run in the child)."""
    try:
        rclpy = importlib.import_module("rclpy")
    except Exception as e:             # any failure to import is what doctor reports
        return [("rclpy", "", f"cannot import rclpy ({e.__class__.__name__}: {e}); {SETUP}")]
    return [("rclpy", _version("ros-jazzy-rclpy"), ""), _middleware(rclpy),
            *(interface(package, types) for package, types in INTERFACES.items())]


def _middleware(rclpy) -> tuple[str, str, str]:
    """Start ROS 2 once, with a node, and say which middleware ran."""
    context = rclpy.Context()
    try:
        rclpy.init(context=context)
        rclpy.create_node("midca_doctor", context=context).destroy_node()
        return "middleware", f"{rclpy.get_rmw_implementation_identifier()} (starts)", ""
    except Exception as e:             # rclpy's RCLError, or the middleware's own
        return "middleware", "", f"ROS 2 does not start ({e.__class__.__name__}: {e}); {SETUP}"
    finally:
        context.try_shutdown()


def interface(package: str, types: list[str]) -> tuple[str, str, str]:
    """(package, what it has, fix): each type imports and serialises, so its C type support loads."""
    from rclpy.serialization import serialize_message
    try:
        for name in types:
            kind, type_name = name.split(".")
            cls = getattr(importlib.import_module(f"{package}.{kind}"), type_name)
            for message in (cls.Goal, cls.Result, cls.Feedback) if kind == "action" else (cls,):
                serialize_message(message())
    except Exception as e:             # not built, or built without its libraries
        return package, "", f"cannot use {package}.{name} ({e.__class__.__name__}: {e}); {SETUP}"
    return package, "built: " + ", ".join(name.replace(".", "/") for name in types), ""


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
    rows += _ros()
    test_reader = _module("cyclonedds", "cyclonedds")     # the tests' plain DDS reader only
    rows.append(("cyclonedds", f"{test_reader[1]} (for the tests)" if not test_reader[2]
                 else "absent (for the tests only; scripts/setup.sh installs it)", ""))
    rows += _robot_options()
    return rows

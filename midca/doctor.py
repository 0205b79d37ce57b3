"""`midca doctor`: is every part midca needs installed, and does it work?"""
from __future__ import annotations

import contextlib
import ctypes
import importlib
import importlib.metadata as metadata
import os
import sys

SETUP = "run `make test` or scripts/setup.sh in the midca repository"


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "?"


@contextlib.contextmanager
def _quiet():
    """Silence what C extensions print at import (pybullet prints its build time)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)     # C's own buffers, before the streams come back
        for fd, copy in ((1, saved[0]), (2, saved[1])):
            os.dup2(copy, fd)
            os.close(copy)


def _module(name: str, dist: str, fix: str = SETUP) -> tuple[str, str, str]:
    try:
        with _quiet():
            importlib.import_module(name)
    except Exception as e:             # any failure to import is what doctor reports
        return name, "", f"cannot import {name} ({e.__class__.__name__}: {e}); {fix}"
    return name, _version(dist), ""


def _swi() -> list[tuple[str, str, str]]:
    from midca import prolog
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
    return rows

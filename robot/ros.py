"""rclpy for midca: the environment it runs in, start and stop, and bounded waits.

Unless the user says otherwise, midca's ROS 2 traffic stays on this machine: a private
domain id (ROS_DOMAIN_ID, 42 unless set) and discovery on loopback only
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless set).  robot/README.md says how to point
midca at a real robot's network instead.  Both must be in the environment before
rclpy starts the middleware (Fast DDS, the only middleware the wheels ship).
"""
from __future__ import annotations

import contextlib
import os
import sys
import time
from pathlib import Path
from typing import Callable

from midca.errors import MidcaError

DOMAIN_ID = "42"                # midca's private ROS 2 domain, unless ROS_DOMAIN_ID is set
MARK = "_ROS_WHEELS_BOOTSTRAP_COMPLETE"   # set, with LD_LIBRARY_PATH, by the wheels' launcher


def environment(env: dict | None = None) -> dict:
    """The environment midca's ROS 2 processes run in: `env` (default os.environ, changed in
    place) with the private domain and loopback discovery unless they are set already."""
    env = os.environ if env is None else env
    env.setdefault("ROS_DOMAIN_ID", DOMAIN_ID)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return env


def child_environment(env: dict | None = None) -> dict:
    """A copy of the environment for a child process, with midca's ROS 2 settings.

    The ROS 2 wheels make each Python of their venv start twice: the first start sets
    LD_LIBRARY_PATH to the venv's ROS 2 libraries, marks the environment (MARK) and starts
    again.  A child that is a Python of another venv would see the mark, skip its own
    start-up and fail on this venv's libraries; without both, any Python sets itself up.
    A library path without the mark is the user's own, and stays."""
    env = dict(os.environ if env is None else env)
    if env.pop(MARK, None) is not None:
        env.pop("LD_LIBRARY_PATH", None)
    return environment(env)


SHM = Path("/dev/shm")
LOCKS = ("_el", "_sl")          # Fast DDS's lock files beside each segment and port


def zombie_shared_memory(shm: Path = SHM) -> list[Path]:
    """What a killed Fast DDS participant left in /dev/shm: the segments and ports whose lock
    files no live process holds (a live owner keeps an flock on them; death releases it)."""
    import fcntl
    zombies = []
    for lock in sorted(shm.glob("fastrtps_*")):
        if not lock.name.endswith(LOCKS):
            continue
        try:
            with open(lock, "rb") as f:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)      # free: nobody holds it
                fcntl.flock(f, fcntl.LOCK_UN)
        except BlockingIOError:
            continue                                              # in use
        except OSError:
            continue                                              # gone meanwhile, or not ours
        zombies.append(lock)
    return zombies


def clean_shared_memory(shm: Path = SHM) -> int:
    """Remove what killed Fast DDS participants left in /dev/shm (never what a live process
    uses); the number of files removed.  `fastdds shm clean` does the same, where the wheels
    ship it (not all do)."""
    removed = 0
    for lock in zombie_shared_memory(shm):
        base = lock.with_name(lock.name[:-3])
        for path in (lock, base):
            with contextlib.suppress(FileNotFoundError, PermissionError):
                path.unlink()
                removed += 1
    return removed


class RosUnavailable(MidcaError):
    """ROS 2 cannot start here; the message says why and what to do."""


def check() -> None:
    """RosUnavailable unless rclpy, midca's interfaces and the middleware asked for are here.

    rcl ends the whole process when RMW_IMPLEMENTATION names a middleware it lacks, so that
    is checked first, in Python; the wheels ship Fast DDS (rmw_fastrtps_cpp) only."""
    import importlib.util
    missing = [m for m in ("rclpy", "sensor_msgs", "baxter_core_msgs", "midca_msgs")
               if importlib.util.find_spec(m) is None]
    if missing:
        raise RosUnavailable(f"ROS 2 is not set up in this Python ({', '.join(missing)} missing): "
                             "run scripts/setup.sh in the midca repository")
    rmw, libraries = os.environ.get("RMW_IMPLEMENTATION"), Path(sys.prefix) / "lib"
    if rmw and (libraries / "librmw_fastrtps_cpp.so").exists() and not (libraries / f"lib{rmw}.so").exists():
        raise RosUnavailable(f"RMW_IMPLEMENTATION={rmw}, which is not installed here: unset it to use "
                             "rmw_fastrtps_cpp, the middleware scripts/setup.sh installs")


@contextlib.contextmanager
def started(args: list[str] | None = None):
    """rclpy started in this process (with midca's environment), and shut down after.

    rclpy's own signal handlers are not installed: the caller decides what SIGINT and
    SIGTERM do (the robot node stops its loop and shuts down cleanly)."""
    environment()
    check()
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    context = rclpy.Context()
    rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        context.try_shutdown()


def wait(done: Callable[[], bool], executor, timeout: float, step: float = 0.05) -> bool:
    """Spin `executor` until `done()` or `timeout` seconds pass; whether it is done."""
    deadline = time.monotonic() + max(0.0, timeout)
    while not done():
        left = deadline - time.monotonic()
        if left <= 0:
            return done()
        executor.spin_once(timeout_sec=min(step, left))
    return True


# -- looking at the bus (`midca ros`) ------------------------------------------------------

def message_class(type_name: str):
    """The Python class of a ROS 2 interface type, `pkg/msg/Name` (as the graph names it).

    ValueError when its package is not installed in this Python."""
    import importlib
    package, kind, name = (type_name.split("/") + ["", ""])[:3]
    try:
        return getattr(importlib.import_module(f"{package}.{kind}"), name)
    except (ImportError, AttributeError, ValueError):
        raise ValueError(f"the type {type_name} is not installed here (its Python package "
                         f"{package!r} is missing)") from None


def to_plain(value):
    """A ROS 2 message as plain data for JSON or people: messages become dicts of their
    fields in definition order, arrays lists; numbers and text stay."""
    if hasattr(value, "get_fields_and_field_types"):
        return {name: to_plain(getattr(value, name)) for name in value.get_fields_and_field_types()}
    if isinstance(value, (list, tuple)) or type(value).__name__ in ("ndarray", "array"):
        return [to_plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    if hasattr(value, "item"):               # numpy scalars
        return value.item()
    return value

"""The environment to give a child process started from this venv's Python.

The ROS 2 wheels' bootstrapper (``ros_wheels_bootstrapper.pth``) makes every Python
of a venv that holds them start twice: the first start sets ``LD_LIBRARY_PATH`` to
that venv's ROS 2 libraries, marks the environment with
``_ROS_WHEELS_BOOTSTRAP_COMPLETE=1`` and re-launches itself.  A child process
inherits both.  A child Python of the same venv is fine with that, but one of
another venv sees the mark, skips its own start-up and runs with this venv's
libraries, and fails.  Give such a child ``clean_child_env(os.environ)``; a Python
of any ROS 2 venv then sets its own library path up again.
"""
from __future__ import annotations

from collections.abc import Mapping

MARK = "_ROS_WHEELS_BOOTSTRAP_COMPLETE"


def clean_child_env(env: Mapping[str, str]) -> dict[str, str]:
    """A copy of `env` without the bootstrapper's mark and the library path it set.

    A library path in an environment without the mark is not the bootstrapper's
    (this Python did not come from a ROS 2 venv), so it is kept.
    """
    if MARK not in env:
        return dict(env)
    return {name: value for name, value in env.items() if name not in (MARK, "LD_LIBRARY_PATH")}

"""The Baxter models `Sim` can load, and what it must know of each one's gripper.

Two models share Baxter's arm joints (`left_s0` ... `right_w2`, same offsets and limits)
and differ in everything else:

* `simple` (the default): the primitive-shape robot that `baxter.py` writes, with a plain
  parallel gripper;
* `full`: Rethink's URDF with meshes and the electric gripper, as shipped by the PyPI
  package `example-robot-data` (an optional extra: `pip install 'midca[full]'`).

The skills work from the gripper point (the IK end effector) and from the few numbers of a
`Model`: where the palm and the finger tips are relative to that point, which joints and
links make up each finger, and which way each finger opens.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from midca.robot import baxter

NAMES = ("simple", "full")
# Where example-robot-data puts Baxter, below a site-packages folder.
FULL_SHARE = Path("cmeel.prefix", "share")
FULL_URDF = Path("example-robot-data", "robots", "baxter_description", "urdf", "baxter.urdf")


class ModelUnavailable(RuntimeError):
    """The model asked for cannot be loaded here; the message says how to get it."""


@dataclass(frozen=True)
class Model:
    """A Baxter model as `Sim` sees it.

    A finger's joint value q is 0 when the gripper is closed and `sign * open_q` when wide
    open; `palm_above` and `tips_below` are the distances from the gripper point, along the
    gripper, to the palm's face and to the finger tips.
    """
    name: str
    urdf: Path
    search_path: str | None          # for the URDF's package:// meshes
    finger_joint: str                # format with arm ("left") and side ("l" or "r")
    finger_links: tuple[str, ...]    # the links that touch what a finger holds, formatted too
    sign: dict                       # side -> +1 or -1: which way opening moves the joint
    open_q: float
    effort: float
    velocity: float
    palm_above: float
    tips_below: float

    def fingers(self, arm: str) -> list[str]:
        """The two finger joints of an arm, left finger first."""
        return [self._name(self.finger_joint, arm, side) for side in ("l", "r")]

    def finger_contacts(self, arm: str) -> list[list[str]]:
        """For each finger of an arm, the names of the links that count as that finger."""
        return [[self._name(f, arm, side) for f in self.finger_links] for side in ("l", "r")]

    @staticmethod
    def _name(pattern: str, arm: str, side: str) -> str:
        return pattern.format(arm=arm, a=arm[0], side=side)


def simple(folder: Path) -> Model:
    """The primitive-shape Baxter, its URDF written into `folder`."""
    path = Path(folder) / "baxter.urdf"
    baxter.urdf(path)
    return Model("simple", path, None, "{arm}_gripper_{side}_finger_joint",
                 ("{arm}_gripper_{side}_finger",), {"l": 1, "r": 1}, baxter.FINGER_OPEN,
                 baxter.FINGER_EFFORT, baxter.FINGER_VELOCITY,
                 palm_above=baxter.GRIPPER_POINT_OFFSET,
                 tips_below=baxter.FINGER[2] - baxter.GRIPPER_POINT_OFFSET)


def find_full(paths=None) -> Path | None:
    """The folder to add to PyBullet's search path for the full model, or None."""
    for entry in (sys.path if paths is None else paths):
        share = Path(entry or ".") / FULL_SHARE
        if (share / FULL_URDF).is_file():
            return share
    return None


def full(paths=None) -> Model:
    """Rethink's Baxter from example-robot-data, with the electric gripper's paddle tips.

    The numbers below are read off that URDF: the gripper point (`left_gripper`) is 0.1327 m
    past the gripper base; each paddle tip reaches 0.0035 m beyond it and starts 0.0335 m
    short of it, and nothing lies between the fingers for 0.09 m above the tips; a finger
    travels 0.020833 m, opening the paddles from 1.6 to 5.8 cm apart.
    """
    share = find_full(paths)
    if share is None:
        raise ModelUnavailable(
            "the full Baxter model needs the package example-robot-data (about 131 MB), "
            "which is not installed; install it with: pip install 'example-robot-data==6.0.0' "
            "(midca's `full` extra), or run without --model full")
    return Model("full", share / FULL_URDF, str(share), "{a}_gripper_{side}_finger_joint",
                 ("{a}_gripper_{side}_finger", "{a}_gripper_{side}_finger_tip"),
                 {"l": 1, "r": -1}, 0.020833, 20.0, 0.2, palm_above=0.09, tips_below=0.0035)


def load(name: str, folder: Path) -> Model:
    """The model called `name`; `simple` writes its URDF into `folder`."""
    if name == "simple":
        return simple(folder)
    if name == "full":
        return full()
    raise ModelUnavailable(f"unknown robot model {name!r}; known: {', '.join(NAMES)}")

"""A Baxter made of boxes and cylinders, as a URDF generated from a table of joints.

Rethink's own URDF needs meshes (tens of megabytes); the simulation needs only the
kinematics, rough masses and collision volumes, so this module writes a stand-in with the
real robot's joint names, offsets, limits, efforts and speeds, as in Rethink's URDF
(baxter_description; the `full` model is that URDF, and tests/test_robot_models.py
compares the two), except s1's effort: 100 N m here, 50 there.  What is kept from the
real robot:

* every arm joint turns about its own local z axis;
* the frames of the "pitch" joints (s1, e1, w1) are turned so that their z axis is
  horizontal, and the "roll" joints after them (e0, w0, w2) are turned back so that their
  z axis runs along the arm.  With these turns, all joints at zero put the arm straight
  out, level, 45 degrees from the torso's front; the arm then reaches a table in front of
  the robot by bending s1, e1 and w1 (`Sim` checks that with IK);
* the arms are mounted on the torso at (0.024645, +-0.219645, 0.118588), turned +-45
  degrees about z, left arm on +y;
* a hand 0.11355 m past w2, and a "gripper point" 0.025 m past the hand.

What is not real: the geometry (one cylinder a link, from its joint to the next joint), the
inertias (those of the cylinders and boxes, from the masses in the table), the head
(a box on the pan joint), and the gripper: a plain parallel gripper of two prismatic
fingers, each 0.045 m long, hanging from the hand; the gripper point is halfway down the
fingers, so "put the gripper point at P" means "close the fingers around P".
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

HALF_PI = math.pi / 2


@dataclass(frozen=True)
class Joint:
    """One arm joint and the link it moves (the link is named after the real Baxter's)."""
    name: str                        # without the arm prefix: "s0"
    link: str                        # the child link, without the arm prefix
    xyz: tuple[float, float, float]  # the joint's origin in the parent link's frame
    rpy: tuple[float, float, float]  # the turn of the joint's frame; see the module doc
    lower: float
    upper: float
    effort: float
    velocity: float
    mass: float                      # of the child link, kg
    radius: float                    # of the child link's cylinder, m


# Offsets, limits, efforts and speeds as in Rethink's URDF (but s1's effort, 100 here and 50
# there); masses shoulder to wrist.
# Each link's cylinder runs from its own joint to the origin of the next joint (the wrist's
# runs to the hand), so a link's shape follows from the next row's offset.
ARM: tuple[Joint, ...] = (
    Joint("s0", "upper_shoulder", (0.055695, 0, 0.011038), (0, 0, 0),
          -1.70168, 1.70168, 50, 1.5, 5.70, 0.065),
    Joint("s1", "lower_shoulder", (0.069, 0, 0.27035), (-HALF_PI, 0, 0),
          -2.147, 1.047, 100, 1.5, 3.23, 0.060),
    Joint("e0", "upper_elbow", (0.102, 0, 0), (HALF_PI, 0, HALF_PI),
          -3.05418, 3.05418, 50, 1.5, 4.31, 0.050),
    Joint("e1", "lower_elbow", (0.069, 0, 0.26242), (-HALF_PI, -HALF_PI, 0),
          -0.05, 2.618, 50, 1.5, 2.07, 0.050),
    Joint("w0", "upper_forearm", (0.10359, 0, 0), (HALF_PI, 0, HALF_PI),
          -3.059, 3.059, 15, 4.0, 2.25, 0.045),
    Joint("w1", "lower_forearm", (0.01, 0, 0.2707), (-HALF_PI, -HALF_PI, 0),
          -1.571, 2.094, 15, 4.0, 1.61, 0.045),
    Joint("w2", "wrist", (0.115975, 0, 0), (HALF_PI, 0, HALF_PI),
          -3.059, 3.059, 15, 4.0, 0.35, 0.040),
)

ARMS = ("left", "right")
MOUNT_XYZ = {"left": (0.024645, 0.219645, 0.118588), "right": (0.024645, -0.219645, 0.118588)}
MOUNT_YAW = {"left": math.pi / 4, "right": -math.pi / 4}
HAND_OFFSET = 0.11355        # hand frame past w2, along the wrist's z
GRIPPER_POINT_OFFSET = 0.025  # gripper point past the hand
HAND_MASS = 0.19

HEAD_XYZ = (0.06, 0, 0.686)
HEAD_LIMIT = HALF_PI

# The gripper.  A finger's joint value is how far its inner face is from the hand's
# centre line: 0 is closed (the two faces touch), FINGER_OPEN is wide open (8 cm apart,
# room for a 4.5 cm block and a centimetre of error either side).
PALM = (0.04, 0.11, 0.02)                 # x, y, z of the palm box, just above the hand frame
FINGER = (0.02, 0.01, 0.045)              # width (x), thickness (y), length (z)
FINGER_OPEN = 0.04
FINGER_EFFORT = 40.0                      # N
FINGER_VELOCITY = 0.2                     # m/s
FINGER_MASS = 0.02

# Baxter's "untucked" pose: both arms bent, hands in front of the body.  Used as the start
# pose and as the rest pose that IK's null space pulls towards.
READY = {
    "left": dict(s0=-0.08, s1=-1.0, e0=-1.19, e1=1.94, w0=0.67, w1=1.03, w2=-0.50),
    "right": dict(s0=0.08, s1=-1.0, e0=1.19, e1=1.94, w0=-0.67, w1=1.03, w2=0.50),
}


def arm_joints(arm: str) -> list[str]:
    """The seven joint names of an arm, shoulder to wrist: left_s0 ... left_w2."""
    return [f"{arm}_{j.name}" for j in ARM]


def finger_joints(arm: str) -> list[str]:
    return [f"{arm}_gripper_l_finger_joint", f"{arm}_gripper_r_finger_joint"]


def gripper_link(arm: str) -> str:
    """The name of the gripper point's link, the end effector for IK."""
    return f"{arm}_gripper"


# ---- the pieces of URDF text --------------------------------------------------------------

def _v(values) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _box_inertia(m: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12


def _cylinder_inertia(m: float, r: float, length: float) -> tuple[float, float, float]:
    side = m * (3 * r * r + length * length) / 12
    return side, side, m * r * r / 2


def _inertial(mass: float, diag, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    ixx, iyy, izz = (max(i, 1e-7) for i in diag)
    return (f'    <inertial><origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/><mass value="{mass:.6g}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>'
            f'</inertial>\n')


def _shape(geometry: str, xyz=(0, 0, 0), rpy=(0, 0, 0), color: str = "grey",
           collide: bool = True) -> str:
    origin = f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'
    text = (f'    <visual>{origin}<geometry>{geometry}</geometry>'
            f'<material name="{color}"/></visual>\n')
    if collide:
        text += f'    <collision>{origin}<geometry>{geometry}</geometry></collision>\n'
    return text


def _box(size) -> str:
    return f'<box size="{_v(size)}"/>'


def _cylinder(radius: float, length: float) -> str:
    return f'<cylinder radius="{radius:.6g}" length="{length:.6g}"/>'


def _segment_link(name: str, mass: float, radius: float, end, color: str) -> str:
    """A link drawn as a cylinder from its own origin to `end`, a point in the (x, z) plane.

    Every offset in the joint table lies in its parent's x-z plane, so turning the cylinder
    (whose axis is z) about y by atan2(x, z) lays it along the offset.
    """
    x, _, z = end
    length = math.hypot(x, z)
    centre = (x / 2, 0, z / 2)
    rpy = (0, math.atan2(x, z), 0)
    return (f'  <link name="{name}">\n'
            + _inertial(mass, _cylinder_inertia(mass, radius, length), centre, rpy)
            + _shape(_cylinder(radius, length), centre, rpy, color)
            + '  </link>\n')


def _box_link(name: str, mass: float, size, xyz=(0, 0, 0), rpy=(0, 0, 0),
              color: str = "grey", collide: bool = True) -> str:
    return (f'  <link name="{name}">\n'
            + _inertial(mass, _box_inertia(mass, *size), xyz, rpy)
            + _shape(_box(size), xyz, rpy, color, collide)
            + '  </link>\n')


def _joint(name: str, kind: str, parent: str, child: str, xyz=(0, 0, 0), rpy=(0, 0, 0),
           axis=(0, 0, 1), limit: tuple[float, float, float, float] | None = None) -> str:
    text = (f'  <joint name="{name}" type="{kind}">\n'
            f'    <parent link="{parent}"/><child link="{child}"/>\n'
            f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n')
    if kind != "fixed":
        text += f'    <axis xyz="{_v(axis)}"/>\n'
    if limit is not None:
        lower, upper, effort, velocity = limit
        text += (f'    <limit lower="{lower:.6g}" upper="{upper:.6g}" '
                 f'effort="{effort:.6g}" velocity="{velocity:.6g}"/>\n'
                 f'    <dynamics damping="0.1" friction="0.0"/>\n')
    return text + '  </joint>\n'


def _torso() -> str:
    """The base link: torso box, a neck up to the head, and a pedestal down to the floor."""
    torso, pedestal, neck = (0.28, 0.32, 0.62), (0.12, 0.72), (0.03, 0.28)
    text = '  <link name="torso">\n' + _inertial(35.0, _box_inertia(35.0, *torso), (-0.04, 0, 0.1))
    text += _shape(_box(torso), (-0.04, 0, 0.1), color="red")
    text += _shape(_cylinder(*pedestal), (-0.04, 0, -0.21 - pedestal[1] / 2), color="dark")
    text += _shape(_cylinder(*neck), (0.0, 0, 0.41 + neck[1] / 2), color="dark", collide=False)
    return text + '  </link>\n'


def _head() -> str:
    text = _joint("head_pan", "revolute", "torso", "head", HEAD_XYZ,
                  limit=(-HEAD_LIMIT, HEAD_LIMIT, 10.0, 1.5))
    # The screen, tilted down a little as Baxter's face is.
    return text + _box_link("head", 0.55, (0.03, 0.28, 0.20), (0.09, 0, 0), (0, 0.3, 0),
                            color="dark")


def _arm(arm: str) -> str:
    text = _joint(f"{arm}_torso_arm_mount", "fixed", "torso", f"{arm}_arm_mount",
                  MOUNT_XYZ[arm], (0, 0, MOUNT_YAW[arm]))
    text += _box_link(f"{arm}_arm_mount", 0.01, (0.01, 0.01, 0.01), collide=False)
    parent = f"{arm}_arm_mount"
    for i, j in enumerate(ARM):
        child = f"{arm}_{j.link}"
        text += _joint(f"{arm}_{j.name}", "revolute", parent, child, j.xyz, j.rpy,
                       limit=(j.lower, j.upper, j.effort, j.velocity))
        # The wrist's cylinder stops where the palm begins.
        end = ARM[i + 1].xyz if i + 1 < len(ARM) else (0, 0, HAND_OFFSET - PALM[2])
        text += _segment_link(child, j.mass, j.radius, end, "dark" if i % 2 else "red")
        parent = child
    text += _joint(f"{arm}_hand", "fixed", parent, f"{arm}_hand", (0, 0, HAND_OFFSET))
    text += _box_link(f"{arm}_hand", HAND_MASS, PALM, (0, 0, -PALM[2] / 2), color="dark")
    # Fingers: the joint's origin is where the finger's centre sits when closed; the left
    # finger opens towards the hand's +y, the right towards -y.
    for side, sign in (("l", 1), ("r", -1)):
        name = f"{arm}_gripper_{side}_finger"
        text += _joint(f"{name}_joint", "prismatic", f"{arm}_hand", name,
                       (0, sign * FINGER[1] / 2, 0), axis=(0, sign, 0),
                       limit=(0.0, FINGER_OPEN, FINGER_EFFORT, FINGER_VELOCITY))
        text += _box_link(name, FINGER_MASS, FINGER, (0, 0, FINGER[2] / 2), color="grey")
    text += _joint(f"{arm}_gripper_point", "fixed", f"{arm}_hand", gripper_link(arm),
                   (0, 0, GRIPPER_POINT_OFFSET))
    text += (f'  <link name="{gripper_link(arm)}">\n'
             + _inertial(0.001, (1e-7, 1e-7, 1e-7)) + '  </link>\n')
    return text


MATERIALS = {"red": (0.6, 0.1, 0.1, 1), "dark": (0.15, 0.15, 0.15, 1), "grey": (0.7, 0.7, 0.7, 1)}


def urdf(path: str | Path | None = None) -> str:
    """The URDF text of the whole robot; written to `path` as well when one is given."""
    text = '<?xml version="1.0"?>\n<robot name="baxter">\n'
    for name, rgba in MATERIALS.items():
        text += f'  <material name="{name}"><color rgba="{_v(rgba)}"/></material>\n'
    text += _torso() + _head() + _arm("left") + _arm("right") + '</robot>\n'
    if path is not None:
        Path(path).write_text(text)
    return text

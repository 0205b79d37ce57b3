"""A simulated Baxter at a table of blocks and roofs, in PyBullet, with skills that report.

`Sim` loads a Baxter model (`models.py`: the primitive one of `baxter.py` or Rethink's
meshes; fixed base, at the origin), a table in front of it, and whatever objects are
added.  The skills (`reach`, `grasp`, `raise_`, `release`, `point`, `home`; the steps of
pick and place over objects: `approach`, `descend`, `take`, `carry_over`, `lower_to`,
`let_go`; and `pick`, `place`, `place_on`, `place_on_table` made of them) only command
joints and step the physics; each returns a `SkillResult` decided from what the
simulation then shows (where the gripper point is, which fingers touch what, where the
object went).  No skill moves an object by hand.

The hands reach, pointing down, the table's near part: x up to about 0.75 m on their own
side, less across the middle (`arm_for` picks the arm on an object's side).

How the arm is driven: a straight line in space from where the gripper point is to where
it should be, followed at a bounded speed.  Each control tick (60 Hz) a kinematic twin of
the robot, in a second PyBullet client of its own, is moved along the line by PyBullet's
IK (a few iterations a tick, starting from the twin's last solution, so it converges as
the line goes); the real arm's joint motors are given the twin's joint values.  IK on the
real robot directly would have to start from the real, lagging joint state and its
single-call answers are several millimetres off; resetting the real robot's joints to
iterate would be teleporting it.

Physics runs at 240 Hz.  Every loop is bounded by a number of simulated steps.
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from midca.robot import baxter, models
from midca.robot.host import check_display, quiet

with quiet():                         # PyBullet announces its build time on import
    import pybullet as p

HZ = 240
CONTROL_EVERY = 4                 # steps between control ticks: 60 Hz
GRAVITY = -9.81
# PyBullet's default is 50.  The 19 joint motors are constraints too, and most of a step
# goes into solving them; 30 still holds stacks and grasps, and steps about 1.5 times faster.
SOLVER_ITERATIONS = 30

FLOOR_Z = -0.93                   # Baxter's base frame is about 0.93 m above the floor
TABLE_TOP = -0.10                 # 10 cm under the torso's origin
TABLE_CENTRE = (0.75, 0.0)
TABLE_SIZE = (0.60, 1.20)         # depth (x), width (y): x from 0.45 to 1.05
# Where `add_block(xy=None)` may put things: the part of the table both hands reach with
# the gripper pointing down (IK is millimetre-exact there; beyond x = 0.75 it is not).
FREE_AREA = ((0.55, 0.70), (-0.25, 0.25))
MIN_GAP = 0.12                    # centre to centre, so open fingers fit between objects

FRICTION = {"finger": 1.5, "object": 1.0, "table": 0.8}
GRIP_FORCE = 8.0                  # N a finger; squeezing harder makes PyBullet jitter

BLOCK_MASS = 0.1
ROOF_MASS = 0.08

APPROACH = 0.12                   # how high above an object the hand comes in and leaves
LIFT = 0.15                       # how high `pick` lifts
PLACE_DROP = 0.004                # how far above its resting place `place` lets go
COLORS = [(0.85, 0.2, 0.2, 1), (0.2, 0.5, 0.9, 1), (0.2, 0.75, 0.3, 1), (0.95, 0.8, 0.2, 1),
          (0.6, 0.3, 0.8, 1), (0.95, 0.5, 0.1, 1), (0.3, 0.8, 0.8, 1), (0.9, 0.4, 0.7, 1)]


@dataclass(frozen=True)
class SkillResult:
    """What a skill did: ok, or why not (the reason says what the simulation showed)."""
    ok: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


@dataclass
class _Object:
    name: str
    body: int
    kind: str           # "block" or "roof"
    width: float        # of the square footprint
    height: float
    grip: float         # the gripper point's height above the object's centre for a grasp


def _down(yaw: float = 0.0) -> tuple[float, float, float, float]:
    """The gripper pointing straight down, fingers closing along the world's y turned by yaw."""
    return p.getQuaternionFromEuler((math.pi, 0.0, yaw))


def _grip_height(model: models.Model, height: float, palm_clearance: float,
                 tip_clearance: float = 0.0125) -> float:
    """Where the gripper point goes, above an object's centre, to close the fingers on it.

    As low as it can be with the palm `palm_clearance` above the object's top, but not so
    low that the finger tips come within `tip_clearance` of whatever the object stands on.
    For a 4.5 cm block and the simple model both give 1 cm: 1.25 cm of air above it and
    below the finger tips.
    """
    return max(height / 2 + palm_clearance - model.palm_above,
               -height / 2 + tip_clearance + model.tips_below)


class Sim:
    """Baxter, a table and objects in one PyBullet world.

    `gui=False` runs headless (p.DIRECT); `seed` drives the one random choice, where
    `add_block`/`add_roof` put an object when no place is given; `model` is one of
    `models.NAMES` (`full` raises `models.ModelUnavailable` when it is not installed).
    """

    def __init__(self, gui: bool = False, seed: int = 0, model: str = "simple") -> None:
        self.rng = np.random.default_rng(seed)
        with tempfile.TemporaryDirectory() as tmp:
            self.model = models.load(model, Path(tmp))     # before any window opens
            if gui:
                check_display()
            self.client = p.connect(p.GUI if gui else p.DIRECT)
            self.twin = p.connect(p.DIRECT)       # the kinematic twin, for IK only
            self._load_robot()
        self.sim_time = 0.0
        self.steps = 0
        self.watchers: list = []              # called after every step(): f(sim)
        self.objects: dict[str, _Object] = {}
        self.held: dict[str, str | None] = {arm: None for arm in baxter.ARMS}
        self._orn = {arm: _down() for arm in baxter.ARMS}
        c = self.client
        self._index_joints()
        self._build_scene()
        self._fingertips = {arm: [[self.link[n] for n in names]
                                  for names in self.model.finger_contacts(arm)]
                            for arm in baxter.ARMS}
        for arm in baxter.ARMS:
            for i in sum(self._fingertips[arm], []):
                p.changeDynamics(self.robot, i, lateralFriction=FRICTION["finger"],
                                 spinningFriction=0.01, physicsClientId=c)
        # A real parallel gripper moves both fingers with one screw.  Two independent finger
        # motors pushing with equal force leave a held object free to slide sideways with
        # them, so a gear constraint keeps the two fingers' openings equal.
        sign = self.model.sign
        for arm in baxter.ARMS:
            left, right = self._finger_links(arm)
            gear = p.createConstraint(self.robot, left, self.robot, right, p.JOINT_GEAR,
                                      (0, 1, 0), (0, 0, 0), (0, 0, 0), physicsClientId=c)
            p.changeConstraint(gear, gearRatio=-sign["l"] * sign["r"], erp=0.2, maxForce=200,
                               physicsClientId=c)
        # Start in the ready pose, fingers open, every motor holding its joint.
        start = {f"{arm}_{j}": q for arm, pose in baxter.READY.items() for j, q in pose.items()}
        for arm in baxter.ARMS:
            start.update(zip(self.model.fingers(arm), self._opening(self.model.open_q)))
        for name, q in start.items():
            p.resetJointState(self.robot, self.joint[name], q, physicsClientId=c)
        for name in self.movable:
            p.setJointMotorControl2(self.robot, self.joint[name], p.POSITION_CONTROL,
                                    targetPosition=start.get(name, 0.0),
                                    force=self.limits[name][2], physicsClientId=c)

    # ---- set-up --------------------------------------------------------------------------

    def _load_robot(self) -> None:
        c, model = self.client, self.model
        p.setGravity(0, 0, GRAVITY, physicsClientId=c)
        p.setTimeStep(1.0 / HZ, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS, physicsClientId=c)
        if model.search_path:
            for client in (c, self.twin):
                p.setAdditionalSearchPath(model.search_path, physicsClientId=client)
        flags = p.URDF_USE_INERTIA_FROM_FILE          # the URDF's inertias, not PyBullet's guess
        with quiet():                                 # PyBullet's own warnings about the file
            self.robot = p.loadURDF(str(model.urdf), useFixedBase=True, flags=flags,
                                    physicsClientId=c)
            self._twin_robot = p.loadURDF(str(model.urdf), useFixedBase=True,
                                          physicsClientId=self.twin)

    def _opening(self, q: float) -> list[float]:
        """The two finger joint values for an opening q (0 closed, model.open_q wide open)."""
        return [self.model.sign[side] * q for side in ("l", "r")]

    def _index_joints(self) -> None:
        self.joint: dict[str, int] = {}     # joint name -> index
        self.link: dict[str, int] = {}      # link name -> index (the joint's)
        self.movable: list[str] = []
        self.limits: dict[str, tuple[float, float, float, float]] = {}
        for i in range(p.getNumJoints(self.robot, physicsClientId=self.client)):
            info = p.getJointInfo(self.robot, i, physicsClientId=self.client)
            name, link = info[1].decode(), info[12].decode()
            self.joint[name], self.link[link] = i, i
            if info[2] != p.JOINT_FIXED:
                self.movable.append(name)
                self.limits[name] = (info[8], info[9], info[10], info[11])
        self._lower = [self.limits[n][0] for n in self.movable]
        self._upper = [self.limits[n][1] for n in self.movable]

    def _build_scene(self) -> None:
        c = self.client
        floor = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.floor = p.createMultiBody(0, floor, basePosition=(0, 0, FLOOR_Z), physicsClientId=c)
        half = (TABLE_SIZE[0] / 2, TABLE_SIZE[1] / 2, (TABLE_TOP - FLOOR_Z) / 2)
        centre = (TABLE_CENTRE[0], TABLE_CENTRE[1], (TABLE_TOP + FLOOR_Z) / 2)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        look = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=(0.55, 0.4, 0.25, 1),
                                   physicsClientId=c)
        self.table = p.createMultiBody(0, shape, look, basePosition=centre, physicsClientId=c)
        p.changeDynamics(self.table, -1, lateralFriction=FRICTION["table"], physicsClientId=c)

    def _finger_links(self, arm: str | None = None) -> list[int]:
        arms = [arm] if arm else list(baxter.ARMS)
        return [self.joint[n] for a in arms for n in self.model.fingers(a)]

    def close(self) -> None:
        for client in (self.client, self.twin):
            if p.isConnected(client):
                p.disconnect(client)

    def __enter__(self) -> "Sim":
        return self

    def __exit__(self, *_) -> None:
        self.close()

    # ---- objects -------------------------------------------------------------------------

    def add_block(self, name: str, xy: tuple[float, float] | None = None, size: float = 0.045,
                  color: tuple[float, float, float, float] | None = None,
                  on: str | None = None) -> None:
        """A cube of side `size` on the table at `xy` (a free random spot if None), or on `on`."""
        half = [size / 2] * 3
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        look = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=self._color(color),
                                   physicsClientId=self.client)
        self._add(_Object(name, -1, "block", size, size, _grip_height(self.model, size, 0.0125)),
                  shape, look, BLOCK_MASS, xy, on)

    def add_roof(self, name: str, xy: tuple[float, float] | None = None, size: float = 0.045,
                 height: float = 0.06, color: tuple[float, float, float, float] | None = None,
                 on: str | None = None) -> None:
        """A roof: a square post with a four-sided point on top, one convex shape.

        A shape that is all point slips out of parallel fingers (its faces push it away); the
        straight-sided lower two thirds give the fingers something to hold, and the point
        still says that nothing goes on top.
        """
        w, walls = size / 2, height * 2 / 3
        bottom = -height / 2
        corners = [(sx * w, sy * w, z) for z in (bottom, bottom + walls)
                   for sx in (-1, 1) for sy in (-1, 1)]
        points = corners + [(0.0, 0.0, height / 2)]
        shape = p.createCollisionShape(p.GEOM_MESH, vertices=points, physicsClientId=self.client)
        faces = [0, 1, 3, 0, 3, 2, 4, 7, 5, 4, 6, 7,                 # bottom, top of the walls
                 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3,
                 4, 5, 8, 5, 7, 8, 7, 6, 8, 6, 4, 8]                   # walls, roof
        look = p.createVisualShape(p.GEOM_MESH, vertices=points, indices=faces,
                                   rgbaColor=self._color(color), physicsClientId=self.client)
        # Only the apex is above the palm: 6 mm of air over it is enough.
        self._add(_Object(name, -1, "roof", size, height,
                          _grip_height(self.model, height, 0.006)),
                  shape, look, ROOF_MASS, xy, on)

    def _color(self, color):
        return color if color is not None else COLORS[len(self.objects) % len(COLORS)]

    def _add(self, obj: _Object, shape: int, look: int, mass: float, xy, on) -> None:
        if obj.name in self.objects:
            raise ValueError(f"there is already an object called {obj.name!r}")
        if on is not None:
            below = self.objects[on]
            x, y, z = self.pose(on)
            z += below.height / 2 + obj.height / 2
        else:
            x, y = self.free_spot(obj.width) if xy is None else self._check_spot(xy, obj.width)
            z = TABLE_TOP + obj.height / 2
        obj.body = p.createMultiBody(mass, shape, look, basePosition=(x, y, z),
                                     physicsClientId=self.client)
        p.changeDynamics(obj.body, -1, lateralFriction=FRICTION["object"],
                         spinningFriction=0.002, rollingFriction=0.0, physicsClientId=self.client)
        self.objects[obj.name] = obj

    def _check_spot(self, xy, width: float) -> tuple[float, float]:
        x, y = xy
        (x0, y0), (dx, dy) = TABLE_CENTRE, (TABLE_SIZE[0] / 2 - width, TABLE_SIZE[1] / 2 - width)
        if abs(x - x0) > dx or abs(y - y0) > dy:
            raise ValueError(f"({x}, {y}) is not on the table")
        for other in self.objects:
            ox, oy, _ = self.pose(other)
            gap = (width + self.objects[other].width) / 2
            if abs(ox - x) < gap and abs(oy - y) < gap:
                raise ValueError(f"({x}, {y}) is taken by {other}")
        return float(x), float(y)

    def free_spot(self, width: float, side: str | None = None) -> tuple[float, float]:
        """A random free place in FREE_AREA, on one arm's side of it if `side` names the arm."""
        (x0, x1), (y0, y1) = FREE_AREA
        if side is not None:                    # each arm reaches its own side best
            y0, y1 = (0.0, y1) if side == "left" else (y0, 0.0)
        taken = [self.pose(n)[:2] for n in self.objects]
        for _ in range(1000):
            x, y = self.rng.uniform(x0, x1), self.rng.uniform(y0, y1)
            if all(math.hypot(x - ox, y - oy) >= max(MIN_GAP, width) for ox, oy in taken):
                return float(x), float(y)
        raise ValueError("no free place left on the table")

    def pose(self, name: str) -> tuple[float, float, float]:
        """Where an object's centre is now."""
        pos, _ = p.getBasePositionAndOrientation(self.objects[name].body, physicsClientId=self.client)
        return tuple(pos)

    def yaw(self, name: str) -> float:
        _, orn = p.getBasePositionAndOrientation(self.objects[name].body, physicsClientId=self.client)
        return p.getEulerFromQuaternion(orn)[2]

    def top(self, name: str) -> float:
        """The height of an object's top face (for a roof, of its apex)."""
        return self.pose(name)[2] + self.objects[name].height / 2

    def arm_for(self, name: str) -> str:
        """The arm on the object's side of the robot (each reaches its own side best)."""
        return "left" if self.pose(name)[1] >= 0 else "right"

    # ---- the robot's state ---------------------------------------------------------------

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.client)
        self.steps += n
        self.sim_time = self.steps / HZ
        for watch in self.watchers:          # e.g. the robot node, publishing joint states
            watch(self)

    def joint_states(self) -> tuple[list[str], list[float], list[float], list[float]]:
        """(names, positions, velocities, efforts) of every movable joint, in URDF order."""
        idx = [self.joint[n] for n in self.movable]
        states = p.getJointStates(self.robot, idx, physicsClientId=self.client)
        return (list(self.movable), [s[0] for s in states], [s[1] for s in states],
                [s[3] for s in states])

    def gripper_pose(self, arm: str) -> tuple[np.ndarray, tuple[float, ...]]:
        """The gripper point's position and orientation (a quaternion)."""
        s = p.getLinkState(self.robot, self.link[baxter.gripper_link(arm)],
                           computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(s[4]), s[5]

    def _gripper_speed(self, arm: str) -> float:
        s = p.getLinkState(self.robot, self.link[baxter.gripper_link(arm)],
                           computeLinkVelocity=True, physicsClientId=self.client)
        return float(np.linalg.norm(s[6]))

    def _fingers(self, arm: str) -> list[float]:
        return [s[0] for s in p.getJointStates(self.robot, self._finger_links(arm),
                                               physicsClientId=self.client)]

    def between_fingers(self, arm: str) -> list[str]:
        """The objects that touch both fingers of an arm now."""
        touching = []
        for links in self._fingertips[arm]:
            touching.append({c[2] for link in links
                             for c in p.getContactPoints(bodyA=self.robot, linkIndexA=link,
                                                         physicsClientId=self.client)})
        both = touching[0] & touching[1]
        return [o.name for o in self.objects.values() if o.body in both]

    # ---- moving the arm ------------------------------------------------------------------

    def _ik(self, arm: str, xyz, orn, iterations: int) -> list[float]:
        """Move the twin's arm towards the pose by IK; its joint values for the seven joints.

        Each PyBullet IK call starts from the twin's current joints; setting the twin to the
        answer and calling again converges to well under a millimetre in two or three calls.
        """
        twin, body = self.twin, self._twin_robot
        link = self.link[baxter.gripper_link(arm)]
        names = baxter.arm_joints(arm)
        columns = [self.movable.index(n) for n in names]
        for _ in range(iterations):
            q = p.calculateInverseKinematics(body, link, list(xyz), orn, maxNumIterations=10,
                                             residualThreshold=1e-5, physicsClientId=twin)
            q = np.clip(q, self._lower, self._upper)
            for name, col in zip(names, columns):
                p.resetJointState(body, self.joint[name], q[col], physicsClientId=twin)
            s = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=twin)
            if np.linalg.norm(np.subtract(s[4], xyz)) < 2e-4:
                break
        return [p.getJointState(body, self.joint[n], physicsClientId=twin)[0] for n in names]

    def _sync_twin(self) -> None:
        names, q, _, _ = self.joint_states()
        for name, v in zip(names, q):
            p.resetJointState(self._twin_robot, self.joint[name], v, physicsClientId=self.twin)

    def _command_arm(self, arm: str, q: list[float]) -> None:
        for name, v in zip(baxter.arm_joints(arm), q):
            _, _, effort, velocity = self.limits[name]
            p.setJointMotorControl2(self.robot, self.joint[name], p.POSITION_CONTROL,
                                    targetPosition=v, force=effort, maxVelocity=velocity,
                                    physicsClientId=self.client)

    def command_joint(self, name: str, q: float) -> bool:
        """Drive one joint towards position q (a joint command from outside); False if unknown."""
        if name not in self.limits:
            return False
        lower, upper, effort, velocity = self.limits[name]
        p.setJointMotorControl2(self.robot, self.joint[name], p.POSITION_CONTROL,
                                targetPosition=min(max(q, lower), upper), force=effort,
                                maxVelocity=velocity, physicsClientId=self.client)
        return True

    def hold(self) -> None:
        """Keep both arms where they are now (a skill stopped halfway leaves them there)."""
        names, q, _, _ = self.joint_states()
        arm_joints = {n for arm in baxter.ARMS for n in baxter.arm_joints(arm)}
        for name, v in zip(names, q):
            if name in arm_joints:
                self.command_joint(name, v)

    def _command_fingers(self, arm: str, opening: float, force: float) -> None:
        for i, q in zip(self._finger_links(arm), self._opening(opening)):
            p.setJointMotorControl2(self.robot, i, p.POSITION_CONTROL, targetPosition=q,
                                    force=force, maxVelocity=self.model.velocity,
                                    physicsClientId=self.client)

    def reach(self, arm: str, xyz, timeout: float = 4.0, tol: float = 0.015,
              orn=None, speed: float = 0.35) -> SkillResult:
        """Bring the gripper point to `xyz`, pointing down, along a straight line.

        Succeeds once the gripper point is within `tol` of `xyz` and has (nearly) stopped;
        fails with "pose not reached" when `timeout` simulated seconds pass first.
        """
        orn = tuple(orn) if orn is not None else _down()
        self._orn[arm] = orn
        target = np.asarray(xyz, dtype=float)
        start, _ = self.gripper_pose(arm)
        duration = max(np.linalg.norm(target - start) / speed, 0.2)
        self._sync_twin()
        for k in range(int(timeout * HZ)):
            if k % CONTROL_EVERY == 0:
                tau = min(1.0, k / HZ / duration)
                s = tau * tau * (3 - 2 * tau)              # smooth start and stop
                self._command_arm(arm, self._ik(arm, start + s * (target - start), orn,
                                                 iterations=2 if tau < 1 else 4))
            self.step()
            if k / HZ >= duration:
                here, _ = self.gripper_pose(arm)
                if np.linalg.norm(here - target) < tol and self._gripper_speed(arm) < 0.02:
                    return SkillResult(True, "")
        return SkillResult(False, "pose not reached")

    def home(self, arm: str, timeout: float = 4.0) -> SkillResult:
        """Take the arm back to the ready pose (in joint space), out of the other arm's way.

        `place` ends with the hand just above what it put down; before the other arm works
        there, send this one home: the two arms are one body, and PyBullet does not collide a
        body with itself, but an object in one hand does collide with the other hand.
        """
        names = baxter.arm_joints(arm)
        goal = [baxter.READY[arm][n.split("_", 1)[1]] for n in names]
        self._command_arm(arm, goal)
        self._orn[arm] = _down()
        idx = [self.joint[n] for n in names]
        for _ in range(int(timeout * HZ)):
            self.step()
            states = p.getJointStates(self.robot, idx, physicsClientId=self.client)
            if max(abs(s[0] - g) for s, g in zip(states, goal)) < 0.01 and \
                    max(abs(s[1]) for s in states) < 0.02:
                return SkillResult(True, "")
        return SkillResult(False, "pose not reached")

    def point(self, arm: str, xyz, height: float = 0.10, timeout: float = 4.0) -> SkillResult:
        """Reach to `height` above a point, pointing down at it."""
        x, y, z = xyz
        return self.reach(arm, (x, y, z + height), timeout=timeout)

    # ---- the gripper ---------------------------------------------------------------------

    def _settle_fingers(self, arm: str, max_steps: int) -> None:
        """Step until both fingers stop moving (or `max_steps` pass)."""
        still = 0
        for _ in range(max_steps):
            self.step()
            speeds = [abs(s[1]) for s in p.getJointStates(self.robot, self._finger_links(arm),
                                                          physicsClientId=self.client)]
            still = still + 1 if max(speeds) < 1e-3 else 0
            if still >= 5:
                return

    def open(self, arm: str, max_steps: int = HZ) -> None:
        """Open the fingers wide (no check: an open hand holds nothing)."""
        self._command_fingers(arm, self.model.open_q, self.model.effort)
        self._settle_fingers(arm, max_steps)

    def grasp(self, arm: str) -> SkillResult:
        """Close the fingers; succeed if an object ends up touching both of them."""
        self._command_fingers(arm, 0.0, GRIP_FORCE)
        self._settle_fingers(arm, HZ)
        objects = self.between_fingers(arm)
        if not objects:
            self.held[arm] = None
            return SkillResult(False, "no object between the fingers")
        self.held[arm] = objects[0]
        return SkillResult(True, "")

    def release(self, arm: str, max_steps: int = 2 * HZ) -> SkillResult:
        """Open the fingers and wait until what they held has come to rest."""
        held, self.held[arm] = self.held[arm], None
        self.open(arm)
        if held is None:
            return SkillResult(True, "")
        body, still = self.objects[held].body, 0
        for _ in range(max_steps):
            v, w = p.getBaseVelocity(body, physicsClientId=self.client)
            still = still + 1 if np.linalg.norm(v) < 0.005 and np.linalg.norm(w) < 0.05 else 0
            if still >= 10:
                return SkillResult(True, "")
            self.step()
        return SkillResult(False, f"{held} did not come to rest")

    def raise_(self, arm: str, height: float, timeout: float = 4.0) -> SkillResult:
        """Move the gripper point up by `height`, keeping its orientation.

        With an object in the hand, succeed only if it came up with the gripper.
        """
        held = self.held[arm]
        z0 = self.pose(held)[2] if held else 0.0
        here, _ = self.gripper_pose(arm)
        result = self.reach(arm, here + (0, 0, height), timeout=timeout, orn=self._orn[arm])
        if held is None:
            return result
        if self.pose(held)[2] - z0 < 0.5 * height or held not in self.between_fingers(arm):
            self.held[arm] = None
            return SkillResult(False, "object did not come up with the gripper")
        return result

    # ---- the steps of pick and place (the robot node sends them one by one) ---------------

    def grip_pose(self, name: str) -> tuple[np.ndarray, tuple[float, ...]]:
        """Where the gripper point goes to close on an object, and turned how."""
        # Square objects are the same every quarter turn: turn the hand the least.
        yaw = (self.yaw(name) + math.pi / 4) % (math.pi / 2) - math.pi / 4
        x, y, z = self.pose(name)
        return np.array((x, y, z + self.objects[name].grip)), _down(yaw)

    def approach(self, arm: str, name: str) -> SkillResult:
        """Open the empty hand and bring it above an object, turned to close on it."""
        if self.held[arm] is not None:
            return SkillResult(False, f"the {arm} hand already holds {self.held[arm]}")
        grip, orn = self.grip_pose(name)
        self.open(arm)
        return self.reach(arm, grip + (0, 0, APPROACH), orn=orn)

    def descend(self, arm: str, name: str) -> SkillResult:
        """From above an object, go down around it, slowly."""
        grip, _ = self.grip_pose(name)
        return self.reach(arm, grip, tol=0.006, orn=self._orn[arm], speed=0.15)

    def take(self, arm: str, name: str) -> SkillResult:
        """Grasp, and succeed only if it is `name` that the fingers hold."""
        result = self.grasp(arm)
        if result and self.held[arm] != name:
            return SkillResult(False, f"grasped {self.held[arm]} instead of {name}")
        return result

    def _hand_for(self, arm: str, xyz) -> np.ndarray:
        """Where the gripper point goes for the held object's centre to be at `xyz`."""
        here, _ = self.gripper_pose(arm)
        return np.asarray(xyz, dtype=float) + (here - np.array(self.pose(self.held[arm])))

    def carry_over(self, arm: str, xyz) -> SkillResult:
        """Bring the held object above `xyz`, where its centre is to rest."""
        if self.held[arm] is None:
            return SkillResult(False, f"the {arm} hand holds nothing")
        return self.reach(arm, self._hand_for(arm, xyz) + (0, 0, APPROACH), orn=self._orn[arm])

    def lower_to(self, arm: str, xyz) -> SkillResult:
        """Lower the held object until its centre is just above `xyz`, slowly."""
        if self.held[arm] is None:
            return SkillResult(False, f"the {arm} hand holds nothing")
        return self.reach(arm, self._hand_for(arm, xyz) + (0, 0, PLACE_DROP), tol=0.006,
                          orn=self._orn[arm], speed=0.15)

    def let_go(self, arm: str, xyz) -> SkillResult:
        """Release, and succeed only if the object comes to rest within 2 cm (x, y) and
        1.5 cm (z) of `xyz`: the simulation, not the plan, says whether it stayed there."""
        name = self.held[arm]
        result = self.release(arm)
        if not result or name is None:
            return result
        rest = self.pose(name)
        if math.dist(rest[:2], tuple(xyz)[:2]) > 0.02 or abs(rest[2] - xyz[2]) > 0.015:
            return SkillResult(False, f"{name} did not come to rest at the place")
        return result

    # ---- pick and place ------------------------------------------------------------------

    def pick(self, arm: str, name: str) -> SkillResult:
        """Reach above the object, open, go down around it, grasp, lift."""
        return _first_failure(lambda: self.approach(arm, name), lambda: self.descend(arm, name),
                              lambda: self.take(arm, name), lambda: self.raise_(arm, LIFT))

    def place(self, arm: str, xyz) -> SkillResult:
        """Put the held object down with its centre at `xyz`: above, lower, let go, up."""
        if self.held[arm] is None:
            return SkillResult(False, f"the {arm} hand holds nothing")
        return _first_failure(lambda: self.carry_over(arm, xyz), lambda: self.lower_to(arm, xyz),
                              lambda: self.let_go(arm, xyz), lambda: self.raise_(arm, APPROACH))

    def rest_on(self, name: str, below: str | None, xy=None) -> tuple[float, float, float]:
        """Where `name`'s centre rests when put on `below`, or on the table at `xy`."""
        half = self.objects[name].height / 2
        if below is None:
            return (float(xy[0]), float(xy[1]), TABLE_TOP + half)
        x, y, _ = self.pose(below)
        return (x, y, self.top(below) + half)

    def place_on(self, arm: str, below: str) -> SkillResult:
        """Put the held object on top of the object `below`."""
        name = self.held[arm]
        if name is None:
            return SkillResult(False, f"the {arm} hand holds nothing")
        return self.place(arm, self.rest_on(name, below))

    def place_on_table(self, arm: str, xy) -> SkillResult:
        name = self.held[arm]
        if name is None:
            return SkillResult(False, f"the {arm} hand holds nothing")
        return self.place(arm, self.rest_on(name, None, xy))


def _first_failure(*steps) -> SkillResult:
    """Run the steps in order; the first failure, or the last step's success."""
    result = SkillResult(True, "")
    for step in steps:
        result = step()
        if not result:
            return result
    return result


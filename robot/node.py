"""`midca robot sim`: the simulated Baxter as a ROS 2 node of its own (a separate process).

Topics (ROS names; over DDS each is `rt` + the name):

| topic | type | direction |
|---|---|---|
| /robot/joint_states | sensor_msgs/msg/JointState | published, >= 50 Hz |
| /robot/objects | std_msgs/msg/String, JSON {"poses": {name: [x, y, z]}, "held": [name]} | published, 10 Hz; poses noisy under `--pose-noise` |
| /robot/feedback | std_msgs/msg/String, JSON {id, code, reason} | published per command |
| /robot/skill | std_msgs/msg/String, JSON {id, skill, args} | subscribed |
| /robot/limb/left/joint_command, /robot/limb/right/joint_command | baxter_core_msgs/msg/JointCommand | subscribed |

Feedback codes are the original's: 0 not started, 1 in progress, 2 complete, 3 failed.
The node runs at most `max_seconds` of wall time and then stops by itself.
"""
from __future__ import annotations

import json
import random
import time
from dataclasses import dataclass

from midca.robot import transport as t
from midca.robot.sim import APPROACH, LIFT, Sim, SkillResult

NOT_STARTED, IN_PROGRESS, COMPLETE, FAILED = 0, 1, 2, 3
JOINT_PERIOD = 0.015          # seconds between joint states: about 66 Hz
OBJECT_PERIOD = 0.1


@dataclass(frozen=True)
class Piece:
    """A piece to lay out on the table (from the domain's robot_piece/5), on `on` or the table."""
    name: str
    shape: str            # block or roof
    width: float          # metres
    height: float
    colour: str           # a colour name matplotlib knows
    on: str | None = None


class RobotNode:
    """The node's topics around a `Sim`.

    `pose_noise` is the standard deviation (metres) of Gaussian noise added to each
    published coordinate: what the robot's camera would get wrong.  Noise and dropped
    blocks draw from random generators of their own, both seeded by `seed`.
    """

    def __init__(self, sim: Sim, bus, drop_prob: float = 0.0, fail_skill: str | None = None,
                 seed: int = 0, pose_noise: float = 0.0):
        self.sim, self.bus = sim, bus
        self.rng = random.Random(seed)
        self.noise = random.Random(f"noise {seed}")
        self.drop_prob, self.fail_skill, self.pose_noise = drop_prob, fail_skill, pose_noise
        self.arm: str | None = None               # the hand the current action uses
        self.placing: tuple | None = None         # where the piece being put down is to rest
        self.joints = bus.publisher("/robot/joint_states", t.JointState_)
        self.objects = bus.publisher("/robot/objects", t.String_)
        self.feedback = bus.publisher("/robot/feedback", t.String_)
        self.skills = bus.subscription("/robot/skill", t.String_)
        self.limbs = {arm: bus.subscription(f"/robot/limb/{arm}/joint_command", t.JointCommand_)
                      for arm in ("left", "right")}
        self._last_joint = self._last_objects = 0.0
        sim.watchers.append(lambda _sim: self.publish())

    def publish(self, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self._last_joint >= JOINT_PERIOD:
            names, pos, vel, eff = self.sim.joint_states()
            self.joints.publish(t.JointState_(t.Header_(t.Time_.now(), "base"), names, pos, vel, eff))
            self._last_joint = now
        if force or now - self._last_objects >= OBJECT_PERIOD:
            poses = {name: self.seen(name) for name in self.sim.objects}
            held = [h for h in self.sim.held.values() if h]
            self.objects.publish(t.String_(json.dumps({"poses": poses, "held": held})))
            self._last_objects = now

    def seen(self, name: str) -> list[float]:
        """Where the robot sees an object: its pose, with noise when asked for."""
        return [v + self.noise.gauss(0.0, self.pose_noise) if self.pose_noise else v
                for v in self.sim.pose(name)]

    def tell(self, command_id, code: int, reason: str = "") -> None:
        self.feedback.publish(t.String_(json.dumps({"id": command_id, "code": code, "reason": reason})))

    # ---- skills: what the domain's robot_skills/2 sends, naming objects (or `table`) --------
    # The node chooses the arm (the one on the object's side, or the one holding a piece) and,
    # for the table, a free spot.  A piece is put down in three skills (reach_above, reach,
    # release), so the place it is to rest at is kept between them.

    def holding_arm(self) -> str | None:
        return next((arm for arm, held in self.sim.held.items() if held), None)

    def _object(self, target: str) -> str | None:
        """Why `target` names nothing here, or None."""
        if target == TABLE or target in self.sim.objects:
            return None
        return f"unknown object {target!r}; known: {', '.join(sorted(self.sim.objects))}, {TABLE}"

    def reach_above(self, target: str) -> SkillResult:
        """Empty-handed: above the object, hand open and turned to close on it.  Holding a
        piece: with the piece above where it is to rest, on the object or on the table."""
        arm = self.holding_arm()
        if arm is None:
            if target == TABLE:
                return SkillResult(False, "the hands hold nothing to put on the table")
            self.arm = self.sim.arm_for(target)
            return self.sim.approach(self.arm, target)
        self.arm, piece = arm, self.sim.held[arm]
        if target == TABLE:
            width = self.sim.objects[piece].width
            try:
                spot = self.sim.free_spot(width, side=arm)
            except ValueError:                      # this side is full: anywhere will do
                spot = self.sim.free_spot(width)
            self.placing = self.sim.rest_on(piece, None, spot)
        else:
            self.placing = self.sim.rest_on(piece, target)
        return self.sim.carry_over(arm, self.placing)

    def reach(self, target: str) -> SkillResult:
        """Down from reach_above: around the object, or the piece just above its place."""
        if self.arm is None or (self.sim.held[self.arm] and self.placing is None):
            return SkillResult(False, f"reach {target}: reach_above {target} comes first")
        if self.sim.held[self.arm] is None:
            return self.sim.descend(self.arm, target)
        return self.sim.lower_to(self.arm, self.placing)

    def grasp(self, target: str) -> SkillResult:
        if self.arm is None:
            return SkillResult(False, f"grasp {target}: reach_above {target} comes first")
        return self.sim.take(self.arm, target)

    def raise_(self) -> SkillResult:
        """Lift what is held (which may then drop: --drop-prob), or the empty hand clear."""
        if self.arm is None:
            return SkillResult(False, "raise: no hand has been used yet")
        held = self.sim.held[self.arm]
        result = self.sim.raise_(self.arm, LIFT if held else APPROACH)
        if result and held and self.rng.random() < self.drop_prob:
            self.sim.release(self.arm)                    # a block dropped in transit
        return result

    def release(self) -> SkillResult:
        """Let go of the piece; it must come to rest where reach_above meant it to."""
        if self.arm is None or self.placing is None or self.sim.held[self.arm] is None:
            return SkillResult(False, "release: no piece is being put down")
        place, self.placing = self.placing, None
        return self.sim.let_go(self.arm, place)

    def home(self) -> SkillResult:
        """Back to the ready pose: a hand left over a stack is in the other hand's way."""
        if self.arm is None:
            return SkillResult(True, "")
        return self.sim.home(self.arm)

    def point(self, target: str) -> SkillResult:
        if target == TABLE:
            return SkillResult(False, "point: name an object")
        self.arm = self.sim.arm_for(target)
        return self.sim.point(self.arm, self.sim.pose(target))

    def run_skill(self, command: dict) -> SkillResult:
        name, args = command.get("skill"), command.get("args", [])
        if name == self.fail_skill:
            return SkillResult(False, f"{name} failed (fault injected)")
        if name not in SKILLS:
            return SkillResult(False, f"unknown skill {name!r}; known: {', '.join(SKILLS)}")
        if not isinstance(args, list) or len(args) != SKILLS[name] or \
                not all(isinstance(a, str) for a in args):
            return SkillResult(False, f"{name} takes {SKILLS[name]} object name(s), not {args!r}")
        if args and (why := self._object(args[0])):
            return SkillResult(False, why)
        try:
            return getattr(self, {"raise": "raise_"}.get(name, name))(*args)
        except ValueError as e:               # e.g. no free place left on the table
            return SkillResult(False, str(e))

    def handle_commands(self) -> None:
        """Every command that arrived is acknowledged as not started, then run in order."""
        queue = []
        for msg in self.skills.take():
            try:
                command = json.loads(msg.data)
                command_id = command["id"]
            except (ValueError, KeyError, TypeError):
                print(f"robot: ignored a malformed command: {msg.data[:80]!r}", flush=True)
                continue
            self.tell(command_id, NOT_STARTED)
            queue.append((command_id, command))
        for command_id, command in queue:
            self.tell(command_id, IN_PROGRESS)
            result = self.run_skill(command)
            self.publish(force=True)                 # the view after the skill, before its answer
            self.tell(command_id, COMPLETE if result.ok else FAILED, result.reason)
        for arm, sub in self.limbs.items():
            for cmd in sub.take():
                self.apply_joint_command(cmd)

    def apply_joint_command(self, cmd) -> None:
        if cmd.mode != t.JointCommand_.POSITION_MODE or len(cmd.names) != len(cmd.command):
            print("robot: ignored a joint command (only position mode, one value a joint)", flush=True)
            return
        unknown = [name for name, q in zip(cmd.names, cmd.command) if not self.sim.command_joint(name, q)]
        if unknown:
            print(f"robot: ignored unknown joints in a joint command: {', '.join(unknown[:5])}", flush=True)

    def spin(self, max_seconds: float) -> None:
        deadline = time.monotonic() + max_seconds
        while time.monotonic() < deadline:
            self.handle_commands()
            self.sim.step(4)
            time.sleep(0.002)


TABLE = "table"
SKILLS = {"reach_above": 1, "reach": 1, "grasp": 1, "raise": 0, "release": 0, "home": 0,
          "point": 1}                  # name -> how many object names it takes


def domain_pieces(domain, state) -> list[Piece]:
    """The pieces of a state, in an order where each comes after what it stands on: the stacks
    from the domain's stacks/1, the looks from its robot_piece/5.  ValueError says what is missing."""
    from midca.logic.vocabulary import Vocabulary
    stacks = domain.stacks(state)
    if stacks is None:
        raise ValueError(f"domain {domain.name} has no stacks/1: nothing to lay out on the table")
    looks = {name: look for name, *look in Vocabulary(domain).pieces(state)}
    if not looks:
        raise ValueError(f"domain {domain.name} has no robot_piece/5, which says how its pieces "
                         "look on the table (see kb/README.md, \"On a robot\")")
    pieces = []
    for stack in stacks:
        for below, name in zip([None] + stack[:-1], stack):
            if name not in looks:
                raise ValueError(f"domain {domain.name} says nothing of how {name} looks: add "
                                 f"robot_piece({name}, Shape, Width, Height, Colour) to its robot.pl")
            shape, width, height, colour = looks[name]
            pieces.append(Piece(name, shape, float(width), float(height), colour, below))
    return pieces


def lay_out(sim: Sim, pieces: list[Piece]) -> None:
    """Put the pieces on the table, each after the one it stands on."""
    from matplotlib.colors import to_rgba
    for piece in pieces:
        try:
            rgba = to_rgba(piece.colour)
        except ValueError:
            raise ValueError(f"piece {piece.name}: unknown colour {piece.colour!r}") from None
        if piece.shape == "roof":
            sim.add_roof(piece.name, size=piece.width, height=piece.height, color=rgba, on=piece.on)
        elif piece.shape == "block":
            sim.add_block(piece.name, size=piece.width, color=rgba, on=piece.on)
        else:
            raise ValueError(f"piece {piece.name}: unknown shape {piece.shape!r}; known: block, roof")


def main(pieces: list[Piece], seed: int = 0, max_seconds: float = 600.0, drop_prob: float = 0.0,
         fail_skill: str | None = None, model: str = "simple", gui: bool = False,
         pose_noise: float = 0.0) -> int:
    """Run the node over the pieces (in an order where each comes after what it stands on)."""
    with Sim(gui=gui, seed=seed, model=model) as sim, t.Bus() as bus:
        lay_out(sim, pieces)
        node = RobotNode(sim, bus, drop_prob, fail_skill, seed, pose_noise)
        node.publish(force=True)
        print(f"robot: ready ({model} model, {len(pieces)} pieces)", flush=True)
        node.spin(max_seconds)
    return 0

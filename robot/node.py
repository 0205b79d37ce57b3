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
from midca.robot.sim import Sim, SkillResult

NOT_STARTED, IN_PROGRESS, COMPLETE, FAILED = 0, 1, 2, 3
JOINT_PERIOD = 0.015          # seconds between joint states: about 66 Hz
OBJECT_PERIOD = 0.1


@dataclass(frozen=True)
class Piece:
    """A piece to lay out on the table (from the domain's robot_piece/5), on `on` or the table."""
    name: str
    shape: str            # block or pyramid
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

    # The agent's skills name objects only; the node chooses the arm and the spot.
    def pickup(self, name: str) -> SkillResult:
        return self.sim.pick(self.sim.arm_for(name), name)

    def holding_arm(self) -> str | None:
        return next((arm for arm, held in self.sim.held.items() if held), None)

    def stack(self, below: str) -> SkillResult:
        arm = self.holding_arm()
        if arm is None:
            return SkillResult(False, "the hands hold nothing")
        return self._then_home(arm, self.sim.place_on(arm, below))

    def putdown(self) -> SkillResult:
        arm = self.holding_arm()
        if arm is None:
            return SkillResult(False, "the hands hold nothing")
        name = self.sim.held[arm]
        spot = self.sim._free_spot(self.sim.objects[name].width)
        return self._then_home(arm, self.sim.place_on_table(arm, spot))

    def _then_home(self, arm: str, placed: SkillResult) -> SkillResult:
        """After putting a piece down, the hand goes home: left hovering over the piece, it
        is in the way of the other hand bringing the next piece there."""
        if not placed:
            return placed
        return self.sim.home(arm)

    def run_skill(self, command: dict) -> SkillResult:
        name, args = command.get("skill"), command.get("args", [])
        if name == self.fail_skill:
            return SkillResult(False, f"{name} failed (fault injected)")
        if name in AGENT_SKILLS:
            result = getattr(self, name)(*args)
            if result.ok and name == "pickup" and self.rng.random() < self.drop_prob:
                self.sim.release(self.sim.arm_for(args[0]))      # a block dropped in transit
            return result
        method = getattr(self.sim, {"raise": "raise_"}.get(name, name), None)
        if method is None or name.startswith("_") or name not in SKILLS:
            return SkillResult(False, f"unknown skill {name!r}; known: {', '.join(SKILLS)}")
        return method(*args)

    def handle_commands(self) -> None:
        for msg in self.skills.take():
            try:
                command = json.loads(msg.data)
                command_id = command["id"]
            except (ValueError, KeyError, TypeError):
                print(f"robot: ignored a malformed command: {msg.data[:80]!r}", flush=True)
                continue
            self.tell(command_id, IN_PROGRESS)
            try:
                result = self.run_skill(command)
            except (TypeError, ValueError, KeyError) as e:
                result = SkillResult(False, f"bad arguments: {e}")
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


AGENT_SKILLS = ("pickup", "putdown", "stack")
SKILLS = AGENT_SKILLS + ("reach", "grasp", "raise", "release", "point", "home", "pick", "place",
                         "place_on", "place_on_table")


def lay_out(sim: Sim, pieces: list[Piece]) -> None:
    """Put the pieces on the table, each after the one it stands on."""
    from matplotlib.colors import to_rgba
    for piece in pieces:
        try:
            rgba = to_rgba(piece.colour)
        except ValueError:
            raise ValueError(f"piece {piece.name}: unknown colour {piece.colour!r}") from None
        if piece.shape == "pyramid":
            sim.add_pyramid(piece.name, size=piece.width, height=piece.height, color=rgba, on=piece.on)
        elif piece.shape == "block":
            sim.add_block(piece.name, size=piece.width, color=rgba, on=piece.on)
        else:
            raise ValueError(f"piece {piece.name}: unknown shape {piece.shape!r}; known: block, pyramid")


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

"""`midca robot sim`: the simulated Baxter as a ROS 2 node (rclpy), in a process of its own.

Interfaces (robot/protocol.py lists them): /robot/joint_states (sensor_msgs/JointState),
/robot/objects (midca_msgs/ObjectsSeen), Baxter's /robot/limb/<arm>/joint_command
(baxter_core_msgs/JointCommand, position mode), and the action /robot/skill
(midca_msgs/action/Skill).

One thread owns the simulation: the main loop steps the physics, runs the skills and
publishes.  At the default pace (0: as fast as the machine can) the physics runs only
within a skill and for a while after a joint command; the world at rest waits between
skills, so the same skills in the same order end the same way however busy the machine
is (a piece let go or dropped comes to rest within its skill).  At a pace above 0 the
physics runs all the time, as the real robot's world does.

The ROS 2 executor spins in threads of its own and only passes requests in: a skill's
goal is queued for the main loop, whose progress the action's execute callback reports
as feedback and then as its result; a cancel marks the skill, which stops at the next
physics step with the arms held where they are.  The node runs until `max_seconds`
pass or it is asked to stop (SIGINT, SIGTERM), or the agent that started it ends
however it ends (`parent_fd`, midca.robot.host.watch_parent), then shuts down cleanly.

Each node has a run id (the `run` parameter: the agent that starts the node gives its
own; a node started by hand draws one).  Every view, feedback and result carries it, and
each view a number (`seq`: 1, 2, ...), so that an agent takes only its own run's
messages and sees a stale one; a skill of another run is refused (midca.robot.trust).
"""
from __future__ import annotations

import queue
import random
import signal
import sys
import threading
import time
from dataclasses import dataclass, field

from midca.robot import host, ros
from midca.robot.protocol import ARMS, JOINT_STATES, OBJECTS, QUEUED, SKILL, limb_command
from midca.robot.sim import Sim, SkillResult
from midca.robot.skills import Skills
from midca.robot.trust import Throttled, new_run, short

SWITCH_INTERVAL = 0.0005       # seconds between the GIL's hand-overs (Python's default: 0.005)
IDLE_WAIT = 0.002              # seconds the idle loop waits for a skill or a command
COMMAND_SECONDS = 5.0          # seconds the physics runs on after a joint command, for the arm to get there
RESULT_KEPT = 2                # seconds a finished skill's result is kept for a client to fetch
                               # (the agent asks as soon as its goal is accepted); every goal
                               # kept is in each status message the server sends
REFUSE_AFTER = 1.0             # seconds a skill of another run waits for its refusal, so that
                               # the node of that run, which accepts it, answers first (a client
                               # takes the first answer); one refusal waits at a time
PARAMETERS = {                 # name -> default: the node's ROS 2 parameters
    "model": "simple",         # simple (primitive shapes) or full (Rethink's meshes)
    "seed": 0,                 # for the layout, the noise and the faults
    "pose_noise": 0.0,         # metres: the standard deviation of the noise on published poses
    "drop_prob": 0.0,          # the probability that a raised piece drops
    "fail_skill": "",          # a skill that always fails (fault injection)
    "pace": 0.0,               # simulated seconds per wall second (0: as fast as it can)
    "joint_rate": 66.0,        # Hz of /robot/joint_states
    "objects_rate": 10.0,      # Hz of /robot/objects
    "run": "",                 # the run id carried in every message ("": draw one)
}


@dataclass(frozen=True)
class Piece:
    """A piece to lay out on the table (from the domain's robot_piece/5), on `on` or the table."""
    name: str
    shape: str            # block or roof
    width: float          # metres
    height: float
    colour: str           # a colour name matplotlib knows
    on: str | None = None


class Interrupted(Exception):
    """A skill's physics stopped because its goal was cancelled."""


@dataclass
class Job:
    """A skill between the executor's thread (which reports it) and the main loop (which
    runs it); `changed` is notified at every change."""
    skill: str
    args: list
    stage: str = QUEUED
    done: bool = False
    ok: bool = False
    reason: str = ""
    cancel: bool = False
    cancelled: bool = False
    seen: object = None               # the ObjectsSeen of its end, for its result
    seconds: float = 0.0              # wall time of its physics, for its result
    changed: threading.Condition = field(default_factory=threading.Condition)

    def update(self, **values) -> None:
        with self.changed:
            for k, v in values.items():
                setattr(self, k, v)
            self.changed.notify_all()


def node_class():
    """RobotNode, defined once rclpy is imported (after midca's ROS 2 environment is set)."""
    from rclpy.action import ActionServer, CancelResponse, GoalResponse
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.node import Node

    from baxter_core_msgs.msg import JointCommand
    from geometry_msgs.msg import Pose
    from midca_msgs.action import Skill
    from midca_msgs.msg import ObjectsSeen
    from sensor_msgs.msg import JointState

    class RobotNode(Node):
        """The simulated Baxter's topics and skill action around a `Sim`."""

        def __init__(self, context=None, **overrides):
            from rclpy.parameter import Parameter
            if unknown := sorted(set(overrides) - set(PARAMETERS)):
                raise ValueError(f"unknown parameter(s) of the robot node: {', '.join(unknown)}; "
                                 f"known: {', '.join(PARAMETERS)}")
            super().__init__("midca_robot", context=context,
                             parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
            for name, default in PARAMETERS.items():
                self.declare_parameter(name, default)
            self.p = {name: self.get_parameter(name).value for name in PARAMETERS}
            self.run_id = self.p["run"] or new_run()
            self.seq = 0                       # views published so far
            self.say = Throttled(self.get_logger().warning)
            self._refusing = threading.Lock()  # held while a refusal waits (REFUSE_AFTER)
            self.noise = random.Random(f"noise {self.p['seed']}")
            self.jobs: queue.Queue[Job] = queue.Queue()
            self.running: dict[bytes, Job] = {}
            self.commands: queue.Queue = queue.Queue()
            self.stopping = threading.Event()
            self.job: Job | None = None
            self.sim: Sim | None = None
            self.still = None                  # the view of the world at rest, repeated while it is
            self.views = 0                     # views of a world at rest drawn so far
            self._last_joint = self._last_objects = 0.0
            self._paced_from: tuple[float, float] | None = None     # (wall, sim) time paced from
            self.joints = self.create_publisher(JointState, JOINT_STATES, 10)
            self.objects = self.create_publisher(ObjectsSeen, OBJECTS, 10)
            for arm in ARMS:
                self.create_subscription(JointCommand, limb_command(arm), self.commands.put, 100)
            group = ReentrantCallbackGroup()
            self.action = ActionServer(self, Skill, SKILL, execute_callback=self._execute,
                                       goal_callback=self._goal,
                                       cancel_callback=self._cancel, callback_group=group,
                                       result_timeout=RESULT_KEPT)

        # -- the executor's side: requests in, progress out ----------------------------------
        def _goal(self, goal):
            """Take a skill of this run (or of a client that says no run); refuse another
            run's, logged.  The refusal waits a moment (REFUSE_AFTER): the node of that run
            takes the same request, and its acceptance is the answer that must win."""
            if not goal.run or goal.run == self.run_id:
                return GoalResponse.ACCEPT
            self.say("refused skills", f"refused a skill of another run ({short(goal.run)}; this "
                     f"node serves run {self.run_id}): another agent is on this ROS 2 domain")
            if self._refusing.acquire(blocking=False):
                try:
                    time.sleep(REFUSE_AFTER)
                finally:
                    self._refusing.release()
            return GoalResponse.REJECT

        def _cancel(self, goal_handle):
            job = self.running.get(bytes(goal_handle.goal_id.uuid))
            if job is not None:
                job.update(cancel=True)
            return CancelResponse.ACCEPT

        def _execute(self, goal_handle):
            job = Job(goal_handle.request.skill, list(goal_handle.request.args))
            self.running[bytes(goal_handle.goal_id.uuid)] = job
            goal_handle.publish_feedback(Skill.Feedback(stage=QUEUED, run=self.run_id))
            self.jobs.put(job)
            told = QUEUED
            with job.changed:
                while not job.done:
                    job.changed.wait(0.1)
                    if job.stage != told:
                        told = job.stage
                        goal_handle.publish_feedback(Skill.Feedback(stage=told, run=self.run_id))
            del self.running[bytes(goal_handle.goal_id.uuid)]
            if job.cancelled:
                goal_handle.canceled()
            elif job.ok:
                goal_handle.succeed()
            else:
                goal_handle.abort()
            return Skill.Result(success=job.ok, reason=job.reason, seconds=job.seconds, run=self.run_id,
                                **({"seen": job.seen} if job.seen is not None else {}))

        # -- the main loop's side: the simulation ---------------------------------------------
        def run(self, sim: Sim, max_seconds: float) -> None:
            """Step the physics, run the queued skills and publish until the time is up or a
            stop is asked for; the executor spins in a thread meanwhile."""
            from rclpy.executors import MultiThreadedExecutor
            self.sim = sim
            skills = Skills(sim, self.p["seed"], self.p["drop_prob"], self.p["fail_skill"])
            sim.watchers.append(lambda _sim: self._during_step())
            executor = MultiThreadedExecutor(num_threads=3, context=self.context)
            executor.add_node(self)
            spinner = threading.Thread(target=executor.spin, daemon=True)
            spinner.start()
            self.at_rest()
            deadline = time.monotonic() + max_seconds
            try:
                moving_until, stepped = 0.0, False
                while not self.stopping.is_set() and time.monotonic() < deadline:
                    stepping = self.p["pace"] > 0 or time.monotonic() < moving_until
                    if stepped and not stepping:
                        self.at_rest()                  # the arm got where it was sent
                    stepped = stepping
                    try:
                        job = self.jobs.get(timeout=0.0 if stepping else IDLE_WAIT)
                    except queue.Empty:
                        job = None
                    if job is not None:
                        self._run(job, skills)
                    if self._apply_commands():
                        moving_until = time.monotonic() + COMMAND_SECONDS
                    if stepping:
                        sim.step(4)
                    else:
                        self.publish()
            finally:
                for job in list(self.running.values()):          # nobody will run these now
                    job.update(done=True, ok=False, reason="the robot node is stopping")
                executor.shutdown(timeout_sec=2.0)
                spinner.join(timeout=2.0)

        def _run(self, job: Job, skills: Skills) -> None:
            if job.cancel:
                job.update(done=True, cancelled=True, reason="cancelled before it started")
                return
            self.job = job
            job.update(stage=f"{job.skill} {' '.join(job.args)}".strip())
            started = time.perf_counter()
            try:
                result = skills.run(job.skill, job.args)
            except Interrupted:
                self.sim.hold()
                result = None
            finally:
                self.job = None
            job.seconds = time.perf_counter() - started
            job.seen = self.at_rest()                  # the view after the skill, before its end
            if result is None:
                job.update(done=True, cancelled=True, reason="cancelled: the arms stopped where they were")
            else:
                job.update(done=True, ok=result.ok, reason=result.reason)

        def _during_step(self) -> None:
            """After each physics step: keep the pace, publish what is due, and stop a skill
            that was cancelled."""
            if self.p["pace"] > 0:
                self._keep_pace()
            self.still = None                          # the world moves
            self.publish()
            if self.job is not None and (self.job.cancel or self.stopping.is_set()):
                raise Interrupted()

        def _keep_pace(self) -> None:
            """Sleep until the wall clock has caught up with the simulation at the asked
            pace; a simulation that fell behind by more than 0.1 s starts afresh from now."""
            now, sim_time = time.monotonic(), self.sim.sim_time
            if self._paced_from is None:
                self._paced_from = (now, sim_time)
            due = self._paced_from[0] + (sim_time - self._paced_from[1]) / self.p["pace"]
            if due > now:
                time.sleep(due - now)
            elif now - due > 0.1:
                self._paced_from = (now, sim_time)

        def _apply_commands(self) -> bool:
            """Pass Baxter's joint commands that came in to the arms; whether one moved."""
            moved = False
            while True:
                try:
                    cmd = self.commands.get_nowait()
                except queue.Empty:
                    return moved
                if cmd.mode != JointCommand.POSITION_MODE or len(cmd.names) != len(cmd.command):
                    self.get_logger().warning("ignored a joint command: position mode only, one value a joint")
                    continue
                unknown = [n for n, q in zip(cmd.names, cmd.command) if not self.sim.command_joint(n, q)]
                moved = moved or len(unknown) < len(cmd.names)
                if unknown:
                    self.get_logger().warning(f"ignored unknown joints: {', '.join(unknown[:5])}")

        def publish(self, force: bool = False) -> None:
            now = time.monotonic()              # called after every physics step: be quick
            joints_due = force or now - self._last_joint >= 1.0 / self.p["joint_rate"]
            objects_due = force or now - self._last_objects >= 1.0 / self.p["objects_rate"]
            if not (joints_due or objects_due):
                return
            stamp = self.get_clock().now().to_msg()
            if joints_due:
                names, pos, vel, eff = self.sim.joint_states()
                msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
                msg.header.stamp, msg.header.frame_id = stamp, "base"
                self.joints.publish(msg)
                self._last_joint = now
            if objects_due:
                seen = self.still or self.view(self.noise)
                self.seq += 1
                seen.header.stamp, seen.seq = stamp, self.seq
                self.objects.publish(seen)
                self._last_objects = now

        def at_rest(self):
            """Draw the view of the world now at rest, publish it, and repeat it until the
            world moves again.  Its noise comes from a generator of its own (the seed and
            how many such views came before), so a run's views after each skill follow the
            seed, however many views the robot published in between."""
            self.views += 1
            self.still = self.view(random.Random(f"noise {self.p['seed']} view {self.views}"))
            self.publish(force=True)
            return self.still

        def view(self, noise: random.Random):
            """The ObjectsSeen of the objects now, with pose noise drawn from `noise`."""
            seen = ObjectsSeen(run=self.run_id, names=list(self.sim.objects),
                               shapes=[o.kind for o in self.sim.objects.values()],
                               left_hand=self.sim.held["left"] or "",
                               right_hand=self.sim.held["right"] or "")
            seen.header.stamp, seen.header.frame_id = self.get_clock().now().to_msg(), "base"
            sigma = self.p["pose_noise"]
            for name in seen.names:
                pose = Pose()
                pose.position.x, pose.position.y, pose.position.z = (
                    v + noise.gauss(0.0, sigma) if sigma else v for v in self.sim.pose(name))
                seen.poses.append(pose)
            return seen

    return RobotNode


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


def main(pieces: list[Piece], max_seconds: float = 600.0, gui: bool = False,
         parent_fd: int | None = None, **parameters) -> int:
    """Run the node over the pieces until its time is up, SIGINT or SIGTERM stops it, or
    (given `parent_fd`, the read end of a pipe the agent that started it holds open) that
    agent ends, however it ends."""
    # The physics holds the GIL in long runs; the executor's threads, which answer the
    # agent, would otherwise wait up to Python's 5 ms switch interval for each turn.
    sys.setswitchinterval(SWITCH_INTERVAL)
    with ros.started() as context:
        node = node_class()(context=context, **parameters)
        stop = lambda signum, frame: node.stopping.set()          # noqa: E731
        previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
        if parent_fd is not None:
            host.ask_signal_at_parent_death(signal.SIGTERM)
            host.watch_parent(parent_fd, lambda: _parent_gone(node))
        try:
            with Sim(gui=gui, seed=node.p["seed"], model=node.p["model"]) as sim:
                lay_out(sim, pieces)
                print(f"robot: ready ({node.p['model']} model, {len(pieces)} pieces); run {node.run_id}",
                      flush=True)
                node.run(sim, max_seconds)
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
            node.destroy_node()
    return 0


def _parent_gone(node) -> None:
    print("robot: the agent that started this node has ended; stopping", file=sys.stderr, flush=True)
    node.stopping.set()


__all__ = ["PARAMETERS", "Piece", "SkillResult", "domain_pieces", "lay_out", "main", "node_class"]

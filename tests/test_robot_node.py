"""The robot node over ROS 2: a process of its own (`midca robot sim`) heard and driven by
rclpy in this one (its skill action, Baxter's joint commands, its joint states), and by a
plain Cyclone DDS reader, written here, as proof that it is standard ROS 2 on the wire.

Every wait is bounded; the network is the tests' own (conftest.py: a domain id of this
run's, loopback only).
"""

import contextlib
import math
import os
import select
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from conftest import MIDCA, needs_ros

WAIT = 20.0                      # the longest any start-up or discovery may take here


def start_node(cwd: Path, *args: str) -> subprocess.Popen:
    """`midca robot sim` with `args`, once it says it is ready (bounded)."""
    proc = subprocess.Popen([str(MIDCA), "robot", "sim", "--max-seconds", "90", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + WAIT
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], max(0.0, deadline - time.monotonic()))
        line = proc.stdout.readline() if ready else ""
        if "robot: ready" in line:
            return proc
        if ready and line == "":
            break
    proc.kill()
    raise AssertionError(f"the robot node did not start: {proc.stdout.read()}")


def stop_node(proc: subprocess.Popen) -> str:
    """Stop the node (SIGTERM), and what it wrote."""
    proc.terminate()
    out, _ = proc.communicate(timeout=WAIT)
    return out


@pytest.fixture
def node(tmp_path):
    proc = start_node(tmp_path)
    yield proc
    if proc.poll() is None:
        stop_node(proc)


@contextlib.contextmanager
def client():
    """(node, executor, skill action client) of rclpy in this process."""
    import rclpy
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor
    from midca_msgs.action import Skill
    from midca.robot import ros
    with ros.started() as context:
        node = rclpy.create_node("midca_test", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        action = ActionClient(node, Skill, "/robot/skill")
        try:
            yield node, executor, action
        finally:
            action.destroy()
            node.destroy_node()


def spin(executor, seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)


def until(executor, done, seconds: float = WAIT) -> bool:
    from midca.robot import ros
    return ros.wait(done, executor, seconds)


def send(executor, action, skill: str, *args: str):
    """Send a skill; (goal handle, result future, feedback stages as they come)."""
    from midca_msgs.action import Skill
    stages: list[str] = []
    assert until(executor, action.server_is_ready), "no skill action server"
    sending = action.send_goal_async(Skill.Goal(skill=skill, args=list(args)),
                                     feedback_callback=lambda m: stages.append(m.feedback.stage))
    assert until(executor, sending.done, 10)
    handle = sending.result()
    assert handle.accepted
    return handle, handle.get_result_async(), stages


def outcome(executor, result):
    assert until(executor, result.done, 60), "no result"
    return result.result().status, result.result().result


class Joints:
    """The newest /robot/joint_states, by name."""

    def __init__(self, node):
        from sensor_msgs.msg import JointState
        self.now: dict[str, float] = {}
        self.stamps: list[float] = []
        node.create_subscription(JointState, "/robot/joint_states", self._take, 100)

    def _take(self, m) -> None:
        self.now = dict(zip(m.name, m.position))
        self.stamps.append(m.header.stamp.sec + m.header.stamp.nanosec / 1e9)


def arm_joints(positions: dict) -> dict:
    return {n: q for n, q in positions.items() if n.startswith(("left_", "right_")) and "gripper" not in n}


def moved(a: dict, b: dict) -> float:
    return max(abs(a[n] - b[n]) for n in arm_joints(a))


# --- ROS 2 on the wire ---------------------------------------------------------------------

# ROS 2's messages as plain Cyclone DDS sees them: written here, from ROS 2's mapping
# (../shared/notes/platform.md), not taken from midca.
with contextlib.suppress(ImportError):
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl.types import float64, int32, sequence, uint32

    @dataclass
    class Time_(IdlStruct, typename="builtin_interfaces.msg.dds_.Time_"):
        sec: int32 = 0
        nanosec: uint32 = 0

    @dataclass
    class Header_(IdlStruct, typename="std_msgs.msg.dds_.Header_"):
        stamp: Time_ = field(default_factory=Time_)
        frame_id: str = ""

    @dataclass
    class JointState_(IdlStruct, typename="sensor_msgs.msg.dds_.JointState_"):
        header: Header_ = field(default_factory=Header_)
        name: sequence[str] = field(default_factory=list)
        position: sequence[float64] = field(default_factory=list)
        velocity: sequence[float64] = field(default_factory=list)
        effort: sequence[float64] = field(default_factory=list)


@needs_ros
def test_a_plain_cyclonedds_reader_hears_the_joint_states_as_standard_ros2(node, monkeypatch):
    # rt/robot/joint_states, sensor_msgs::msg::dds_::JointState_, reliable, XCDR1: what any
    # ROS 2 participant offers; Fast DDS (the node's) and Cyclone DDS (this reader) differ.
    config = Path(__file__).with_name("cyclonedds-loopback.xml")
    monkeypatch.setenv("CYCLONEDDS_URI", config.as_uri())
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration
    qos = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
              Policy.History.KeepLast(10), Policy.DataRepresentation(use_cdrv0_representation=True))
    participant = DomainParticipant(int(os.environ["ROS_DOMAIN_ID"]))
    topic = Topic(participant, "rt/robot/joint_states", JointState_)
    assert topic.typename == "sensor_msgs::msg::dds_::JointState_"
    reader = DataReader(participant, topic, qos=qos)
    received, deadline = [], time.monotonic() + WAIT
    while time.monotonic() < deadline and len(received) < 100:
        received += [s for s in reader.take(N=100) if isinstance(s, JointState_)]
        time.sleep(0.01)
    assert len(received) >= 100, f"{len(received)} joint states in {WAIT:g} s"
    last = received[-1]
    assert "left_s0" in last.name and "right_w2" in last.name and last.header.frame_id == "base"
    assert len(last.position) == len(last.velocity) == len(last.name)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec / 1e9 for m in received]
    assert (len(stamps) - 1) / (stamps[-1] - stamps[0]) >= 50        # published at 66 Hz


# --- the skill action ------------------------------------------------------------------------

@needs_ros
def test_a_skill_is_an_action_with_stages_as_feedback_and_success_and_reason_as_result(node):
    from action_msgs.msg import GoalStatus
    with client() as (n, executor, action):
        _, result, stages = send(executor, action, "reach_above", "d")
        status, answer = outcome(executor, result)
        assert status == GoalStatus.STATUS_SUCCEEDED and answer.success and answer.reason == ""
        assert stages[:2] == ["queued", "reach_above d"]

        _, result, stages = send(executor, action, "fly")
        status, answer = outcome(executor, result)
        assert status == GoalStatus.STATUS_ABORTED and not answer.success
        assert answer.reason.startswith("unknown skill 'fly'; known: reach_above, reach, grasp,")
        assert stages[0] == "queued"

        _, result, _ = send(executor, action, "grasp", "zz")
        status, answer = outcome(executor, result)
        assert status == GoalStatus.STATUS_ABORTED
        assert answer.reason == "unknown object 'zz'; known: a, b, c, d, table"


@needs_ros
def test_a_cancelled_skill_stops_the_arm_where_it_is_and_its_result_says_cancelled(tmp_path):
    from action_msgs.msg import GoalStatus
    proc = start_node(tmp_path, "--pace", "0.25")        # a quarter of real time: slow enough to catch
    try:
        with client() as (n, executor, action):
            joints = Joints(n)
            handle, result, stages = send(executor, action, "reach_above", "d")
            assert until(executor, lambda: "reach_above d" in stages)
            spin(executor, 0.5)
            before = dict(joints.now)
            spin(executor, 0.3)
            assert moved(before, joints.now) > 0.002, "the arm is not moving yet"
            cancelling = handle.cancel_goal_async()
            assert until(executor, cancelling.done, 10)
            assert len(cancelling.result().goals_canceling) == 1
            status, answer = outcome(executor, result)
            assert status == GoalStatus.STATUS_CANCELED and not answer.success
            assert answer.reason.startswith("cancelled")
            spin(executor, 0.2)
            stopped = dict(joints.now)
            spin(executor, 1.0)
            assert moved(stopped, joints.now) < 0.005             # held where it was
            _, result, _ = send(executor, action, "home")          # and it takes the next skill
            assert outcome(executor, result)[0] == GoalStatus.STATUS_SUCCEEDED
    finally:
        stop_node(proc)


# --- Baxter's joint commands ------------------------------------------------------------

@needs_ros
def test_a_baxter_joint_command_moves_the_arm_and_a_bad_one_is_ignored(node):
    from baxter_core_msgs.msg import JointCommand
    with client() as (n, executor, _):
        joints = Joints(n)
        left = n.create_publisher(JointCommand, "/robot/limb/left/joint_command", 10)
        assert until(executor, lambda: left.get_subscription_count() >= 1 and joints.now)
        e0 = joints.now["left_e0"]
        left.publish(JointCommand(mode=JointCommand.VELOCITY_MODE, command=[0.5], names=["left_e0"]))
        spin(executor, 1.5)
        assert joints.now["left_e0"] == pytest.approx(e0, abs=0.01)       # not position mode: ignored
        left.publish(JointCommand(mode=JointCommand.POSITION_MODE, command=[0.3, e0 - 0.4],
                                  names=["left_s0", "left_e0"]))
        assert until(executor, lambda: abs(joints.now["left_s0"] - 0.3) < 0.02, 10)
        assert until(executor, lambda: abs(joints.now["left_e0"] - (e0 - 0.4)) < 0.02, 10)
    assert "ignored a joint command: position mode only" in stop_node(node)


# --- the node as a process ---------------------------------------------------------------

@needs_ros
@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGTERM])
def test_the_node_shuts_down_cleanly_on_sigint_and_sigterm(tmp_path, how):
    proc = start_node(tmp_path)
    proc.send_signal(how)
    out, _ = proc.communicate(timeout=WAIT)
    assert proc.returncode == 0, out
    assert "Traceback" not in out


@needs_ros
def test_the_nodes_options_are_its_declared_ros2_parameters():
    from midca.robot import ros
    from midca.robot.node import PARAMETERS, node_class
    with ros.started() as context:
        robot = node_class()(context=context, drop_prob=0.25, fail_skill="grasp", seed=7)
        try:
            assert set(PARAMETERS) <= {name for name in robot.get_parameters_by_prefix("")}
            assert robot.get_parameter("drop_prob").value == 0.25
            assert robot.get_parameter("fail_skill").value == "grasp"
            assert robot.get_parameter("model").value == "simple"           # a default
            assert robot.get_parameter("joint_rate").value >= 50
        finally:
            robot.destroy_node()


# --- what the node publishes, in this process ---------------------------------------------

def published_views(pose_noise: float, seed: int, n: int = 20) -> tuple[list, dict]:
    """n ObjectsSeen messages the node publishes (its publishing, no main loop), heard by a
    subscription of another node over ROS 2, and the true poses."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from midca_msgs.msg import ObjectsSeen
    from midca.robot import ros
    from midca.robot.node import node_class
    from midca.robot.sim import Sim
    with ros.started() as context, Sim(seed=0) as sim:
        for name in "abc":
            sim.add_block(name, size=0.035)
        sim.step(120)
        robot = node_class()(context=context, seed=seed, pose_noise=pose_noise)
        robot.sim = sim
        listener = rclpy.create_node("listener", context=context)
        views: list = []
        listener.create_subscription(ObjectsSeen, "/robot/objects", views.append, 100)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)
        assert until(executor, lambda: robot.objects.get_subscription_count() >= 1)
        deadline = time.monotonic() + WAIT
        while len(views) < n and time.monotonic() < deadline:
            robot.publish(force=True)
            until(executor, lambda: False, 0.02)
        poses = [{name: [p.position.x, p.position.y, p.position.z] for name, p in zip(v.names, v.poses)}
                 for v in views[:n]]
        truth = {name: list(sim.pose(name)) for name in "abc"}
        listener.destroy_node()
        robot.destroy_node()
        return poses, truth


@needs_ros
def test_object_poses_carry_seeded_noise_of_the_asked_size():
    import numpy as np
    views, truth = published_views(0.01, seed=3)
    errors = np.array([np.subtract(v[name], truth[name]) for v in views for name in truth])
    assert len(views) == 20
    assert 0.006 < errors.std() < 0.014                    # sigma 1 cm, 180 draws
    assert abs(errors.mean()) < 0.004
    again, _ = published_views(0.01, seed=3)
    assert again == views                                  # the same seed, the same noise
    other, _ = published_views(0.01, seed=4)
    assert other != views
    exact, truth = published_views(0.0, seed=3, n=3)
    assert all(v[name] == pytest.approx(truth[name], abs=1e-9) for v in exact for name in truth)


# --- the skills themselves, without ROS ---------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_domains_skills_build_the_first_towers_with_either_arm(seed):
    # Each piece is taken by the hand on its side, so pieces cross between the hands; a hand
    # left hovering over the tower used to knock the pyramid off when the other brought it.
    from midca.logic.domain import Domain, Problem
    from midca.robot.node import domain_pieces, lay_out
    from midca.robot.sim import HZ, Sim
    from midca.robot.skills import Skills
    domain, s = Domain.load("arsonist"), 0.035
    start = Problem.load(domain.folder / "problems" / "start.pl").init     # a, b, d; c
    actions = ["unstack(d,b)", "putdown(d)", "pickup(c)", "stack(c,b)", "pickup(d)", "stack(d,c)"]
    with Sim(seed=seed) as sim:
        lay_out(sim, domain_pieces(domain, start))
        skills = Skills(sim, seed)
        for action in actions:
            [answer] = domain.ask(frozenset(), f"robot_skills({action}, S)", 1)
            for name, args in answer["S"]:
                result = skills.run(name, args)
                assert result.ok, (action, name, args, result.reason)
        sim.step(HZ)                                                 # a second later
        (ax, ay, az), (dx, dy, dz) = sim.pose("a"), sim.pose("d")
        assert math.hypot(dx - ax, dy - ay) < 0.03                   # one tower: d on c on b on a
        assert dz - az == pytest.approx(2 * s + s / 2 + 0.045 / 2, abs=0.01)
        assert sim.held == {"left": None, "right": None}

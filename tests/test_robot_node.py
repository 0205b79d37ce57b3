"""The robot node as a separate process, heard over loopback by plain Cyclone DDS."""

import json
import math
import os
import subprocess
import time
from dataclasses import dataclass, field

import pytest
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint32

from midca.robot.transport import CONFIG_FILE   # noqa: F401  (points Cyclone DDS at loopback)

from conftest import MIDCA

DOMAIN = 150 + os.getpid() % 50           # a DDS domain of this test run's own


# ROS 2's messages as plain cyclonedds sees them: written here, not taken from midca.robot.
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



@pytest.fixture
def node(tmp_path):
    env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN)}
    proc = subprocess.Popen([str(MIDCA), "robot", "sim", "--max-seconds", "40"], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:                    # bounded: wait for "robot: ready"
        line = proc.stdout.readline()
        if "robot: ready" in line or line == "":
            break
    yield proc
    proc.kill()
    proc.wait(timeout=10)


def test_joint_states_reach_a_plain_cyclonedds_subscriber(node):
    # Written against plain cyclonedds, not midca's transport classes.
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    qos = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
              Policy.History.KeepLast(10), Policy.DataRepresentation(use_cdrv0_representation=True))
    participant = DomainParticipant(DOMAIN)
    reader = DataReader(participant, Topic(participant, "rt/robot/joint_states", JointState_), qos=qos)
    received, started = [], time.monotonic()
    while time.monotonic() - started < 3.0:
        received += [s for s in reader.take(N=100) if isinstance(s, JointState_)]
        time.sleep(0.01)
    assert received, "no joint states"
    assert "left_s0" in received[-1].name and "right_w2" in received[-1].name
    assert len(received[-1].position) == len(received[-1].name)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec / 1e9 for m in received]
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    assert rate >= 50, rate


def test_a_skill_command_gets_feedback(node):
    from midca.robot import transport as t
    with t.Bus(DOMAIN) as bus:
        commands = bus.publisher("/robot/skill", t.String_)
        feedback = bus.subscription("/robot/feedback", t.String_)
        assert commands.wait_for_subscribers(1, timeout=10)
        commands.publish(t.String_("not json"))                    # logged and ignored
        commands.publish(t.String_(json.dumps({"id": 7, "skill": "reach_above", "args": ["d"]})))
        commands.publish(t.String_(json.dumps({"id": 8, "skill": "fly", "args": []})))
        commands.publish(t.String_(json.dumps({"id": 9, "skill": "grasp", "args": ["zz"]})))
        codes, reasons, deadline = {}, {}, time.monotonic() + 30
        while time.monotonic() < deadline and not all(codes.get(i, [0])[-1] >= 2 for i in (7, 8, 9)):
            if feedback.wait(1.0):
                for m in feedback.take():
                    f = json.loads(m.data)
                    codes.setdefault(f["id"], []).append(f["code"])
                    reasons[f["id"]] = f["reason"]
        assert codes[7] == [0, 1, 2], codes           # not started, in progress, complete
        assert codes[8] == [0, 1, 3] and reasons[8].startswith("unknown skill 'fly'; known: reach_above,")
        assert codes[9] == [0, 1, 3] and reasons[9] == "unknown object 'zz'; known: a, b, c, d, table"


def published_views(pose_noise: float, seed: int, n: int = 20) -> tuple[list, dict]:
    """n object messages a node publishes over a real bus, and the true poses."""
    from midca.robot import transport as t
    from midca.robot.node import RobotNode
    from midca.robot.sim import Sim
    with Sim(seed=0) as sim, t.Bus(DOMAIN + 1) as bus:
        for name in "abc":
            sim.add_block(name, size=0.035)
        sim.step(120)
        listener = bus.subscription("/robot/objects", t.String_)
        node = RobotNode(sim, bus, seed=seed, pose_noise=pose_noise)
        assert listener.wait_for_publishers(1, timeout=5)
        views, deadline = [], time.monotonic() + 10
        while len(views) < n and time.monotonic() < deadline:
            node.publish(force=True)
            listener.wait(0.2)
            views += [json.loads(m.data)["poses"] for m in listener.take()]
        return views[:n], {name: sim.pose(name) for name in "abc"}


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


def test_a_baxter_joint_command_moves_the_arm_and_a_bad_one_is_ignored(node):
    from midca.robot import transport as t
    with t.Bus(DOMAIN) as bus:
        left = bus.publisher("/robot/limb/left/joint_command", t.JointCommand_)
        states = bus.subscription("/robot/joint_states", t.JointState_)
        assert left.wait_for_subscribers(1, timeout=10)

        def joint(name: str, wait: float) -> float:
            deadline, last = time.monotonic() + wait, None
            while time.monotonic() < deadline:
                states.wait(0.2)
                for m in states.take():
                    last = m.position[list(m.name).index(name)]
            return last

        e0 = joint("left_e0", 1.0)
        left.publish(t.JointCommand_(mode=t.JointCommand_.VELOCITY_MODE, command=[0.5],
                                     names=["left_e0"]))       # not position mode: ignored
        assert joint("left_e0", 1.5) == pytest.approx(e0, abs=0.01)
        left.publish(t.JointCommand_(mode=t.JointCommand_.POSITION_MODE, command=[0.3, e0 - 0.4],
                                     names=["left_s0", "left_e0"]))
        assert joint("left_s0", 3.0) == pytest.approx(0.3, abs=0.02)
        assert joint("left_e0", 0.5) == pytest.approx(e0 - 0.4, abs=0.02)
    node.kill()
    log = node.stdout.read()
    assert "ignored a joint command (only position mode" in log


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_domains_skills_build_the_first_towers_with_either_arm(seed):
    # Each piece is taken by the hand on its side, so pieces cross between the hands; a hand
    # left hovering over the tower used to knock the pyramid off when the other brought it.
    from midca.logic.domain import Domain, Problem
    from midca.robot import transport as t
    from midca.robot.node import RobotNode, domain_pieces, lay_out
    from midca.robot.sim import HZ, Sim
    domain, s = Domain.load("arsonist"), 0.035
    start = Problem.load(domain.folder / "problems" / "start.pl").init     # a, b, d; c
    actions = ["unstack(d,b)", "putdown(d)", "pickup(c)", "stack(c,b)", "pickup(d)", "stack(d,c)"]
    with Sim(seed=seed) as sim, t.Bus(DOMAIN + 2) as bus:
        lay_out(sim, domain_pieces(domain, start))
        node = RobotNode(sim, bus, seed=seed)
        for action in actions:
            [answer] = domain.ask(frozenset(), f"robot_skills({action}, S)", 1)
            for name, args in answer["S"]:
                result = node.run_skill({"skill": name, "args": args})
                assert result.ok, (action, name, args, result.reason)
        sim.step(HZ)                                                 # a second later
        (ax, ay, az), (dx, dy, dz) = sim.pose("a"), sim.pose("d")
        assert math.hypot(dx - ax, dy - ay) < 0.03                   # one tower: d on c on b on a
        assert dz - az == pytest.approx(2 * s + s / 2 + 0.045 / 2, abs=0.01)
        assert sim.held == {"left": None, "right": None}

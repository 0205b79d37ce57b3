"""The robot node as a separate process, heard over loopback by plain Cyclone DDS."""

import json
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
        commands.publish(t.String_(json.dumps({"id": 7, "skill": "pick", "args": ["left", "d"]})))
        commands.publish(t.String_(json.dumps({"id": 8, "skill": "fly", "args": []})))
        codes, deadline = {}, time.monotonic() + 30
        while time.monotonic() < deadline and not (codes.get(7, [0])[-1] >= 2 and codes.get(8, [0])[-1] >= 2):
            if feedback.wait(1.0):
                for m in feedback.take():
                    f = json.loads(m.data)
                    codes.setdefault(f["id"], []).append(f["code"])
                    if f["id"] == 8 and f["code"] == 3:
                        assert "unknown skill 'fly'" in f["reason"]
        assert codes[7] == [1, 2], codes              # in progress, then complete
        assert codes[8] == [1, 3]                     # in progress, then failed

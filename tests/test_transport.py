"""The ROS 2 transport: ROS 2's DDS mapping, over a real Cyclone DDS transport on loopback.

Every test runs real messages through real DDS entities; the cross-process tests start a
second Python process.  All traffic stays on the loopback interface (the shipped loopback
configuration is forced for this process and for the processes it starts), and every wait has
a timeout.  Each pytest process uses its own DDS domain, so that parallel runs on one host do
not hear one another.
"""
import importlib.resources
import json
import os
import select
import struct
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest


# Loopback only, whatever the caller's environment says; set before any participant exists.
LOOPBACK_XML = Path(str(importlib.resources.files("midca.robot") / "cyclonedds-loopback.xml"))
LOOPBACK_URI = "file://" + str(LOOPBACK_XML)
os.environ["CYCLONEDDS_URI"] = LOOPBACK_URI

from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.internal import InvalidSample  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.qos import Policy, Qos  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from midca.robot import transport  # noqa: E402
from midca.robot.transport import (  # noqa: E402
    Bus, Header_, JointCommand_, JointState_, String_, Time_, dds_topic_name, dds_type_name,
    make_bus, ros_default_qos, ros_type_name,
)

ROOT = Path(__file__).resolve().parent.parent
DOMAIN = 1 + os.getpid() % 101          # 1..101: ports below Linux's ephemeral range
STEP = 15.0                             # the longest any single wait in these tests may take
NAMES = [f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]


@pytest.fixture(autouse=True)
def _ros_env(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(DOMAIN))
    monkeypatch.setenv("CYCLONEDDS_URI", LOOPBACK_URI)


@pytest.fixture
def bus():
    with Bus() as b:
        yield b


# --------------------------------------------------------------------------------------------
# A second process.  PUBLISHER reads one JSON line of messages from stdin, publishes them once
# a subscriber matches, reports on stdout, then waits for a line on stdin before it closes its
# bus (so that the test can look at the writer while it is still there).  ECHO takes joint
# commands and sends each back on another topic.  Both give up by themselves after a deadline.
# --------------------------------------------------------------------------------------------

PUBLISHER = r"""
import json, select, sys
from midca.robot.transport import Bus, Header_, JointState_, Time_
need = int(sys.argv[1]) if len(sys.argv) > 1 else 1     # readers to wait for
messages = json.loads(sys.stdin.readline())
def build(d):
    h = d["header"]
    return JointState_(header=Header_(stamp=Time_(**h["stamp"]), frame_id=h["frame_id"]),
                       name=d["name"], position=d["position"], velocity=d["velocity"],
                       effort=d["effort"])
with Bus() as bus:
    pub = bus.publisher("/robot/joint_states", JointState_)
    if not pub.wait_for_subscribers(need, timeout=10.0):
        print("no subscriber", flush=True)
        sys.exit(3)
    for d in messages:
        pub.publish(build(d))
    acked = pub.wait_for_acks(timeout=5.0)
    print("sent", len(messages), "acked" if acked else "unacked", flush=True)
    select.select([sys.stdin], [], [], 10.0)       # the test says when to leave; 10 s at most
print("closed", flush=True)
"""

ECHO = r"""
import sys, time
from midca.robot.transport import Bus, JointCommand_
count = int(sys.argv[1])
with Bus() as bus:
    sub = bus.subscription("/robot/limb/left/joint_command", JointCommand_)
    pub = bus.publisher("/midca/echo/joint_command", JointCommand_)
    if not (pub.wait_for_subscribers(1, 10.0) and sub.wait_for_publishers(1, 10.0)):
        sys.exit(3)
    print("ready", flush=True)
    echoed, deadline = 0, time.monotonic() + 10.0
    while echoed < count and time.monotonic() < deadline:
        if sub.wait(max(0.0, deadline - time.monotonic())):
            for cmd in sub.take():
                pub.publish(cmd)
                echoed += 1
    pub.wait_for_acks(5.0)
    print("echoed", echoed, flush=True)
"""


def start(script: str, *args: str) -> subprocess.Popen:
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN), CYCLONEDDS_URI=LOOPBACK_URI)
    return subprocess.Popen([sys.executable, "-c", script, *args], cwd=ROOT, env=env, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def finish(proc: subprocess.Popen, timeout: float = STEP) -> tuple[str, str]:
    """Let the process end (closing its stdin tells it to); kill it if it overstays."""
    try:
        out, err = proc.communicate(timeout=timeout)      # closes stdin: "leave now"
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate(timeout=5)
        pytest.fail(f"the helper process overstayed and was killed; stderr:\n{err}")
    return out, err


def read_line(proc: subprocess.Popen, timeout: float) -> str:
    ready, _, _ = select.select([proc.stdout], [], [], timeout)
    return proc.stdout.readline().strip() if ready else ""


def joint_state(i: int) -> JointState_:
    return JointState_(
        header=Header_(stamp=Time_(sec=1_700_000_000 + i, nanosec=1000 * i + 7), frame_id="base"),
        name=list(NAMES),
        position=[0.25 * i + k / 8 for k in range(7)],
        velocity=[-0.5 * k for k in range(7)],
        effort=[float(i)] * 7)


def as_plain(state: JointState_) -> dict:
    return {"header": {"stamp": {"sec": state.header.stamp.sec,
                                 "nanosec": state.header.stamp.nanosec},
                       "frame_id": state.header.frame_id},
            "name": state.name, "position": state.position, "velocity": state.velocity,
            "effort": state.effort}


def receive(sub, count: int, timeout: float) -> list:
    got, deadline = [], time.monotonic() + timeout
    while len(got) < count:
        left = deadline - time.monotonic()
        if left <= 0 or not sub.wait(left):
            break
        got.extend(sub.take())
    return got


# --------------------------------------------------------------------------------------------
# Wire format and names.
# --------------------------------------------------------------------------------------------

def test_string_serialises_as_ros2_plain_cdr():
    expected = bytes.fromhex("00 01 00 00 06 00 00 00 68 65 6c 6c 6f 00")
    assert String_("hello").serialize() == expected
    assert String_("hello").serialize(use_version_2=False) == expected
    assert String_.deserialize(expected) == String_("hello")


def test_joint_state_uses_xcdr1_alignment():
    # frame_id "abcde" makes the position sequence's length end on an offset of 4 (mod 8), so
    # its float64 sits at 32 in XCDR1 (8-byte alignment) but would sit at 28 in XCDR2.
    msg = JointState_(header=Header_(stamp=Time_(sec=1, nanosec=2), frame_id="abcde"),
                      position=[1.5])
    payload = (struct.pack("<iI", 1, 2) + struct.pack("<I", 6) + b"abcde\0" + b"\0\0"
               + struct.pack("<I", 0)                       # name: empty
               + struct.pack("<I", 1) + b"\0" * 4 + struct.pack("<d", 1.5)
               + struct.pack("<II", 0, 0))                  # velocity, effort: empty
    assert msg.serialize() == b"\x00\x01\x00\x00" + payload
    assert JointState_.deserialize(msg.serialize()) == msg


def test_type_and_topic_names_follow_ros2():
    assert dds_type_name(String_) == "std_msgs::msg::dds_::String_"
    assert dds_type_name(Time_) == "builtin_interfaces::msg::dds_::Time_"
    assert dds_type_name(Header_) == "std_msgs::msg::dds_::Header_"
    assert dds_type_name(JointState_) == "sensor_msgs::msg::dds_::JointState_"
    assert dds_type_name(JointCommand_) == "baxter_core_msgs::msg::dds_::JointCommand_"
    assert ros_type_name(JointState_) == "sensor_msgs/msg/JointState"
    assert transport.MESSAGE_TYPES["baxter_core_msgs/msg/JointCommand"] is JointCommand_
    assert [f for f in JointState_.__dataclass_fields__] == [
        "header", "name", "position", "velocity", "effort"]
    assert [f for f in JointCommand_.__dataclass_fields__] == ["mode", "command", "names"]
    assert (JointCommand_.POSITION_MODE, JointCommand_.VELOCITY_MODE, JointCommand_.TORQUE_MODE,
            JointCommand_.RAW_POSITION_MODE) == (1, 2, 3, 4)
    for cls in transport.MESSAGE_TYPES.values():
        cls.__idl__.populate()
        assert cls.__idl__.keyless, cls
    assert dds_topic_name("/robot/joint_states") == "rt/robot/joint_states"
    assert dds_topic_name("chatter") == "rt/chatter"
    for bad in ("", "/", "/a//b", "/a/", "/a b", "~/x"):
        with pytest.raises(ValueError):
            dds_topic_name(bad)


def test_qos_is_ros2_default_with_xcdr1_only():
    qos = ros_default_qos()
    assert isinstance(qos[Policy.Reliability], Policy.Reliability.Reliable)
    assert qos[Policy.Durability] == Policy.Durability.Volatile
    assert qos[Policy.History] == Policy.History.KeepLast(10)
    assert qos[Policy.DataRepresentation] == Policy.DataRepresentation(
        use_cdrv0_representation=True, use_xcdrv2_representation=False)


def test_domain_and_config_from_the_environment(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    assert transport.domain_id() == 42
    monkeypatch.delenv("ROS_DOMAIN_ID")
    assert transport.domain_id() == 0
    monkeypatch.setenv("ROS_DOMAIN_ID", "lots")
    with pytest.raises(ValueError):
        transport.domain_id()
    monkeypatch.setenv("CYCLONEDDS_URI", "file:///somewhere/else.xml")
    assert transport.use_loopback_config() == "file:///somewhere/else.xml"      # user's wins
    assert os.environ["CYCLONEDDS_URI"] == "file:///somewhere/else.xml"
    monkeypatch.delenv("CYCLONEDDS_URI")
    assert transport.use_loopback_config() == LOOPBACK_URI
    assert os.environ["CYCLONEDDS_URI"] == LOOPBACK_URI
    assert transport.loopback_config_path() == LOOPBACK_XML


def test_loopback_config_file():
    ns = {"c": "https://cdds.io/config"}
    root = ET.parse(LOOPBACK_XML).getroot()
    domain = root.find("c:Domain", ns)
    assert domain.get("id") == "any"
    assert [i.get("name") for i in domain.findall("c:General/c:Interfaces/c:NetworkInterface", ns)] == ["lo"]
    assert domain.findtext("c:General/c:AllowMulticast", namespaces=ns) == "false"
    assert domain.findtext("c:Discovery/c:ParticipantIndex", namespaces=ns) == "auto"
    assert domain.findtext("c:Discovery/c:MaxAutoParticipantIndex", namespaces=ns) == "32"
    assert [p.get("address") for p in domain.findall("c:Discovery/c:Peers/c:Peer", ns)] == ["127.0.0.1"]


# --------------------------------------------------------------------------------------------
# One process.
# --------------------------------------------------------------------------------------------

def test_bus_in_one_process(bus):
    assert bus.domain == DOMAIN
    sub = bus.subscription("/chatter", String_)
    pub = bus.publisher("/chatter", String_)
    assert pub.dds_topic == sub.dds_topic == "rt/chatter"
    assert pub.wait_for_subscribers(1, STEP) and sub.wait_for_publishers(1, STEP)
    t0 = time.monotonic()
    assert not sub.wait(0.2) and time.monotonic() - t0 < 1.0        # nothing yet: times out
    for word in ("one", "two", "three"):
        pub.publish(String_(word))
    assert [m.data for m in receive(sub, 3, STEP)] == ["one", "two", "three"]
    with pytest.raises(TypeError):
        pub.publish(JointState_())
    with pytest.raises(TypeError):
        bus.publisher("/chatter", JointState_)          # one type per topic


def test_writer_offering_only_xcdr2_matches_nothing(bus):
    sub = bus.subscription("/robot/xcdr", JointState_)
    other = DomainParticipant(DOMAIN)
    try:
        topic = Topic(other, "rt/robot/xcdr", JointState_)
        xcdr2 = DataWriter(other, topic, qos=Qos(
            Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
            Policy.DataRepresentation(use_xcdrv2_representation=True)))
        assert not sub.wait_for_publishers(1, 1.0)
        assert sub._reader.get_requested_incompatible_qos_status().total_count >= 1
        xcdr1 = DataWriter(other, topic, qos=ros_default_qos())
        assert sub.wait_for_publishers(1, STEP) and sub.publisher_count() == 1
        del xcdr1, xcdr2
    finally:
        other.__del__()                                  # delete it now, not at collection


def test_make_bus_falls_back_to_cyclone_dds():
    if transport.rclpy_available():
        pytest.skip("rclpy is installed: make_bus returns the rclpy bus")
    with make_bus() as b:
        assert type(b) is Bus and b.domain == DOMAIN


@pytest.mark.skipif(not transport.rclpy_available(),
                    reason="rclpy (ROS 2 Jazzy) is not installed: midca's set-up does not install it yet")
def test_rclpy_bus_round_trip():
    with make_bus("midca_test") as b:
        assert isinstance(b, transport.RclpyBus)
        sub = b.subscription("/midca/test/joint_states", JointState_)
        pub = b.publisher("/midca/test/joint_states", JointState_)
        assert pub.wait_for_subscribers(1, STEP)
        pub.publish(joint_state(3))
        assert receive(sub, 1, STEP) == [joint_state(3)]


# --------------------------------------------------------------------------------------------
# Two processes.
# --------------------------------------------------------------------------------------------

def test_joint_states_from_another_process(bus):
    sent = [joint_state(i) for i in range(8)]             # within the keep-last 10 depth
    sub = bus.subscription("/robot/joint_states", JointState_)
    proc = start(PUBLISHER)
    try:
        proc.stdin.write(json.dumps([as_plain(s) for s in sent]) + "\n")
        proc.stdin.flush()
        got = receive(sub, len(sent), STEP)
        assert read_line(proc, STEP) == "sent 8 acked"
        writers = sub.matched_writers()                    # the other process's writer
        assert [(w.topic_name, w.type_name) for w in writers] == [
            ("rt/robot/joint_states", "sensor_msgs::msg::dds_::JointState_")]
        assert writers[0].qos[Policy.DataRepresentation] == Policy.DataRepresentation(
            use_cdrv0_representation=True, use_xcdrv2_representation=False)
        assert writers[0].participant_key != bus.participant.guid
        assert got == sent
        assert all(type(m) is JointState_ for m in got)
    finally:
        out, err = finish(proc)
    assert proc.returncode == 0, err
    assert out.splitlines()[-1] == "closed"


def test_subscriber_skips_invalid_samples_when_the_writer_leaves(bus):
    sent = [joint_state(i) for i in range(5)]
    sub = bus.subscription("/robot/joint_states", JointState_)
    # A plain reader on the same topic shows what the subscription hides.
    raw_participant = DomainParticipant(DOMAIN)
    try:
        raw = DataReader(raw_participant, Topic(raw_participant, "rt/robot/joint_states",
                                                JointState_, qos=ros_default_qos()),
                         qos=ros_default_qos())
        proc = start(PUBLISHER, "2")                        # two readers: sub and raw
        try:
            proc.stdin.write(json.dumps([as_plain(s) for s in sent]) + "\n")
            proc.stdin.flush()
            assert read_line(proc, STEP) == "sent 5 acked"  # acked by both readers
            got = receive(sub, len(sent), STEP)
            assert got == sent and sub.skipped == 0
            raw_valid = raw.take(N=64)                      # taken: the leaving needs a sample
            assert raw_valid == sent
        finally:
            out, err = finish(proc)                         # the writer leaves
        assert proc.returncode == 0, err

        # Until the leaving is seen, wait() sees only invalid samples: it skips them and
        # keeps waiting, and returns False at its timeout.
        deadline = time.monotonic() + STEP
        while sub.skipped == 0 and time.monotonic() < deadline:
            assert not sub.wait(0.2)
        assert sub.skipped >= 1
        assert sub.take() == [] and sub.publisher_count() == 0

        raw_samples, deadline = [], time.monotonic() + STEP
        while not raw_samples and time.monotonic() < deadline:
            raw_samples.extend(raw.take(N=64))
            time.sleep(0.02)
        assert raw_samples and all(isinstance(s, InvalidSample) for s in raw_samples)
    finally:
        raw_participant.__del__()


def test_joint_command_round_trip(bus):
    commands = [
        JointCommand_(mode=JointCommand_.POSITION_MODE, command=[0.1 * k for k in range(7)],
                      names=list(NAMES)),
        JointCommand_(mode=JointCommand_.VELOCITY_MODE, command=[-0.2] * 7, names=list(NAMES)),
        JointCommand_(mode=JointCommand_.TORQUE_MODE, command=[1.5, -2.5], names=NAMES[:2]),
        JointCommand_(mode=JointCommand_.RAW_POSITION_MODE, command=[], names=[]),
    ]
    pub = bus.publisher("/robot/limb/left/joint_command", JointCommand_)
    back = bus.subscription("/midca/echo/joint_command", JointCommand_)
    proc = start(ECHO, str(len(commands)))
    try:
        assert read_line(proc, STEP) == "ready"
        assert pub.wait_for_subscribers(1, STEP) and back.wait_for_publishers(1, STEP)
        # The echo stays until it has echoed every command: look at its writer first.
        assert [(w.topic_name, w.type_name) for w in back.matched_writers()] == [
            ("rt/midca/echo/joint_command", "baxter_core_msgs::msg::dds_::JointCommand_")]
        for cmd in commands:
            pub.publish(cmd)
        got = receive(back, len(commands), STEP)
        assert got == commands
    finally:
        out, err = finish(proc)
    assert proc.returncode == 0, err
    assert out.splitlines()[-1] == f"echoed {len(commands)}"

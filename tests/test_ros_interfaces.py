"""midca's ROS 2 interfaces (robot/interfaces/), as scripts/setup.sh builds them into .venv/.

The generated types are checked as rclpy sees them: their fields and constants, a trip
through ROS 2's serialisation, and a JointCommand sent from one process to another on
loopback.  Also the environment a child process is given (midca.robot.ros.child_environment).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
import rclpy
from baxter_core_msgs.msg import JointCommand
from geometry_msgs.msg import Point, Pose, Quaternion
from midca_msgs.action import Skill
from midca_msgs.msg import ObjectsSeen
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

from midca.robot.ros import MARK, child_environment


def a_command() -> JointCommand:
    return JointCommand(mode=JointCommand.POSITION_MODE, command=[0.25, -1.5, 3.0],
                        names=["left_s0", "left_s1", "left_e0"])


def test_the_types_import_from_any_folder_with_nothing_sourced(tmp_path):
    # A fresh start of this venv's Python, outside the repository, bootstraps itself and
    # finds each package's type support libraries (serialising needs them).
    code = ("import rclpy, baxter_core_msgs.msg as b, midca_msgs.action as a, midca_msgs.msg as m\n"
            "from rclpy.serialization import serialize_message as s\n"
            "for t in (b.JointCommand, m.ObjectsSeen, a.Skill.Goal, a.Skill.Result, a.Skill.Feedback):\n"
            "    s(t())\n")
    env = {k: v for k, v in child_environment(os.environ).items()
           if not k.startswith(("AMENT_", "ROS_", "PYTHON"))}
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_joint_command_is_rethinks():
    assert JointCommand.get_fields_and_field_types() == {
        "mode": "int32", "command": "sequence<double>", "names": "sequence<string>"}
    modes = {name: getattr(JointCommand, name)
             for name in ("POSITION_MODE", "VELOCITY_MODE", "TORQUE_MODE", "RAW_POSITION_MODE")}
    assert modes == {"POSITION_MODE": 1, "VELOCITY_MODE": 2, "TORQUE_MODE": 3, "RAW_POSITION_MODE": 4}


def test_objects_seen_names_shapes_poses_and_what_each_hand_holds():
    assert ObjectsSeen.get_fields_and_field_types() == {
        "header": "std_msgs/Header", "run": "string", "seq": "uint64",
        "names": "sequence<string>", "shapes": "sequence<string>",
        "poses": "sequence<geometry_msgs/Pose>", "left_hand": "string", "right_hand": "string"}
    empty = ObjectsSeen()
    assert (empty.left_hand, empty.right_hand) == ("", "")       # no hand holds anything


def test_skill_action_goal_result_and_feedback():
    assert Skill.Goal.get_fields_and_field_types() == {"skill": "string", "args": "sequence<string>",
                                                       "run": "string"}
    assert Skill.Result.get_fields_and_field_types() == {"success": "boolean", "reason": "string",
                                                         "seconds": "double",
                                                         "seen": "midca_msgs/ObjectsSeen",
                                                         "run": "string"}
    assert Skill.Feedback.get_fields_and_field_types() == {"stage": "string", "run": "string"}


@pytest.mark.parametrize("message", [
    a_command(),
    ObjectsSeen(header=Header(frame_id="world"), names=["a", "d"], shapes=["block", "roof"],
                poses=[Pose(position=Point(x=0.7, y=0.1, z=0.8)),
                       Pose(position=Point(x=0.6, y=-0.2, z=0.78),
                            orientation=Quaternion(z=0.7071, w=0.7071))],
                left_hand="", right_hand="d"),
    Skill.Goal(skill="reach_above", args=["table"]),
    Skill.Result(success=False, reason="pose not reached", seen=ObjectsSeen(names=["a"], shapes=["block"],
                                                                            poses=[Pose()])),
    Skill.Feedback(stage="moving above d"),
], ids=lambda m: type(m).__name__)
def test_a_message_survives_serialisation_unchanged(message):
    data = serialize_message(message)
    assert deserialize_message(data, type(message)) == message


PUBLISHER = """
import sys, time
import rclpy
from rclpy.duration import Duration
from baxter_core_msgs.msg import JointCommand

rclpy.init()
node = rclpy.create_node("midca_test_commander")
publisher = node.create_publisher(JointCommand, sys.argv[1], 10)
deadline = time.monotonic() + 20
while publisher.get_subscription_count() == 0:
    if time.monotonic() > deadline:
        sys.exit("no subscriber within 20 s")
    time.sleep(0.05)
publisher.publish(JointCommand(mode=JointCommand.POSITION_MODE, command=[0.25, -1.5, 3.0],
                               names=["left_s0", "left_s1", "left_e0"]))
if not publisher.wait_for_all_acked(Duration(seconds=10)):
    sys.exit("the subscriber did not acknowledge within 10 s")
"""


def test_a_joint_command_travels_between_two_processes_on_loopback(monkeypatch):
    # Loopback only, in a domain of this test's own and on a topic of its own.
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))
    topic = f"/midca_test_{os.getpid()}/joint_command"
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("midca_test_arm", context=context)
        received: list[JointCommand] = []
        node.create_subscription(JointCommand, topic, received.append, 10)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        child = subprocess.Popen([sys.executable, "-c", PUBLISHER, topic],
                                 stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 30
            while not received and time.monotonic() < deadline and child.poll() in (None, 0):
                executor.spin_once(timeout_sec=0.1)
            _, err = child.communicate(timeout=30)
        finally:
            child.kill()
        assert child.returncode == 0, err
        assert received == [a_command()]
    finally:
        rclpy.shutdown(context=context)


def test_a_child_loses_the_bootstrappers_library_path_and_mark_only():
    env = {"PATH": "/usr/bin", "LD_LIBRARY_PATH": "/venv/lib:/venv/ros_rcl.libs", MARK: "1",
           "ROS_DOMAIN_ID": "7"}
    assert child_environment(env) == {"PATH": "/usr/bin", "ROS_DOMAIN_ID": "7",
                                      "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    assert MARK in env                                    # the caller's own is left alone
    # A library path the bootstrapper did not set is the user's: it stays; so do the
    # user's own ROS 2 settings.
    assert child_environment({"LD_LIBRARY_PATH": "/opt/lib", "ROS_DOMAIN_ID": "3",
                              "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}) == {
        "LD_LIBRARY_PATH": "/opt/lib", "ROS_DOMAIN_ID": "3", "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    assert child_environment({})["ROS_DOMAIN_ID"] == "42"              # midca's private domain

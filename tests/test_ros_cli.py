"""`midca ros list|echo|hz` against a running robot node, on the tests' own network."""
import json

import pytest

from conftest import midca, needs_ros
from test_robot_node import start_node, stop_node

pytestmark = needs_ros


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    proc = start_node(tmp_path_factory.mktemp("node"))
    yield proc
    stop_node(proc)


def test_list_shows_the_nodes_topics_with_their_types_and_its_action(node):
    r = midca("ros", "list", "--json", "--wait", "20")
    assert r.returncode == 0, r.stderr
    found = json.loads(r.stdout)
    topics = {t["topic"]: t for t in found["topics"]}
    assert topics["/robot/joint_states"]["type"] == "sensor_msgs/msg/JointState"
    # (A node an earlier test killed stays in the graph until its lease ends: "at least".)
    assert int(topics["/robot/joint_states"]["publishers"]) >= 1
    assert topics["/robot/objects"]["type"] == "midca_msgs/msg/ObjectsSeen"
    assert topics["/robot/limb/left/joint_command"]["type"] == "baxter_core_msgs/msg/JointCommand"
    assert int(topics["/robot/limb/left/joint_command"]["subscribers"]) >= 1
    assert {"action": "/robot/skill", "type": "midca_msgs/action/Skill"} in found["actions"]
    people = midca("ros", "list", "--wait", "20").stdout.splitlines()
    assert people[0].split() == ["topic", "type", "publishers", "subscribers"]
    assert any(" ".join(line.split()).startswith("/robot/objects midca_msgs/msg/ObjectsSeen ")
               for line in people)
    assert "/robot/skill midca_msgs/action/Skill" in [" ".join(line.split()) for line in people]


def test_echo_prints_the_objects_the_robot_sees(node):
    r = midca("ros", "echo", "/robot/objects", "--json", "--count", "2", "--wait", "20")
    assert r.returncode == 0, r.stderr
    views = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(views) == 2
    assert sorted(views[0]["names"]) == ["a", "b", "c", "d"] and len(views[0]["poses"]) == 4
    assert set(views[0]["poses"][0]["position"]) == {"x", "y", "z"}
    assert views[0]["header"]["frame_id"] == "base"
    people = midca("ros", "echo", "/robot/objects", "--wait", "20").stdout
    assert people.splitlines()[-1] == "---" and 'frame_id: "base"' in people and "- position:" in people


def test_hz_measures_the_joint_states_rate(node):
    r = midca("ros", "hz", "/robot/joint_states", "--seconds", "2", "--json", "--wait", "20")
    assert r.returncode == 0, r.stderr
    figures = json.loads(r.stdout)
    assert figures["messages"] > 20 and figures["rate_hz"] > 20          # 66 Hz published
    assert 0 < figures["min_s"] <= figures["max_s"]


def test_an_unknown_topic_is_named_with_the_known_ones(node):
    r = midca("ros", "echo", "/robot/nothing", "--wait", "3")
    assert r.returncode == 1
    assert r.stderr.startswith("midca ros: no topic /robot/nothing on the ROS 2 network")
    assert "known: " in r.stderr and "/robot/joint_states" in r.stderr


def test_bad_usage_is_refused_in_one_line():
    assert midca("ros", "echo").stderr.strip() == \
        "midca ros: midca ros echo needs a topic, such as /robot/joint_states"
    assert midca("ros", "list", "/x").returncode == 2
    assert midca("ros", "hz", "/x", "--seconds", "0").returncode == 2


def test_a_middleware_that_is_not_installed_is_named_not_fatal(monkeypatch):
    # rcl would end the process; midca says what to do instead.
    monkeypatch.setenv("RMW_IMPLEMENTATION", "rmw_cyclonedds_cpp")
    r = midca("ros", "list", "--wait", "1")
    assert r.returncode == 1
    assert r.stderr.strip() == ("midca ros: RMW_IMPLEMENTATION=rmw_cyclonedds_cpp, which is not installed "
                                "here: unset it to use rmw_fastrtps_cpp, the middleware scripts/setup.sh installs")

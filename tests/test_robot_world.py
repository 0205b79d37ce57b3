"""The agent's side of the robot link, over a real Cyclone DDS bus on loopback.

The test plays the robot node by hand: plain publishers on /robot/objects and
/robot/feedback and a subscription on /robot/skill, on a bus of its own, in a DDS domain
of this test run's own.  Every wait is bounded by a few seconds.
"""
import importlib.resources
import json
import os
import threading
import time

import pytest

# Loopback only, whatever the caller's environment says; set before any participant exists.
os.environ["CYCLONEDDS_URI"] = "file://" + str(importlib.resources.files("midca.robot")
                                               / "cyclonedds-loopback.xml")

from midca.cycle.agent import Agent  # noqa: E402
from midca.logic.domain import Problem  # noqa: E402
from midca.robot import transport as t  # noqa: E402
from midca.robot import world as robot_world  # noqa: E402
from midca.robot.world import RobotLost, RobotWorld, parse_feedback, parse_view  # noqa: E402

DOMAIN = 200 + os.getpid() % 30           # 200..229: apart from the other robot tests' domains
WAIT = 5.0                                # the longest any single wait here may take

# The arsonist start state as the robot sees it: b on a, d on b, a and c on the table (top
# at -0.10).  The gaps sit well inside the tolerance of the domain's perceived/3 for its
# pieces, without depending on their exact size: a test of the link, not of the geometry.
START = {"poses": {"a": [0.6, 0.0, -0.0825], "b": [0.6, 0.0, -0.0405], "c": [0.6, 0.2, -0.0825],
                   "d": [0.6, 0.0, 0.0065]}, "held": []}
# d lifted off b and held.
HOLDING_D = {"poses": {**START["poses"], "d": [0.5, 0.1, 0.3]}, "held": ["d"]}
ROBOT_ATOMS = ("on(", "ontable(", "clear(", "holding(", "handempty")


class Robot:
    """The robot node's side of the link, by hand."""

    def __init__(self, bus):
        self.objects = bus.publisher("/robot/objects", t.String_)
        self.feedback = bus.publisher("/robot/feedback", t.String_)
        self.skill = bus.subscription("/robot/skill", t.String_)

    def send(self, publisher, *texts) -> None:
        """Publish and wait until the agent's reader has them all (reliable acks)."""
        for text in texts:
            publisher.publish(t.String_(text if isinstance(text, str) else json.dumps(text)))
        assert publisher.wait_for_acks(WAIT)

    def view(self, *views) -> None:
        self.send(self.objects, *views)

    def command(self) -> dict:
        assert self.skill.wait(WAIT), "no skill command"
        return json.loads(self.skill.take(1)[0].data)


@pytest.fixture
def start(arsonist):
    return Problem.load(arsonist.folder / "problems" / "start.pl").init


@pytest.fixture
def link(arsonist, start):
    """(robot, world): the hand-played robot and a RobotWorld, matched on every topic."""
    with t.Bus(DOMAIN) as robot_bus, t.Bus(DOMAIN) as agent_bus:
        robot = Robot(robot_bus)
        world = RobotWorld(arsonist, start, agent_bus)
        assert robot.objects.wait_for_subscribers(1, WAIT)
        assert robot.feedback.wait_for_subscribers(1, WAIT)
        assert robot.skill.wait_for_publishers(1, WAIT)
        assert world.commands.wait_for_subscribers(1, WAIT)
        yield robot, world


def robot_atoms(state) -> set:
    return {a for a in state if a.startswith(ROBOT_ATOMS)}


# --- checking messages, without a bus ------------------------------------------------

@pytest.mark.parametrize("text", [
    "not json", "[1, 2, 3]", "null", '"poses"', "{}", '{"poses": {}}', '{"held": []}',
    '{"poses": [], "held": []}', '{"poses": {}, "held": {}}',
    '{"poses": {"a": [0, 0]}, "held": []}', '{"poses": {"a": [0, 0, 0, 0]}, "held": []}',
    '{"poses": {"a": [0, 0, NaN]}, "held": []}', '{"poses": {"a": [0, Infinity, 0]}, "held": []}',
    '{"poses": {"a": [0, 0, "1"]}, "held": []}', '{"poses": {"a": [0, true, 0]}, "held": []}',
    '{"poses": {"a": [0, 0, 1' + "0" * 400 + ']}, "held": []}',
    '{"poses": {"a),x(": [0, 0, 0]}, "held": []}', '{"poses": {"A": [0, 0, 0]}, "held": []}',
    '{"poses": {"": [0, 0, 0]}, "held": []}', '{"poses": {"a b": [0, 0, 0]}, "held": []}',
    '{"poses": {}, "held": ["a]), halt, x(["]}', '{"poses": {}, "held": [1]}',
    "[" * 100_000,
])
def test_a_malformed_view_is_rejected(text):
    assert parse_view(text) is None


def test_a_valid_view_is_kept_with_float_coordinates():
    assert parse_view('{"poses": {"a_1": [0, 1, -2.5]}, "held": ["a_1"], "stamp": 3}') == \
        {"poses": {"a_1": [0.0, 1.0, -2.5]}, "held": ["a_1"]}
    assert parse_view(json.dumps(START)) == START


@pytest.mark.parametrize("text", [
    "{", "[1, 2]", '{"code": 2}', '{"id": 1}', '{"id": "1", "code": 2}', '{"id": true, "code": 2}',
    '{"id": 1.0, "code": 2}', '{"id": 1, "code": 2.0}', '{"id": 1, "code": 4}', '{"id": 1, "code": -1}',
    '{"id": 1, "code": true}', '{"id": 1, "code": 2, "reason": 7}',
])
def test_a_malformed_feedback_is_rejected(text):
    assert parse_feedback(text) is None


def test_a_valid_feedback_is_kept():
    assert parse_feedback('{"id": 3, "code": 3, "reason": "pose not reached"}') == \
        {"id": 3, "code": 3, "reason": "pose not reached"}
    assert parse_feedback('{"id": 3, "code": 1}') == {"id": 3, "code": 1, "reason": ""}


# --- the world over the bus ----------------------------------------------------------

def test_a_valid_view_becomes_state_atoms(link, start):
    robot, world = link
    robot.view(START)
    assert world.observe() == frozenset(start)                  # the start state, seen
    robot.view(HOLDING_D)
    state = world.observe()
    assert robot_atoms(state) == {"holding(d)", "on(b,a)", "ontable(a)", "ontable(c)",
                                  "clear(b)", "clear(c)"}
    assert "block(a)" in state and "pyramid(d)" in state         # the rest of the beliefs stay


def test_receive_hands_out_each_valid_message_once(link):
    robot, world = link
    robot.view(START, HOLDING_D)
    robot.send(robot.feedback, {"id": 9, "code": 1, "reason": ""})
    assert world.receive() == {"/robot/objects": [START, HOLDING_D],
                               "/robot/feedback": [{"id": 9, "code": 1, "reason": ""}]}
    assert world.receive() == {}
    robot.view(START)
    world.observe()                                              # drains on its own ...
    assert world.receive() == {"/robot/objects": [START]}        # ... and receive still hands it out
    assert world.receive() == {}


def test_malformed_views_are_logged_and_ignored(link, capsys):
    robot, world = link
    robot.view(HOLDING_D)
    before = world.observe()
    world.receive()
    capsys.readouterr()
    bad = ["not json", "[1, 2]", '{"poses": {}}', '{"poses": {"d": [0.6, 0.0, NaN]}, "held": []}',
           '{"poses": {"a),x(": [0, 0, 0]}, "held": []}', '{"poses": {}, "held": ["d]), halt, x(["]}']
    robot.view(*bad)
    assert world.observe() == before                             # still the last good view
    assert world.receive() == {}
    err = capsys.readouterr().err.splitlines()
    assert err == [f"midca: ignored a malformed message on /robot/objects: {text[:80]!r}" for text in bad]
    robot.view("x" * 200)
    world.observe()
    assert capsys.readouterr().err.strip() == \
        f"midca: ignored a malformed message on /robot/objects: {'x' * 80!r}"   # one short line
    robot.view(START)
    assert "on(d,b)" in world.observe()                          # a good view after them counts


def test_a_malformed_message_still_shows_the_robot_is_there(link, monkeypatch, capsys):
    robot, world = link
    robot.view(START)
    world.observe()
    monkeypatch.setattr(robot_world, "LOST_AFTER", 0.5)
    time.sleep(0.7)
    robot.view("garbage")
    world.observe()                                              # heard: not lost
    time.sleep(0.7)
    with pytest.raises(RobotLost, match="connection is lost"):   # silence: lost
        world.observe()


def answer(robot, replies, seen):
    """Play the robot for one command: note it, then send its feedback (the command's id
    put into each reply's "{id}")."""
    try:
        command = robot.command()
        seen.append(command)
        robot.send(robot.feedback, *(r.replace("{id}", str(command["id"])) for r in replies))
    except AssertionError as e:
        seen.append(e)


def test_a_malformed_feedback_does_not_end_a_skill(link, monkeypatch, capsys):
    robot, world = link
    monkeypatch.setattr(robot_world, "SKILL_TIMEOUT", WAIT)
    malformed = ['not json', '{"id": "{id}", "code": 2}', '{"id": {id}, "code": 2.0}',
                 '{"id": {id}, "code": 9}', '{"id": {id}, "code": 2, "reason": 7}']
    good = '{"id": {id}, "code": 3, "reason": "pose not reached"}'
    seen: list = []
    robot.view(START)
    robot_side = threading.Thread(target=answer, args=(robot, [*malformed, good], seen), daemon=True)
    robot_side.start()
    result = world.run("pickup", ["d"])
    robot_side.join(WAIT)
    assert seen and seen[0] == {"id": 1, "skill": "pickup", "args": ["d"]}, seen
    assert result == (False, "pose not reached")
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == len(malformed)
    assert all(line.startswith("midca: ignored a malformed message on /robot/feedback: ") for line in lines)
    assert world.receive()["/robot/feedback"] == [{"id": 1, "code": 3, "reason": "pose not reached"}]


def test_an_action_runs_its_skills_in_order_and_perceives_the_result(link, monkeypatch):
    robot, world = link
    monkeypatch.setattr(robot_world, "SKILL_TIMEOUT", WAIT)
    robot.view(START)
    world.observe()
    skills = world.operationalise("unstack(d,b)")          # the domain's robot_skills/2
    assert skills == [["reach_above", ["d"]], ["reach", ["d"]], ["grasp", ["d"]], ["raise", []]]
    seen: list = []

    def pick_up_d():
        for n in range(len(skills)):
            command = robot.command()
            seen.append(command)
            if n == len(skills) - 1:
                robot.view(HOLDING_D)                             # what the robot then shows
            robot.send(robot.feedback, json.dumps({"id": command["id"], "code": 2, "reason": ""}))
    robot_side = threading.Thread(target=pick_up_d, daemon=True)
    robot_side.start()
    result = world.act("unstack(d,b)")
    robot_side.join(WAIT)
    assert [(c["id"], c["skill"], c["args"]) for c in seen] == [
        (n, name, args) for n, (name, args) in enumerate(skills, 1)]
    assert result.ok and "holding(d)" in result.state and "on(d,b)" not in result.state
    assert [f["code"] for f in world.receive()["/robot/feedback"]] == [2, 2, 2, 2]


def test_a_failed_skill_stops_the_action_there(link, monkeypatch):
    robot, world = link
    monkeypatch.setattr(robot_world, "SKILL_TIMEOUT", WAIT)
    robot.view(START)
    world.observe()
    seen: list = []

    def fail_the_grasp():
        for code, reason in ((2, ""), (2, ""), (3, "no object between the fingers")):
            command = robot.command()
            seen.append(command["skill"])
            robot.send(robot.feedback, json.dumps({"id": command["id"], "code": code, "reason": reason}))
    robot_side = threading.Thread(target=fail_the_grasp, daemon=True)
    robot_side.start()
    result = world.act("unstack(d,b)")
    robot_side.join(WAIT)
    assert seen == ["reach_above", "reach", "grasp"]                     # no raise after it
    assert not result.ok and result.reason == "the robot's grasp failed: no object between the fingers"


def test_perceive_writes_the_inbox_into_memory(link, arsonist):
    robot, world = link
    agent = Agent(arsonist, world, strategy="exogenous", meta=False)
    robot.view(START, HOLDING_D)
    assert agent.step()[0] == "simulate"                         # the robot's world has no events
    name, outputs = agent.step()
    assert name == "perceive"
    assert agent.memory.get("inbox") == {"/robot/objects": [START, HOLDING_D]}
    assert outputs["messages"] == {"/robot/objects": 2}
    assert json.loads(json.dumps(outputs)) == outputs            # fit for the trace
    assert "holding(d)" in agent.memory.get("state")             # the newest view
    assert agent.trace.records[-1].outputs["messages"] == {"/robot/objects": 2}


def test_perceive_in_the_built_in_world_has_an_empty_inbox():
    agent = Agent.for_domain("arsonist", settings={"fire_probability": 0})
    agent.memory.set("inbox", {"stale": [1]})
    agent.step()
    name, outputs = agent.step()
    assert name == "perceive" and agent.memory.get("inbox") == {}
    assert "messages" not in outputs

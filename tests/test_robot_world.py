"""The agent's side of the robot link (RobotWorld over RobotLink), over real ROS 2 (rclpy).

The test plays the robot node by hand: an rclpy node of its own with a publisher of
/robot/objects and a /robot/skill action server whose answers each test scripts, spun in
a thread.  The network is the tests' own (conftest.py); every wait is bounded.
"""
import math
import threading
import time

import pytest

from conftest import needs_ros

WAIT = 10.0                       # the longest any single wait here may take

# The arsonist start state as the robot sees it: b on a, d on b, a and c on the table (top
# at -0.10).  The gaps sit well inside the tolerance of the domain's perceived/3 for its
# pieces, without depending on their exact size: a test of the link, not of the geometry.
START = {"poses": {"a": [0.6, 0.0, -0.0825], "b": [0.6, 0.0, -0.0405], "c": [0.6, 0.2, -0.0825],
                   "d": [0.6, 0.0, 0.0065]}, "held": []}
# d lifted off b and held.
HOLDING_D = {"poses": {**START["poses"], "d": [0.5, 0.1, 0.3]}, "held": ["d"]}
ROBOT_ATOMS = ("on(", "ontable(", "clear(", "holding(", "handempty")


def seen(view: dict, names=None, held=None):
    """An ObjectsSeen message of a view (names and held may be given as they are, to break it)."""
    from geometry_msgs.msg import Pose
    from midca_msgs.msg import ObjectsSeen
    msg = ObjectsSeen(names=list(view["poses"]) if names is None else names,
                      shapes=["block"] * len(view["poses"]))
    for xyz in view["poses"].values():
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = xyz
        msg.poses.append(pose)
    hands = view["held"] if held is None else held
    msg.left_hand = hands[0] if hands else ""
    msg.right_hand = hands[1] if len(hands) > 1 else ""
    return msg


class HandRobot:
    """The robot node's side, by hand: views out, skill goals in and answered from `script`
    (name -> a function of the goal handle giving (success, reason), which may take its
    time or wait to be cancelled); unscripted skills succeed at once."""

    def __init__(self, context):
        import rclpy
        from rclpy.action import ActionServer, CancelResponse, GoalResponse
        from rclpy.callback_groups import ReentrantCallbackGroup
        from rclpy.executors import MultiThreadedExecutor
        from midca_msgs.action import Skill
        from midca_msgs.msg import ObjectsSeen
        self.Skill = Skill
        self.node = rclpy.create_node("hand_robot", context=context)
        self.objects = self.node.create_publisher(ObjectsSeen, "/robot/objects", 10)
        self.goals: list = []                  # (skill, args), as they came
        self.cancelled: list = []              # skills whose cancel came
        self.script: dict = {}
        self.views_after: dict = {}            # skill -> a view to publish before answering
        self.server = ActionServer(self.node, Skill, "/robot/skill", execute_callback=self._execute,
                                   goal_callback=lambda g: GoalResponse.ACCEPT,
                                   cancel_callback=self._cancel, callback_group=ReentrantCallbackGroup())
        self.executor = MultiThreadedExecutor(num_threads=2, context=context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _cancel(self, handle):
        from rclpy.action import CancelResponse
        self.cancelled.append(handle.request.skill)
        return CancelResponse.ACCEPT

    def _execute(self, handle):
        skill, args = handle.request.skill, list(handle.request.args)
        self.goals.append((skill, args))
        handle.publish_feedback(self.Skill.Feedback(stage="queued"))
        ok, reason = self.script.get(skill, lambda h: (True, ""))(handle)
        if skill in self.views_after:
            self.view(self.views_after[skill])
        if handle.is_cancel_requested:
            handle.canceled()
        elif ok:
            handle.succeed()
        else:
            handle.abort()
        return self.Skill.Result(success=ok, reason=reason)

    def view(self, *views) -> None:
        for v in views:
            self.objects.publish(v if not isinstance(v, dict) else seen(v))

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=2)
        self.server.destroy()
        self.node.destroy_node()


def wait_cancel(handle, seconds: float = WAIT):
    """A script: hold the skill until it is cancelled (or `seconds` pass)."""
    deadline = time.monotonic() + seconds
    while not handle.is_cancel_requested and time.monotonic() < deadline:
        time.sleep(0.01)
    return False, "cancelled: the arms stopped where they were"


@pytest.fixture
def start(arsonist):
    from midca.logic.domain import Problem
    return Problem.load(arsonist.folder / "problems" / "start.pl").init


@pytest.fixture
def link(arsonist, start):
    """(robot, world): the hand-played robot and a RobotWorld, matched on every topic."""
    from midca.robot import ros
    from midca.robot.world import RobotLink, RobotWorld
    with ros.started() as context:
        robot = HandRobot(context)
        agent = RobotLink(context)
        world = RobotWorld(arsonist, start, agent)
        try:
            assert ros.wait(lambda: robot.objects.get_subscription_count() >= 1
                            and agent.client.server_is_ready(), agent.executor, WAIT)
            yield robot, world
        finally:
            agent.close()
            robot.close()


def robot_atoms(state) -> set:
    return {a for a in state if a.startswith(ROBOT_ATOMS)}


def collect(world, topic: str, n: int) -> list:
    """What receive() hands out on `topic` until there are n (bounded)."""
    got, deadline = [], time.monotonic() + WAIT
    while len(got) < n and time.monotonic() < deadline:
        got += world.receive().get(topic, [])
        time.sleep(0.01)
    return got


def settle(world, robot, view) -> frozenset:
    """Show a view and observe until the world has it."""
    from midca.robot.world import parse_view
    world.last_view = None
    robot.view(view)
    wanted = parse_view(seen(view))
    deadline = time.monotonic() + WAIT
    while world.last_view != wanted and time.monotonic() < deadline:
        world.observe()
        time.sleep(0.01)
    assert world.last_view == wanted
    return world.observe()


# --- checking messages -------------------------------------------------------------------

@needs_ros
@pytest.mark.parametrize("names, held, xyz", [
    (["a", "b"], None, None),                          # more names than poses
    (["a", "a", "b", "c"], None, None),                # a name twice
    (["a),x(", "b", "c", "d"], None, None),            # no plain atom
    (["A", "b", "c", "d"], None, None), (["", "b", "c", "d"], None, None),
    (["a b", "b", "c", "d"], None, None),
    (None, ["zz"], None),                              # holds what it does not see
    (None, ["d]), halt, x(["], None),
    (None, None, [0.6, math.nan, 0.0]), (None, None, [math.inf, 0.0, 0.0]),
])
def test_a_malformed_view_is_rejected(names, held, xyz):
    from midca.robot.world import parse_view
    view = START if xyz is None else {"poses": {**START["poses"], "a": xyz}, "held": []}
    assert parse_view(seen(view, names, held)) is None


@needs_ros
def test_a_valid_view_is_kept_with_float_coordinates():
    from midca.robot.world import parse_view
    assert parse_view(seen(START)) == START
    assert parse_view(seen(HOLDING_D)) == HOLDING_D
    assert parse_view(seen({"poses": {"a_1": [0, 1, -2.5]}, "held": ["a_1"]})) == \
        {"poses": {"a_1": [0.0, 1.0, -2.5]}, "held": ["a_1"]}


# --- the world over ROS 2 ---------------------------------------------------------------

@needs_ros
def test_a_valid_view_becomes_state_atoms(link, start):
    robot, world = link
    assert settle(world, robot, START) == frozenset(start)              # the start state, seen
    state = settle(world, robot, HOLDING_D)
    assert robot_atoms(state) == {"holding(d)", "on(b,a)", "ontable(a)", "ontable(c)",
                                  "clear(b)", "clear(c)"}
    assert "block(a)" in state and "pyramid(d)" in state                # the rest of the beliefs stay


@needs_ros
def test_receive_hands_out_each_valid_view_once(link):
    robot, world = link
    robot.view(START, HOLDING_D)
    assert collect(world, "/robot/objects", 2) == [START, HOLDING_D]
    assert world.receive() == {}
    robot.view(START)
    assert collect(world, "/robot/objects", 1) == [START]


@needs_ros
def test_malformed_views_are_logged_and_ignored(link, capsys):
    robot, world = link
    before = settle(world, robot, HOLDING_D)
    world.receive()
    capsys.readouterr()
    robot.view(seen(START, names=["a", "b"]), seen(START, held=["zz"]),
               seen({"poses": {**START["poses"], "d": [0.6, 0.0, math.nan]}, "held": []}))
    robot.view(HOLDING_D)                                   # one writer: it comes after them
    assert collect(world, "/robot/objects", 1) == [HOLDING_D]           # only good ones go in
    assert world.observe() == before                                    # still the good view
    lines = capsys.readouterr().err.splitlines()
    assert lines == ["midca: ignored a malformed message on /robot/objects: " + why for why in (
        "2 names and 4 poses", "a hand holds what is not seen: ['zz']",
        "the pose of d is not finite: [0.6, 0.0, nan]")]


@needs_ros
def test_a_malformed_message_still_shows_the_robot_is_there(link):
    # No sleeps against the time limit: the link is made to have heard nothing for long,
    # then a malformed view arrives, then the silence is made long again.
    from midca.robot import world as robot_world
    from midca.robot.world import RobotLost
    robot, world = link
    settle(world, robot, START)
    silent = 2 * robot_world.LOST_AFTER
    world.link.last_heard = time.monotonic() - silent
    robot.view(seen(START, names=["a"]))                             # malformed
    deadline = time.monotonic() + WAIT
    while time.monotonic() - world.link.last_heard > robot_world.LOST_AFTER and time.monotonic() < deadline:
        world.link.spin(0.05)
    world.observe()                                                  # heard: not lost
    world.link.last_heard -= silent
    with pytest.raises(RobotLost, match="connection is lost"):       # silence: lost
        world.observe()


# --- acting ----------------------------------------------------------------------------

@needs_ros
def test_an_action_runs_its_skills_in_order_and_perceives_the_result(link):
    robot, world = link
    settle(world, robot, START)
    skills = world.operationalise("unstack(d,b)")          # the domain's robot_skills/2
    assert skills == [["reach_above", ["d"]], ["reach", ["d"]], ["grasp", ["d"]], ["raise", []]]
    robot.views_after["raise"] = HOLDING_D                 # what the robot then shows
    result = world.act("unstack(d,b)")
    assert robot.goals == [(name, args) for name, args in skills]
    assert result.ok and "holding(d)" in result.state and "on(d,b)" not in result.state
    inbox = world.receive()
    assert [r["skill"] for r in inbox["/robot/skill/result"]] == ["reach_above", "reach", "grasp", "raise"]
    assert all(r["success"] for r in inbox["/robot/skill/result"])
    assert [f["stage"] for f in inbox["/robot/skill/feedback"]] == ["queued"] * 4


@needs_ros
def test_a_failed_skill_stops_the_action_there(link):
    robot, world = link
    settle(world, robot, START)
    robot.script["grasp"] = lambda h: (False, "no object between the fingers")
    result = world.act("unstack(d,b)")
    assert [name for name, _ in robot.goals] == ["reach_above", "reach", "grasp"]   # no raise after it
    assert not result.ok and result.reason == "the robot's grasp failed: no object between the fingers"
    assert world.in_flight() is None


@needs_ros
def test_a_skill_with_no_answer_in_time_is_cancelled_and_fails_the_action(link, monkeypatch):
    from midca.robot import world as robot_world
    robot, world = link
    settle(world, robot, START)
    monkeypatch.setattr(robot_world, "SKILL_TIMEOUT", 1.0)
    robot.script["reach"] = wait_cancel
    result = world.act("unstack(d,b)")
    assert not result.ok and result.reason == "the robot's reach failed: no answer within 1 s"
    assert robot.cancelled == ["reach"]


@needs_ros
def test_an_action_longer_than_the_wait_goes_on_into_the_next_cycle(link):
    robot, world = link
    settle(world, robot, START)
    world.act_wait = 0.2
    robot.script["grasp"] = lambda h: (time.sleep(0.6), (True, ""))[1]
    robot.views_after["raise"] = HOLDING_D
    first = world.act("unstack(d,b)")
    assert first.ok and first.pending and world.in_flight() == "unstack(d,b)"
    done, deadline = first, time.monotonic() + WAIT
    while done.pending and time.monotonic() < deadline:
        done = world.act("unstack(d,b)")                   # the next cycles go on with it
    assert done.ok and not done.pending and "holding(d)" in done.state
    assert [name for name, _ in robot.goals] == ["reach_above", "reach", "grasp", "raise"]   # each once


@needs_ros
def test_act_cancels_the_action_under_way_when_the_plan_no_longer_starts_with_it(link, arsonist):
    # The goal it served was changed or dropped: the plan Act finds is for another.
    from midca.cycle.agent import Agent
    from midca.cycle.object.act import Act
    robot, world = link
    settle(world, robot, START)
    world.act_wait = 0.2
    robot.script["reach"] = wait_cancel
    agent = Agent(arsonist, world, strategy="exogenous", meta=False)
    act, view = Act(), lambda: agent.memory.view(Act.reads, Act.writes)
    agent.memory.set("plan", ["unstack(d,b)", "putdown(d)"])
    out = act.run(view(), agent.ctx)
    assert out == {"action": "unstack(d,b)", "under_way": True}
    assert agent.memory.get("acting") == "unstack(d,b)" and agent.memory.get("expected") is None
    agent.memory.set("plan", ["pickup(c)"])                  # another goal's plan
    robot.script["reach"] = lambda h: (True, "")
    out = act.run(view(), agent.ctx)
    assert out["cancelled"] == "unstack(d,b)" and robot.cancelled == ["reach"]
    assert agent.memory.get("actions") == ["unstack(d,b)", "pickup(c)"]
    results = [(r["skill"], r["success"], r["reason"]) for r in world.receive()["/robot/skill/result"]]
    assert ("reach", False, "cancelled: the arms stopped where they were") in results


@needs_ros
def test_perceive_writes_the_inbox_into_memory(link, arsonist):
    import json
    from midca.cycle.agent import Agent
    robot, world = link
    agent = Agent(arsonist, world, strategy="exogenous", meta=False)
    robot.view(START, HOLDING_D)
    deadline = time.monotonic() + WAIT
    while len(world.inbox["/robot/objects"]) < 2 and time.monotonic() < deadline:
        world._drain(0.05)
    assert agent.step()[0] == "simulate"                         # the robot's world has no events
    name, outputs = agent.step()
    assert name == "perceive"
    assert agent.memory.get("inbox") == {"/robot/objects": [START, HOLDING_D]}
    assert outputs["messages"] == {"/robot/objects": 2}
    assert json.loads(json.dumps(outputs)) == outputs            # fit for the trace
    assert "holding(d)" in agent.memory.get("state")             # the newest view
    assert agent.trace.records[-1].outputs["messages"] == {"/robot/objects": 2}


def test_perceive_in_the_built_in_world_has_an_empty_inbox():
    from midca.cycle.agent import Agent
    agent = Agent.for_domain("arsonist", settings={"fire_probability": 0})
    agent.memory.set("inbox", {"stale": [1]})
    agent.step()
    name, outputs = agent.step()
    assert name == "perceive" and agent.memory.get("inbox") == {}
    assert "messages" not in outputs

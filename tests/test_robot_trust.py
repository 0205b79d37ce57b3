"""Whom the robot and the agent talk to (midca.robot.trust), over real ROS 2 (rclpy).

The node started by an agent ends with it, however the agent ends; the agent takes only
its own run's views, feedback and results, logs what it ignores (a few lines a kind,
however many messages come), says when another agent or robot node is on its domain,
and refuses to start when another run's node publishes there.  The spoofers here are
rclpy publishers and servers of this process, sending well-formed messages.  The
network is the tests' own (conftest.py: a domain id of this run's, loopback only);
every wait is bounded.
"""
import os
import re
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

from conftest import MIDCA, needs_ros

WAIT = 20.0                       # the longest any single wait here may take
RUN, OTHER = "run-ours", "run-theirs"
START = {"poses": {"a": [0.6, 0.0, -0.0825], "b": [0.6, 0.0, -0.0405], "c": [0.6, 0.2, -0.0825],
                   "d": [0.6, 0.0, 0.0065]}, "held": []}
HOLDING_D = {"poses": {**START["poses"], "d": [0.5, 0.1, 0.3]}, "held": ["d"]}


def seen(view: dict, run: str = RUN, seq: int = 0, stamp: int = 0):
    """An ObjectsSeen message of a view, of a run, numbered and stamped as given."""
    from geometry_msgs.msg import Pose
    from midca_msgs.msg import ObjectsSeen
    msg = ObjectsSeen(run=run, seq=seq, names=list(view["poses"]), shapes=["block"] * len(view["poses"]))
    msg.header.stamp.sec = stamp
    for xyz in view["poses"].values():
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = xyz
        msg.poses.append(pose)
    hands = view["held"]
    msg.left_hand = hands[0] if hands else ""
    return msg


class Robot:
    """A robot node's side, by hand, of one run: views out, and a skill action whose skills
    wait until `release` is set (each then succeeds)."""

    def __init__(self, context, run: str = RUN, name: str = "hand_robot"):
        import rclpy
        from rclpy.action import ActionServer, CancelResponse, GoalResponse
        from rclpy.callback_groups import ReentrantCallbackGroup
        from rclpy.executors import MultiThreadedExecutor
        from midca_msgs.action import Skill
        from midca_msgs.msg import ObjectsSeen
        self.Skill, self.run = Skill, run
        self.node = rclpy.create_node(name, context=context)
        self.objects = self.node.create_publisher(ObjectsSeen, "/robot/objects", 10)
        self.handles: list = []                  # the goal handles, as they came
        self.release = threading.Event()
        self.release.set()
        self.server = ActionServer(self.node, Skill, "/robot/skill", execute_callback=self._execute,
                                   goal_callback=lambda g: GoalResponse.ACCEPT,
                                   cancel_callback=lambda h: CancelResponse.ACCEPT,
                                   callback_group=ReentrantCallbackGroup())
        self.executor = MultiThreadedExecutor(num_threads=2, context=context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _execute(self, handle):
        self.handles.append(handle)
        handle.publish_feedback(self.Skill.Feedback(stage="queued", run=self.run))
        self.release.wait(WAIT)
        handle.succeed()
        return self.Skill.Result(success=True, run=self.run)

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=2)
        self.server.destroy()
        self.node.destroy_node()


@pytest.fixture
def start(arsonist):
    from midca.logic.domain import Problem
    return Problem.load(arsonist.folder / "problems" / "start.pl").init


@pytest.fixture
def ros_context():
    from midca.robot import ros
    with ros.started() as context:
        yield context


@pytest.fixture
def link(arsonist, start, ros_context):
    """(robot, world, spoofer): the robot of run RUN, a RobotWorld whose link expects that
    run, and a node of this process to spoof with; all matched on the objects' topic."""
    import rclpy
    from midca.robot import ros
    from midca.robot.world import RobotLink, RobotWorld
    robot = Robot(ros_context)
    agent = RobotLink(ros_context, run=RUN)
    world = RobotWorld(arsonist, start, agent)
    world.say.every = 3600.0                 # one window for the whole test: counts, not clocks
    spoofer = rclpy.create_node("spoofer", context=ros_context)
    try:
        assert ros.wait(lambda: robot.objects.get_subscription_count() >= 1
                        and agent.client.server_is_ready(), agent.executor, WAIT)
        yield robot, world, spoofer
    finally:
        spoofer.destroy_node()
        agent.close()
        robot.close()


def drain_until(world, done, seconds: float = WAIT) -> bool:
    deadline = time.monotonic() + seconds
    while not done() and time.monotonic() < deadline:
        world._drain(0.02)
    return done()


def lines(err: str, pattern: str) -> list[str]:
    return [line for line in err.splitlines() if re.search(pattern, line)]


# --- the log of what is ignored --------------------------------------------------------

def test_the_log_says_a_few_lines_a_kind_and_counts_the_rest():
    from midca.robot.trust import Throttled
    said, now = [], [0.0]
    log = Throttled(said.append, burst=2, every=10.0, clock=lambda: now[0])
    assert [log("a", f"a{i}") for i in range(5)] == [True, True, False, False, False]
    assert log("b", "b0") and log.held() == {"a": 3}
    now[0] = 10.0                                        # the next window
    assert log("a", "a5")
    assert said == ["a0", "a1", "b0", "a5 (3 more like it before, not shown)"]
    log("a", "a6"), log("a", "a7")
    log.flush("midca: ")
    assert said[-1] == "midca: 1 more lines of a were not shown" and log.held() == {}


# --- views ------------------------------------------------------------------------------

@needs_ros
def test_a_flood_of_views_of_another_run_is_ignored_said_once_and_logged_a_few_lines(link, capsys):
    from midca.robot.trust import BURST
    robot, world, spoofer = link
    from midca_msgs.msg import ObjectsSeen
    fake = spoofer.create_publisher(ObjectsSeen, "/robot/objects", 10)
    assert drain_until(world, lambda: fake.get_subscription_count() >= 1)
    capsys.readouterr()
    for i in range(200):                        # well formed, newer, numbered: of another run
        fake.publish(seen(HOLDING_D, run=OTHER, seq=10_000 + i, stamp=10**6))
        world._drain(0.0)
    assert drain_until(world, lambda: world.foreign.get(OTHER, 0) >= 2 * BURST)
    robot.objects.publish(seen(START, seq=1, stamp=1))
    assert drain_until(world, lambda: world.last_view is not None)
    assert world.last_view == START and "holding(d)" not in world.observe()
    assert world.receive()["/robot/objects"] == [START]            # only its own run's view
    err = capsys.readouterr().err
    assert len(lines(err, "another robot node is on ROS_DOMAIN_ID=")) == 1
    assert f"views of run {OTHER} arrive on /robot/objects, and this run is {RUN}" in err
    assert len(lines(err, rf"ignored a view of another run \({OTHER}\)")) == BURST
    assert world.say.held()["views of another run"] == world.foreign[OTHER] - BURST   # counted
    assert "Traceback" not in err


@needs_ros
def test_views_of_ever_new_runs_are_told_apart_up_to_a_bound_then_counted_together(arsonist, start, capsys):
    from types import SimpleNamespace
    from midca.robot.world import FOREIGN_KEPT, MORE_RUNS, RobotWorld
    world = RobotWorld(arsonist, start, SimpleNamespace(run=RUN))    # no ROS: views handed in
    world.say.every = 3600.0
    for i in range(3 * FOREIGN_KEPT):
        world._take_view(seen(START, run=f"r{i}", seq=1))
    assert len(world.foreign) == FOREIGN_KEPT + 1 and world.foreign[MORE_RUNS] == 2 * FOREIGN_KEPT - 1
    err = capsys.readouterr().err
    assert len(lines(err, "another robot node is on")) == FOREIGN_KEPT + 1
    assert world.last_view is None                                  # none of them taken


@needs_ros
def test_a_stale_view_of_the_run_itself_is_ignored_and_logged(link, capsys):
    robot, world, _ = link
    capsys.readouterr()
    robot.objects.publish(seen(START, seq=5, stamp=5))
    robot.objects.publish(seen(HOLDING_D, seq=3, stamp=9))        # numbered before 5: stale
    robot.objects.publish(seen(START, seq=6, stamp=6))
    got = []
    assert drain_until(world, lambda: got.extend(world.receive().get("/robot/objects", [])) or len(got) >= 2)
    assert got == [START, START] and world.last_seq == 6
    assert lines(capsys.readouterr().err, "stale") == \
        ["midca: ignored a stale view on /robot/objects: number 3, after 5"]


@needs_ros
def test_an_unnumbered_view_stamped_before_the_last_is_stale(link, capsys):
    robot, world, _ = link
    capsys.readouterr()
    robot.objects.publish(seen(START, stamp=7))
    robot.objects.publish(seen(HOLDING_D, stamp=4))
    robot.objects.publish(seen(START, stamp=7))                     # the same instant: not stale
    got = []
    assert drain_until(world, lambda: got.extend(world.receive().get("/robot/objects", [])) or len(got) >= 2)
    assert got == [START, START]
    assert lines(capsys.readouterr().err, "stale") == ["midca: ignored a stale view on /robot/objects: "
                                                        "stamped 4.000000000 s, after 7.000000000 s"]


@needs_ros
def test_objects_the_domain_does_not_describe_are_dropped_from_the_view_and_logged(link, capsys):
    robot, world, _ = link
    capsys.readouterr()
    robot.objects.publish(seen({"poses": {**START["poses"], "zz": [0.6, 0.3, -0.0825]}, "held": []}, seq=1))
    assert drain_until(world, lambda: world.last_view is not None)
    assert world.last_view == START
    assert not any("zz" in atom for atom in world.observe())
    assert lines(capsys.readouterr().err, "zz") == [
        "midca: ignored objects the domain does not describe in a view on /robot/objects: zz "
        "(known: a, b, c, d)"]


@needs_ros
def test_the_agent_refuses_to_start_when_another_runs_node_publishes_on_its_domain(link, capsys):
    from midca_msgs.msg import ObjectsSeen
    from midca.robot.world import RobotConflict
    robot, world, spoofer = link
    fake = spoofer.create_publisher(ObjectsSeen, "/robot/objects", 10)
    assert drain_until(world, lambda: fake.get_subscription_count() >= 1)
    fake.publish(seen(START, run=OTHER, seq=1))
    assert drain_until(world, lambda: OTHER in world.foreign)
    robot.objects.publish(seen(START, seq=1))
    with pytest.raises(RobotConflict, match=rf"another robot node is on ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} "
                                            rf"\(run {OTHER}; this run is {RUN}\)"):
        world.wait_ready(WAIT)


# --- feedback and results ----------------------------------------------------------------

@needs_ros
def test_feedback_of_another_run_for_the_goal_in_flight_is_ignored_and_logged(link, capsys):
    from midca_msgs.action import Skill
    robot, world, spoofer = link
    robot.objects.publish(seen(START, seq=1))
    assert drain_until(world, lambda: world.last_view is not None)
    world.act_wait = 0.1
    robot.release.clear()                                          # the skill waits
    assert world.act("unstack(d,b)").pending
    assert drain_until(world, lambda: robot.handles and world.flight.stages == ["queued"])
    fake = spoofer.create_publisher(Skill.Impl.FeedbackMessage, "/robot/skill/_action/feedback", 10)
    assert drain_until(world, lambda: fake.get_subscription_count() >= 1)
    capsys.readouterr()
    goal_id = robot.handles[0].goal_id                             # the goal in flight's own id
    for _ in range(3):
        fake.publish(Skill.Impl.FeedbackMessage(goal_id=goal_id,
                                                feedback=Skill.Feedback(stage="spoofed", run=OTHER)))
    assert drain_until(world, lambda: "feedback of another run" in world.say._windows)
    robot.release.set()
    done, deadline = world.act("unstack(d,b)"), time.monotonic() + WAIT
    while done.pending and time.monotonic() < deadline:
        done = world.act("unstack(d,b)")
    assert done.ok and not done.pending
    stages = [f["stage"] for f in world.receive()["/robot/skill/feedback"]]
    assert "spoofed" not in stages and stages.count("queued") == 4
    assert lines(capsys.readouterr().err, "feedback")[0] == \
        f"midca: ignored feedback of another run ({OTHER}) for the skill in flight"


@needs_ros
def test_a_result_answered_by_a_server_that_does_not_know_the_goal_is_ignored_and_asked_again(
        link, ros_context, capsys):
    # Another node's skill server answers a result request for a goal it does not have at
    # once, with STATUS_UNKNOWN; the agent's node answers when the skill ends.  Played here
    # by a result service of its own, which answers the first request and then goes.
    from rclpy.executors import SingleThreadedExecutor
    from midca_msgs.action import Skill
    robot, world, spoofer = link
    asked = []

    def answer(request, response):
        asked.append(request.goal_id)
        response.status = 0                                  # STATUS_UNKNOWN
        return response

    service = spoofer.create_service(Skill.Impl.GetResultService, "/robot/skill/_action/get_result", answer)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(spoofer)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        assert drain_until(world, lambda: world.link.node.count_services("/robot/skill/_action/get_result") >= 2)
        robot.objects.publish(seen(START, seq=1))
        assert drain_until(world, lambda: world.last_view is not None)
        capsys.readouterr()
        robot.release.clear()                                # the first skill waits
        world.act_wait = 0.1
        assert world.act("unstack(d,b)").pending
        assert drain_until(world, lambda: "results of another node" in world.say._windows)
    finally:
        executor.shutdown(timeout_sec=5)
        thread.join(timeout=5)
        spoofer.destroy_service(service)
    assert len(asked) == 1
    robot.release.set()
    done, deadline = world.act("unstack(d,b)"), time.monotonic() + WAIT
    while done.pending and time.monotonic() < deadline:
        done = world.act("unstack(d,b)")
    assert done.ok and not done.pending, done.reason
    assert lines(capsys.readouterr().err, "result request") == [
        "midca: ignored an answer to a skill's result request: its server does not know the goal"]
    assert [r["success"] for r in world.receive()["/robot/skill/result"]] == [True] * 4


# --- other agents and nodes on the domain --------------------------------------------------

@needs_ros
def test_a_second_agent_and_a_second_robot_node_on_the_domain_are_said(link, capsys):
    import rclpy
    from midca_msgs.msg import ObjectsSeen
    from midca.robot import ros
    robot, world, spoofer = link
    capsys.readouterr()
    with ros.started() as elsewhere:                                  # a participant of its own
        other = rclpy.create_node("midca_agent", context=elsewhere)  # another agent's node
        second = spoofer.create_publisher(ObjectsSeen, "/robot/objects", 10)   # another robot's
        domain = os.environ["ROS_DOMAIN_ID"]
        assert drain_until(world, lambda: world._told == (1, 2))
        err = capsys.readouterr().err
        assert lines(err, "another midca agent") == [f"midca: another midca agent is on ROS_DOMAIN_ID={domain} (or was: "
                                       "a killed one stays listed for about 20 s); two agents on one "
                                       "domain send their skills to the same robot nodes"]
        assert lines(err, "robot nodes publish") == [f"midca: 2 robot nodes publish /robot/objects or serve "
                                             f"/robot/skill on ROS_DOMAIN_ID={domain}; this agent takes "
                                             f"only the messages of run {RUN}"]
        world._looked = 0.0
        world._drain(0.0)                                            # looked again: nothing new
        assert capsys.readouterr().err == ""
        other.destroy_node()


# --- the node of a run ---------------------------------------------------------------------

@needs_ros
def test_the_node_carries_its_run_and_numbers_its_views_and_refuses_another_runs_skills(tmp_path):
    from test_robot_node import client, outcome, start_node, stop_node, until
    from action_msgs.msg import GoalStatus
    from midca_msgs.action import Skill
    from midca_msgs.msg import ObjectsSeen
    proc = start_node(tmp_path, "--run", RUN)
    try:
        with client() as (n, executor, action):
            views = []
            n.create_subscription(ObjectsSeen, "/robot/objects", views.append, 100)
            assert until(executor, lambda: len(views) >= 5 and action.server_is_ready())
            assert {v.run for v in views} == {RUN}
            numbers = [v.seq for v in views]
            assert numbers == sorted(set(numbers)) and numbers[0] >= 1      # 1, 2, ...: in order
            for run, accepted in ((OTHER, False), (RUN, True), ("", True)):
                sending = action.send_goal_async(Skill.Goal(skill="home", run=run))
                assert until(executor, sending.done, WAIT)
                handle = sending.result()
                assert handle.accepted == accepted, run
                if accepted:
                    status, answer = outcome(executor, handle.get_result_async())
                    assert status == GoalStatus.STATUS_SUCCEEDED and answer.run == RUN
    finally:
        out = stop_node(proc)
    assert f"refused a skill of another run ({OTHER}; this node serves run {RUN})" in out
    assert "Traceback" not in out


def test_a_run_id_that_is_no_plain_word_is_refused_before_the_node_starts():
    from midca.errors import UsageError
    from midca.robot.launch import NodeOptions
    for bad in ("", "a b", "x" * 65, "run\n"):
        with pytest.raises(UsageError, match="--run takes 1 to 64 letters"):
            NodeOptions(run=bad).check()


# --- the node ends with the agent -------------------------------------------------------------

def children(pid: int) -> list[int]:
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def running(pid: int) -> bool:
    """Whether the process runs (a zombie, dead but not yet reaped, does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


@needs_ros
def test_the_node_an_agent_started_ends_when_the_agent_is_killed(tmp_path):
    from midca.robot import ros
    agent = subprocess.Popen([str(MIDCA), "run", "--robot", "sim", "--strategy", "exogenous",
                              "--set", "fire_probability=0", "--cycles", "100000", "--trace", "t.jsonl"],
                             cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    node = None
    try:
        trace, deadline = tmp_path / "t.jsonl", time.monotonic() + 90
        while time.monotonic() < deadline and agent.poll() is None and \
                (not trace.exists() or trace.read_text().count("\n") < 10):
            time.sleep(0.1)                                  # the agent is at work on the robot
        assert agent.poll() is None, agent.communicate()
        [node] = children(agent.pid)
        assert running(node)
        agent.send_signal(signal.SIGKILL)                    # no goodbye, no cleanup
        agent.wait(timeout=WAIT)
        deadline = time.monotonic() + 30                     # a bound, not a timing
        while time.monotonic() < deadline and running(node):
            time.sleep(0.1)
        assert not running(node), "the robot node outlived the agent"
    finally:
        if agent.poll() is None:
            agent.kill()
            agent.wait()
        if node is not None and running(node):
            os.kill(node, signal.SIGKILL)
        ros.clean_shared_memory()                            # what the killed agent left in /dev/shm


# --- two runs on one domain, as processes ------------------------------------------------------

def agent_run(cwd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    cwd.mkdir(exist_ok=True)
    return subprocess.run([str(MIDCA), "run", "--robot", "sim", "--strategy", "exogenous", "--set",
                           "fire_probability=0", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@needs_ros
def test_an_agent_refuses_to_start_beside_a_robot_node_of_another_run(tmp_path):
    from test_robot_node import start_node, stop_node
    node = start_node(tmp_path, "--run", OTHER)              # started by hand, on this domain
    try:
        r = agent_run(tmp_path / "agent", "--cycles", "3")
    finally:
        out = stop_node(node)
    assert r.returncode == 1, r.stderr
    assert f"another robot node is on ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (run {OTHER}; this run is " \
           in r.stderr
    assert "give this one a ROS_DOMAIN_ID of its own" in r.stderr
    assert "Traceback" not in r.stderr and "Traceback" not in out


@needs_ros
def test_a_second_run_on_the_domain_refuses_to_start_and_the_first_scores_as_alone(tmp_path):
    # The second run hears the first's node before it starts a node of its own, and stops:
    # no second node ever serves (or refuses) the first run's skills.
    import json
    first_dir = tmp_path / "first"
    first_dir.mkdir()
    # 40 cycles: time enough for the second run to start and stop while the first goes on
    first = subprocess.Popen([str(MIDCA), "run", "--robot", "sim", "--strategy", "exogenous", "--set",
                              "fire_probability=0", "--cycles", "40", "--trace", "t.jsonl", "--json"],
                             cwd=first_dir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        trace, deadline = first_dir / "t.jsonl", time.monotonic() + 90
        while time.monotonic() < deadline and first.poll() is None and \
                (not trace.exists() or trace.read_text().count("\n") < 20):
            time.sleep(0.1)
        assert first.poll() is None, first.communicate()
        second = agent_run(tmp_path / "second", "--cycles", "5")
        out, err = first.communicate(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert second.returncode == 1, second.stderr
    assert "another robot node is on ROS_DOMAIN_ID=" in second.stderr and "Traceback" not in second.stderr
    assert first.returncode == 0, err
    assert "Traceback" not in err
    summary = json.loads(out)
    from midca.cycle.agent import Agent                  # the built-in world, alone
    with Agent.for_domain("arsonist", "exogenous", 0, settings={"fire_probability": 0}) as alone:
        expected = alone.run(40)
    assert (summary["score"], summary["towers"]) == (expected["score"], expected["towers"])
    assert summary["towers"] >= 4

"""midca run on the simulated robot: the agent and the robot node in two processes, over
ROS 2 (rclpy) on the tests' own loopback network (conftest.py)."""
import json
import os
import re
import subprocess
import time

import pytest

from conftest import MIDCA, needs_ros

pytestmark = needs_ros


def run(*args, tmp_path, timeout=300):
    return subprocess.run([str(MIDCA), "run", "--robot", "sim", "--strategy", "exogenous",
                           "--set", "fire_probability=0", *args], capture_output=True, text=True,
                          cwd=tmp_path, timeout=timeout)


def test_the_tower_scenario_on_the_robot_scores_as_in_the_built_in_world(tmp_path):
    # 75 cycles of the paper's tower building, every action carried out by the simulated
    # Baxter's skills and every state perceived from its view: the built-in world's score.
    r = run("--trace", "t.jsonl", "--json", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    built_in = json.loads(subprocess.run([str(MIDCA), "run", "--strategy", "exogenous", "--set",
                                          "fire_probability=0", "--json"], capture_output=True,
                                         text=True, timeout=120).stdout)
    assert (out["score"], out["towers"]) == (built_in["score"], built_in["towers"]) == (35, 10)
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    acts = [rec for rec in records if rec["phase"] == "act" and rec["outputs"]["action"]]
    assert acts[0]["outputs"]["action"] == "unstack(d,b)"
    assert not any("failed" in a["outputs"] for a in acts)
    perceived = [rec["outputs"].get("messages", {}) for rec in records if rec["phase"] == "perceive"]
    assert len(perceived) == 75 and "/robot/objects" in perceived[0]          # seen from the start
    # Each of the 60 actions' skills went as a goal of the skill action, and came back.
    assert sum(m.get("/robot/skill/result", 0) for m in perceived) >= 4 * out["actions"] - 5


def test_a_skill_that_always_fails_makes_the_agent_plan_again_not_crash(tmp_path):
    r = run("--cycles", "8", "--fail-skill", "release", "--trace", "t.jsonl", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    failed = [rec["outputs"]["failed"] for rec in records if rec["phase"] == "act" and "failed" in rec["outputs"]]
    # Every putdown fails at its release (and now and then elsewhere, the hand still full).
    assert sum("the robot's release failed: release failed (fault injected)" in f for f in failed) >= 3
    assert all(f.startswith("the robot's ") for f in failed)
    replans = [rec for rec in records if rec["phase"] == "plan" and "plan" in rec["outputs"]]
    assert len(replans) >= 2                                     # it planned again after a failure


@pytest.mark.parametrize("how", ["kill", "time_up"])
def test_a_robot_node_that_goes_away_ends_the_run_cleanly_within_seconds(tmp_path, how):
    # Killed (SIGKILL: no goodbye) or at the end of its time (a clean shutdown).
    from midca.robot import ros
    # The node's time must outlast the agent's start on a busy machine (8 s did not, once).
    node = subprocess.Popen([str(MIDCA), "robot", "sim", "--max-seconds", "20" if how == "time_up" else "120"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    agent = subprocess.Popen([str(MIDCA), "run", "--robot", "ros", "--strategy", "exogenous",
                              "--set", "fire_probability=0", "--cycles", "100000", "--trace", "t.jsonl"],
                             cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        trace = tmp_path / "t.jsonl"
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and agent.poll() is None and \
                (not trace.exists() or trace.read_text().count("\n") < 30):
            time.sleep(0.1)                                 # the agent is at work
        assert agent.poll() is None, agent.communicate()
        if how == "kill":
            node.kill()
        node.wait(timeout=30)
        gone = time.monotonic()
        out, err = agent.communicate(timeout=60)
        quit_after = time.monotonic() - gone
    finally:
        for p in (node, agent):
            if p.poll() is None:
                p.kill()
                p.wait()
        ros.clean_shared_memory()                          # what the killed node left in /dev/shm
    assert agent.returncode == 1, err
    assert "the connection is lost" in err and "trace saved in t.jsonl" in err
    assert "Traceback" not in err
    assert quit_after < 5 + 10                             # LOST_AFTER, and room for a busy machine
    assert trace.read_text().count("\n") > 30


def test_a_killed_node_leaves_no_shared_memory_behind(tmp_path):
    # connect() stops the node it started; when that needs SIGKILL it removes what Fast DDS
    # left in /dev/shm.  Here the node is killed from outside, then connect() ends.
    import signal
    from midca.robot import ros
    from midca.robot.launch import NodeOptions, connect
    ros.clean_shared_memory()
    with connect(NodeOptions(max_seconds=60)) as (link, alive):
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and alive() and not link.client.server_is_ready():
            link.spin(0.1)
        assert link.client.server_is_ready()              # the node's segments exist
        os.kill(alive.pid, signal.SIGKILL)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and alive():
            time.sleep(0.05)
        assert not alive()
    assert ros.zombie_shared_memory() == []


def test_only_shared_memory_nobody_holds_is_cleaned(tmp_path):
    import fcntl
    from midca.robot import ros
    for name in ("fastrtps_0123456789abcdef", "fastrtps_fedcba9876543210"):
        (tmp_path / name).write_bytes(b"segment")
        (tmp_path / f"{name}_el").write_bytes(b"")
    with open(tmp_path / "fastrtps_0123456789abcdef_el", "rb") as held:     # a live owner
        fcntl.flock(held, fcntl.LOCK_EX)
        assert [p.name for p in ros.zombie_shared_memory(tmp_path)] == ["fastrtps_fedcba9876543210_el"]
        assert ros.clean_shared_memory(tmp_path) == 2
        assert sorted(p.name for p in tmp_path.iterdir()) == ["fastrtps_0123456789abcdef",
                                                              "fastrtps_0123456789abcdef_el"]


def test_a_block_dropped_in_transit_is_noticed_and_the_goal_still_achieved(tmp_path):
    # The node draws once per successful pickup; with seed 229 its draws at p = 0.5 keep the
    # first block, drop the second (c, in the first tower's plan) and keep the next six.
    r = run("--cycles", "14", "--seed", "229", "--drop-prob", "0.5", "--trace", "t.jsonl", "--force",
            "--json", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    drops = [rec for rec in records if rec["phase"] == "interpret" and rec["level"] == "object"
             and rec["outputs"]["discrepancy"]
             and any(o.startswith("not(holding(") for o in rec["outputs"]["discrepancy"][1])]
    assert drops, "no dropped block was noticed"
    drop = drops[0]
    # The goal the agent was pursuing when the block fell ...
    pursued = [rec["outputs"]["selected"] for rec in records if rec["phase"] == "intend"
               and rec["index"] < drop["index"] and rec["outputs"].get("selected")][-1]
    # ... is planned for again, from the state as perceived after the drop ...
    replans = [rec for rec in records if rec["phase"] == "plan" and rec["index"] > drop["index"]
               and rec["outputs"].get("goal") == pursued and "plan" in rec["outputs"]]
    assert replans, f"no new plan for {pursued} after the drop"
    # ... and achieved.
    achieved = [(g["cycle"], g["goal"]) for g in json.loads(r.stdout)["goals"] if g["op"] == "achieve"]
    assert any(cycle >= drop["cycle"] and goal == pursued for cycle, goal in achieved), (pursued, achieved)


def test_the_console_steps_the_agent_on_the_simulated_robot(tmp_path):
    r = subprocess.run([str(MIDCA), "console", "--robot", "sim", "--strategy", "exogenous",
                        "--set", "fire_probability=0"], input="\n\nskip 5\nshow\nmemory inbox\nquit\n",
                       capture_output=True, text=True, cwd=tmp_path, timeout=180)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert out.splitlines()[0] == 'cycle 1 simulate: {"events": []}'  # a robot's world: none
    assert re.search(r'"messages": \{"/robot/objects": \d+\}', out.splitlines()[1])   # seen through the topic
    assert "cycle 5: score" in out                              # whole cycles ran
    towers = out.split("cycle 5: score")[1]
    assert towers.index("[c]") < towers.index("[b]") < towers.index("[a]")   # c on b, built
    assert out.split("inbox = ")[1].startswith('{"/robot/objects": [{"poses": {')


def test_the_same_seed_gives_the_same_run_on_the_robot_with_noise_and_drops(tmp_path):
    # The physics runs within skills only, and each view after a skill draws its noise from
    # the seed: so the agent sees, decides and does the same, however busy the machine is.
    # (How many views arrive in between depends on the clock: perceive's counts are left out.)
    def once(name: str):
        r = run("--cycles", "30", "--seed", "3", "--drop-prob", "0.3", "--pose-noise", "0.002",
                "--trace", name, "--json", tmp_path=tmp_path)
        assert r.returncode == 0, r.stderr
        records = [json.loads(line) for line in (tmp_path / name).read_text().splitlines()]
        return json.loads(r.stdout), [rec for rec in records if rec["phase"] != "perceive"]
    first, again = once("1.jsonl"), once("2.jsonl")
    assert first == again
    summary, records = first
    drops = [rec for rec in records if rec["phase"] == "interpret" and rec["level"] == "object"
             and rec["outputs"]["discrepancy"]]
    assert drops and summary["towers"] >= 1                   # something to repeat: drops, towers


def test_a_dropped_goal_cancels_the_skill_under_way_on_the_node_and_the_arm_stops(arsonist):
    # Act against the real node (a quarter of real time, so a skill is caught halfway): the
    # plan it was carrying out is dropped, the skill is cancelled, and the arm holds still.
    from sensor_msgs.msg import JointState
    from midca.cycle.agent import Agent
    from midca.cycle.object.act import Act
    from midca.logic.domain import Problem
    from midca.robot.launch import NodeOptions, connect
    from midca.robot.world import RobotWorld
    start = Problem.load(arsonist.folder / "problems" / "start.pl").init
    with connect(NodeOptions(pace=0.25, max_seconds=120)) as (link, alive):
        joints: dict = {}
        link.node.create_subscription(JointState, "/robot/joint_states",
                                      lambda m: joints.update(zip(m.name, m.position)), 10)
        world = RobotWorld(arsonist, start, link, act_wait=0.2)
        world.wait_ready(60, alive)

        def arm_after(seconds: float) -> dict:
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                world.receive()
                time.sleep(0.01)
            return {k: v for k, v in joints.items() if k.startswith(("left_", "right_"))}

        def moved(a: dict, b: dict) -> float:
            return max(abs(a[k] - b[k]) for k in a)

        agent = Agent(arsonist, world, strategy="exogenous", meta=False)
        act, view = Act(), lambda: agent.memory.view(Act.reads, Act.writes)
        agent.memory.set("plan", ["unstack(d,b)", "putdown(d)"])
        assert act.run(view(), agent.ctx) == {"action": "unstack(d,b)", "under_way": True}
        before = arm_after(0.5)
        assert moved(before, arm_after(0.5)) > 0.002, "the arm is not moving yet"
        agent.memory.set("plan", [])                            # its goal was dropped
        assert act.run(view(), agent.ctx)["cancelled"] == "unstack(d,b)"
        results = []
        deadline = time.monotonic() + 20
        while not results and time.monotonic() < deadline:
            results = world.receive().get("/robot/skill/result", [])
            time.sleep(0.01)
        assert [(r["skill"], r["success"]) for r in results] == [("reach_above", False)]
        assert results[0]["reason"].startswith("cancelled")
        stopped = arm_after(0.3)
        assert moved(stopped, arm_after(1.0)) < 0.005                # held where it was

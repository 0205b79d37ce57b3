"""midca run on the simulated robot: two processes over Cyclone DDS on loopback."""
import json
import os
import subprocess
import time

from conftest import MIDCA

ENV = {**os.environ, "ROS_DOMAIN_ID": str(100 + os.getpid() % 50)}     # this run's own domain


def run(*args, tmp_path, timeout=240):
    return subprocess.run([str(MIDCA), "run", "--robot", "sim", "--strategy", "exogenous",
                           "--set", "fire_probability=0", *args], capture_output=True, text=True,
                          cwd=tmp_path, env=ENV, timeout=timeout)


def attempts(check, tries: int = 2):
    """The robot runs in real time, so physics may go another way from run to run: a
    behaviour must show in one of `tries` runs; the last run's failure is reported."""
    for i in range(tries):
        try:
            return check()
        except AssertionError:
            if i == tries - 1:
                raise


def test_the_simulated_baxter_builds_towers(tmp_path):
    attempts(lambda: builds_towers(tmp_path))


def builds_towers(tmp_path):
    r = run("--cycles", "20", "--trace", "t.jsonl", "--force", "--json", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    achieved = [g["goal"] for g in out["goals"] if g["op"] == "achieve"]
    assert ["on(c,b)"] in achieved                       # built by the robot, seen by perception
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    acts = [rec for rec in records if rec["phase"] == "act" and rec["outputs"]["action"]]
    assert acts[0]["outputs"]["action"] == "unstack(d,b)"
    # A skill the physics defeats (a pyramid that slides off) fails the action; the agent
    # perceives again and plans again, and the run goes on.
    for a in acts:
        if "failed" in a["outputs"] and a["cycle"] < 20:    # the run's last act has no next cycle
            later = [rec for rec in records if rec["index"] > a["index"] and rec["phase"] == "plan"]
            assert later and ("plan" in later[0]["outputs"] or "kept" in later[0]["outputs"])
    assert out["cycles"] == 20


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


def test_a_robot_node_that_dies_is_reported_within_5_seconds(tmp_path):
    # More cycles than the node's 8 s can serve, however fast the cycles go.
    node = subprocess.Popen([str(MIDCA), "robot", "sim", "--max-seconds", "8"], cwd=tmp_path, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        started = time.monotonic()
        r = subprocess.run([str(MIDCA), "run", "--robot", "ros", "--strategy", "exogenous",
                            "--set", "fire_probability=0", "--cycles", "100000", "--trace", "t.jsonl"],
                           capture_output=True, text=True, cwd=tmp_path, env=ENV, timeout=120)
    finally:
        node.kill()
        node.wait(timeout=10)
    assert r.returncode == 1
    assert "the connection is lost" in r.stderr and "trace saved in t.jsonl" in r.stderr
    assert time.monotonic() - started < 8 + 5 + 15                # the node's life, 5 s, start-up
    assert (tmp_path / "t.jsonl").read_text().count("\n") > 10


def test_a_block_dropped_in_transit_is_noticed_and_the_goal_still_achieved(tmp_path):
    attempts(lambda: dropped_and_achieved(tmp_path))


def dropped_and_achieved(tmp_path):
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
                       capture_output=True, text=True, cwd=tmp_path, env=ENV, timeout=180)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert out.splitlines()[0] == 'cycle 1 simulate: {"events": []}'  # a robot's world: none
    assert '"messages": {"/robot/objects": 1}' in out.splitlines()[1]   # seen through the topic
    assert "cycle 5: score" in out                              # whole cycles ran
    towers = out.split("cycle 5: score")[1]
    assert towers.index("[c]") < towers.index("[b]") < towers.index("[a]")   # c on b, built
    assert out.split("inbox = ")[1].startswith('{"/robot/objects": [{"poses": {')

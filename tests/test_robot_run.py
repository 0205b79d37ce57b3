"""midca run on the simulated robot: two processes over Cyclone DDS on loopback."""
import json
import os
import subprocess
import time

from conftest import MIDCA, midca

ENV = {**os.environ, "ROS_DOMAIN_ID": str(100 + os.getpid() % 50)}     # this run's own domain


def run(*args, tmp_path, timeout=240):
    return subprocess.run([str(MIDCA), "run", "--robot", "sim", "--strategy", "exogenous",
                           "--fire-prob", "0", *args], capture_output=True, text=True,
                          cwd=tmp_path, env=ENV, timeout=timeout)


def test_the_simulated_baxter_builds_towers(tmp_path):
    r = run("--cycles", "20", "--trace", "t.jsonl", "--json", tmp_path=tmp_path)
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
    r = run("--cycles", "8", "--fail-skill", "stack", "--trace", "t.jsonl", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    failed = [rec["outputs"]["failed"] for rec in records if rec["phase"] == "act" and "failed" in rec["outputs"]]
    assert failed and all("the robot's stack failed" in f for f in failed)
    replans = [rec for rec in records if rec["phase"] == "plan" and "plan" in rec["outputs"]]
    assert len(replans) >= 2                                     # it planned again after a failure


def test_a_robot_node_that_dies_is_reported_within_5_seconds(tmp_path):
    node = subprocess.Popen([str(MIDCA), "robot", "sim", "--max-seconds", "8"], cwd=tmp_path, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        started = time.monotonic()
        r = subprocess.run([str(MIDCA), "run", "--robot", "ros", "--strategy", "exogenous",
                            "--fire-prob", "0", "--cycles", "400", "--trace", "t.jsonl"],
                           capture_output=True, text=True, cwd=tmp_path, env=ENV, timeout=120)
    finally:
        node.kill()
        node.wait(timeout=10)
    assert r.returncode == 1
    assert "the connection is lost" in r.stderr and "trace saved in t.jsonl" in r.stderr
    assert time.monotonic() - started < 8 + 5 + 15                # the node's life, 5 s, start-up
    assert (tmp_path / "t.jsonl").read_text().count("\n") > 10

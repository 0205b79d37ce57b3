"""The simulated Baxter: its URDF, reaching by IK, pick and place, failures, speed."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest

from midca.robot import baxter
from midca.robot.sim import HZ, TABLE_TOP, Sim

# The simple model's joint table (robot/baxter.py): limits (lower, upper), effort, velocity.
TABLE = {
    "s0": (-1.70168, 1.70168, 50, 1.5),
    "s1": (-2.147, 1.047, 100, 1.5),
    "e0": (-3.05418, 3.05418, 50, 1.5),
    "e1": (-0.05, 2.618, 50, 1.5),
    "w0": (-3.059, 3.059, 15, 4.0),
    "w1": (-1.571, 2.094, 15, 4.0),
    "w2": (-3.059, 3.059, 15, 4.0),
}
BLOCK = 0.045


@pytest.fixture
def sim():
    with Sim(seed=0) as s:
        yield s


def test_urdf_is_written_and_loads_with_the_joints_and_limits_of_the_table(tmp_path):
    path = tmp_path / "baxter.urdf"
    text = baxter.urdf(path)
    assert path.read_text() == text
    ET.fromstring(text)                                  # well-formed XML
    client = p.connect(p.DIRECT)
    try:
        robot = p.loadURDF(str(path), useFixedBase=True, physicsClientId=client)
        joints = {}
        for i in range(p.getNumJoints(robot, physicsClientId=client)):
            info = p.getJointInfo(robot, i, physicsClientId=client)
            if info[2] != p.JOINT_FIXED:
                joints[info[1].decode()] = (info[2], info[8], info[9], info[10], info[11])
        links = {p.getJointInfo(robot, i, physicsClientId=client)[12].decode()
                 for i in range(p.getNumJoints(robot, physicsClientId=client))}
    finally:
        p.disconnect(client)
    assert len(joints) >= 15
    assert joints["head_pan"][0] == p.JOINT_REVOLUTE
    assert joints["head_pan"][1:3] == pytest.approx((-math.pi / 2, math.pi / 2), abs=1e-4)
    for arm in ("left", "right"):
        for j, (lower, upper, effort, velocity) in TABLE.items():
            kind, *limits = joints[f"{arm}_{j}"]
            assert kind == p.JOINT_REVOLUTE
            assert limits == pytest.approx([lower, upper, effort, velocity], abs=1e-5)
        for finger in ("l", "r"):
            assert joints[f"{arm}_gripper_{finger}_finger_joint"][0] == p.JOINT_PRISMATIC
        assert {f"{arm}_hand", f"{arm}_gripper"} <= links


def test_the_arms_are_mounted_at_45_degrees_and_the_gripper_point_past_the_hand(sim):
    for arm, sign in (("left", 1), ("right", -1)):
        mount = p.getLinkState(sim.robot, sim.link[f"{arm}_arm_mount"],
                               physicsClientId=sim.client)
        assert mount[4] == pytest.approx((0.024645, sign * 0.219645, 0.118588), abs=1e-6)
        assert p.getEulerFromQuaternion(mount[5])[2] == pytest.approx(sign * math.pi / 4, abs=1e-6)
        hand = np.array(p.getLinkState(sim.robot, sim.link[f"{arm}_hand"],
                                       physicsClientId=sim.client)[4])
        wrist = np.array(p.getLinkState(sim.robot, sim.link[f"{arm}_wrist"],
                                        physicsClientId=sim.client)[4])
        point, _ = sim.gripper_pose(arm)
        assert np.linalg.norm(hand - wrist) == pytest.approx(0.11355, abs=1e-6)
        assert np.linalg.norm(point - hand) == pytest.approx(0.025, abs=1e-6)
    names, q, v, e = sim.joint_states()
    assert len(names) == len(q) == len(v) == len(e) == 19
    assert {"head_pan", "left_s0", "right_w2", "right_gripper_r_finger_joint"} <= set(names)


def test_ik_reaches_points_above_the_table_pointing_down(sim):
    for arm, y in (("left", 0.15), ("right", -0.15), ("left", -0.05)):
        target = (0.65, y, TABLE_TOP + 0.15)
        start = sim.sim_time
        result = sim.reach(arm, target, timeout=3.0)
        assert result.ok, result.reason
        assert sim.sim_time - start <= 3.0
        here, orn = sim.gripper_pose(arm)
        assert np.linalg.norm(here - target) < 0.015
        z_axis = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        assert z_axis[2] < -0.99                         # the gripper points down


def test_pick_a_block_and_place_it_on_another(sim):
    sim.add_block("a", (0.62, 0.12))
    sim.add_block("b", (0.62, -0.05))
    picked = sim.pick("left", "a")
    assert picked.ok, picked.reason
    assert sim.pose("a")[2] > TABLE_TOP + BLOCK / 2 + 0.1       # it is up in the air
    placed = sim.place_on("left", "b")
    assert placed.ok, placed.reason
    sim.step(HZ)                                                 # a second later, still there
    (ax, ay, az), (bx, by, bz) = sim.pose("a"), sim.pose("b")
    assert math.hypot(ax - bx, ay - by) < 0.02
    assert az - bz == pytest.approx(BLOCK, abs=0.005)
    assert bz == pytest.approx(TABLE_TOP + BLOCK / 2, abs=0.003)   # b did not move off the table
    velocity, _ = p.getBaseVelocity(sim.objects["a"].body, physicsClientId=sim.client)
    assert np.linalg.norm(velocity) < 0.01
    assert sim.held["left"] is None


def test_a_pyramid_goes_on_a_block_with_the_other_arm(sim):
    sim.add_block("a", (0.60, -0.05))
    sim.add_roof("d", (0.66, -0.20))
    assert sim.pick("right", "d").ok
    result = sim.place_on("right", "a")
    assert result.ok, result.reason
    (dx, dy, dz), (ax, ay, az) = sim.pose("d"), sim.pose("a")
    assert math.hypot(dx - ax, dy - ay) < 0.02
    assert dz - az == pytest.approx(BLOCK / 2 + 0.06 / 2, abs=0.005)


def test_a_grasp_with_nothing_between_the_fingers_fails(sim):
    sim.add_block("a", (0.62, 0.12))
    assert sim.reach("left", (0.62, 0.25, TABLE_TOP + 0.03)).ok     # beside the block
    result = sim.grasp("left")
    assert not result.ok
    assert "no object" in result.reason
    assert sim.held["left"] is None


def test_a_reach_far_out_of_reach_fails_within_its_timeout(sim):
    start = sim.sim_time
    result = sim.reach("right", (1.8, -1.2, 0.4), timeout=2.0)
    assert not result.ok
    assert result.reason == "pose not reached"
    assert sim.sim_time - start == pytest.approx(2.0, abs=1 / HZ)     # simulated, not wall time
    assert sim.reach("right", (0.6, -0.1, 0.1)).ok                 # and it can come back


def test_an_object_too_heavy_to_hold_does_not_come_up(sim):
    sim.add_block("lead", (0.62, 0.12))
    p.changeDynamics(sim.objects["lead"].body, -1, mass=50.0, physicsClientId=sim.client)
    result = sim.pick("left", "lead")
    assert not result.ok
    assert result.reason == "object did not come up with the gripper"
    assert sim.pose("lead")[2] == pytest.approx(TABLE_TOP + BLOCK / 2, abs=0.01)


def test_random_places_follow_the_seed():
    def places(seed):
        with Sim(seed=seed) as s:
            for name in "abc":
                s.add_block(name)
            return [s.pose(n) for n in "abc"]
    assert places(3) == places(3)
    assert places(3) != places(4)


def test_a_step_advances_the_simulated_clock_by_its_period(sim):
    # How fast the steps run is a benchmark's (benchmarks/robot.py), not a test's.
    for name in "abc":
        sim.add_block(name)
    sim.step(10)
    start = sim.sim_time
    sim.step(2400)
    assert sim.sim_time - start == pytest.approx(2400 / HZ)


def test_a_free_spot_for_one_arm_is_on_its_side(sim):
    sim.add_block("a", (0.62, 0.0))
    for _ in range(20):
        (lx, ly), (rx, ry) = sim.free_spot(BLOCK, side="left"), sim.free_spot(BLOCK, side="right")
        assert ly >= 0 >= ry
        assert math.hypot(lx - 0.62, ly) >= 0.12 and math.hypot(rx - 0.62, ry) >= 0.12

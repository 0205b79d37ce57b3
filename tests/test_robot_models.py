"""The two Baxter models, the window, and the pieces the domain lays out on the table."""
from __future__ import annotations

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import pybullet as p
import pytest

from midca.logic.vocabulary import Vocabulary
from midca.logic.domain import Domain, Problem, resolve_domain
from midca.robot import models
from midca.robot.node import Piece, domain_pieces, lay_out
from midca.robot.sim import HZ, TABLE_TOP, Sim

from conftest import MIDCA, midca
from test_robot_sim import TABLE

PIECE = 0.035                       # the arsonist domain's pieces (robot.pl)


@pytest.fixture(scope="module")
def full():
    with Sim(seed=0, model="full") as s:
        yield s


def movable(sim) -> dict:
    return {n: sim.limits[n] for n in sim.movable}


def test_the_full_model_is_rethinks_baxter_with_the_joints_of_the_table(full):
    assert full.model.name == "full" and full.model.urdf.name == "baxter.urdf"
    joints = movable(full)
    assert len(joints) == 19                        # 14 arm joints, head pan, 4 finger joints
    for arm in ("left", "right"):
        for j, (lower, upper, effort, velocity) in TABLE.items():
            # Limits and speeds agree (w1's -pi/2 is the table's -1.571); efforts do not all:
            # this URDF gives s1 50 N m, the simple model 100.
            got_lower, got_upper, _, got_velocity = joints[f"{arm}_{j}"]
            assert (got_lower, got_upper, got_velocity) == pytest.approx((lower, upper, velocity), abs=1e-3)
    assert {"l_gripper_l_finger_joint", "r_gripper_r_finger_joint"} <= set(joints)
    # Meshes, not boxes: the torso's shape comes from a file of the package.
    shapes = p.getVisualShapeData(full.robot, physicsClientId=full.client)
    assert any(s[4].decode().endswith(".DAE") for s in shapes)


def test_the_full_model_picks_and_stacks_with_its_electric_gripper(full):
    full.add_block("a", (0.62, 0.12), size=PIECE)
    full.add_block("b", (0.62, -0.05), size=PIECE)
    picked = full.pick("left", "a")
    assert picked.ok, picked.reason
    fingers = full._fingers("left")
    assert fingers[0] == pytest.approx(-fingers[1], abs=1e-3)     # the paddles close together
    assert 0 < fingers[0] < full.model.open_q                     # and stop on the block
    placed = full.place_on("left", "b")
    assert placed.ok, placed.reason
    full.step(HZ)
    (ax, ay, az), (bx, by, bz) = full.pose("a"), full.pose("b")
    assert math.hypot(ax - bx, ay - by) < 0.02
    assert az - bz == pytest.approx(PIECE, abs=0.005)


def test_without_example_robot_data_the_full_model_says_how_to_get_it(tmp_path):
    assert models.find_full([str(tmp_path)]) is None
    with pytest.raises(models.ModelUnavailable, match="pip install 'example-robot-data"):
        models.full([str(tmp_path)])
    with pytest.raises(models.ModelUnavailable, match="known: simple, full"):
        models.load("mesh", tmp_path)


def test_the_simple_model_is_the_default(tmp_path):
    with Sim() as s:
        assert s.model.name == "simple"
        assert not any(d[4] for d in p.getVisualShapeData(s.robot, physicsClientId=s.client))


def test_gui_without_a_display_is_refused_in_one_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    r = subprocess.run([str(MIDCA), "robot", "sim", "--gui", "--max-seconds", "1"],
                       capture_output=True, text=True, cwd=tmp_path, env=env, timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "midca robot: --gui needs a display, and DISPLAY is not set "
        "(on a machine without one: xvfb-run -a midca ...)"]
    r = subprocess.run([str(MIDCA), "run", "--robot", "sim", "--gui"], capture_output=True,
                       text=True, cwd=tmp_path, env={**env, "DISPLAY": ":97"}, timeout=60)
    assert r.returncode == 2 and "cannot open the display ':97'" in r.stderr


@pytest.fixture
def virtual_display():
    """An Xvfb server of this test's own, yielded once it has said it is ready.

    The display's number is claimed by Xvfb's lock file (a number that is taken makes Xvfb
    end, and the next is tried), and readiness is Xvfb's SIGUSR1 to its parent, sent when it
    inherits the signal ignored: no probe connects, as the server resets when its last client
    leaves and refuses connections meanwhile (the cause of this test's old flakiness, in
    midca's own display check, which now keeps its connection)."""
    ready = threading.Event()
    # Xvfb says so again after each reset: the handler stays until the server has ended.
    previous = signal.signal(signal.SIGUSR1, lambda *_: ready.set())
    server = None
    try:
        for number in range(100 + os.getpid() % 800, 1000):
            server = subprocess.Popen(
                ["sh", "-c", f"trap '' USR1; exec Xvfb :{number} -nolisten tcp "
                             "-screen 0 1024x768x24"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            deadline = time.monotonic() + 60
            while server.poll() is None and not ready.wait(0.05):
                if time.monotonic() > deadline:
                    pytest.fail(f"Xvfb at :{number} did not say it was ready within 60 s")
            if ready.is_set():
                break
        else:
            pytest.fail("no display number from 100 to 999 was free for Xvfb")
        yield f":{number}"
    finally:
        if server is not None:
            server.terminate()
            server.wait(timeout=30)
        signal.signal(signal.SIGUSR1, previous)


@pytest.mark.skipif(shutil.which("Xvfb") is None,
                    reason="needs Xvfb (scripts/setup.sh installs it for the tests)")
def test_gui_opens_a_pybullet_window_on_a_virtual_display(tmp_path, virtual_display):
    env = {**os.environ, "DISPLAY": virtual_display}
    env.pop("XAUTHORITY", None)
    probe = ("from midca.robot.sim import Sim; import pybullet as p\n"
             "with Sim(gui=True) as s:\n"
             "    s.add_block('a', (0.6, 0.1)); s.step(10)\n"
             "    print('method', p.getConnectionInfo(s.client)['connectionMethod'], p.GUI)\n")
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True,
                       text=True, cwd=tmp_path, env=env, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    line = next(l for l in r.stdout.splitlines() if l.startswith("method"))
    method, gui = line.split()[1:]
    assert method == gui                             # a GUI connection: a window, not DIRECT
    r = subprocess.run([str(MIDCA), "robot", "sim", "--gui", "--max-seconds", "1"],
                       capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "robot: ready (simple model, 4 pieces)" in r.stdout


def test_the_domain_says_how_pieces_look_and_perception_reads_the_start_state_back():
    domain = Domain.load("arsonist")
    start = Problem.load(resolve_domain("arsonist") / "problems" / "start.pl").init
    pieces = domain_pieces(domain, start)
    assert {(x.name, x.shape, x.colour) for x in pieces} == {
        ("a", "block", "red"), ("b", "block", "royalblue"), ("c", "block", "forestgreen"),
        ("d", "roof", "gold")}
    with Sim(seed=0) as sim:
        lay_out(sim, pieces)
        sim.step(HZ // 2)
        d = sim.objects["d"]
        assert (d.width, d.height) == (PIECE, 0.045)
        colour = p.getVisualShapeData(sim.objects["a"].body, physicsClientId=sim.client)[0][7]
        assert colour == pytest.approx((1.0, 0.0, 0.0, 1.0))          # matplotlib's "red"
        assert sim.pose("a")[2] == pytest.approx(TABLE_TOP + PIECE / 2, abs=0.002)
        poses = {n: list(sim.pose(n)) for n in sim.objects}
    vocabulary = Vocabulary(domain)
    seen = vocabulary.perceived(vocabulary.unseen(start), poses, [])
    assert seen == start - vocabulary.unseen(start)       # exactly what perceivable/1 claims
    assert {a for a in seen if a.startswith("on(")} == {"on(b,a)", "on(d,b)"}


def test_a_domain_that_cannot_be_laid_out_says_what_it_lacks():
    blocks = Domain.load("blocksworld")
    with pytest.raises(ValueError, match=r"domain blocksworld has no robot_piece/5, which says how"):
        domain_pieces(blocks, frozenset({"block(a)", "ontable(a)", "clear(a)", "handempty"}))
    with pytest.raises(ValueError, match="domain meta has no stacks/1: nothing to lay out"):
        domain_pieces(Domain.load("meta"), frozenset())


def test_a_piece_of_unknown_colour_or_shape_is_named(tmp_path):
    with Sim() as sim:
        with pytest.raises(ValueError, match="piece a: unknown colour 'sky'"):
            lay_out(sim, [Piece("a", "block", PIECE, PIECE, "sky")])
        with pytest.raises(ValueError, match="piece b: unknown shape 'ball'; known: block, roof"):
            lay_out(sim, [Piece("b", "ball", PIECE, PIECE, "red")])


def test_bad_robot_options_are_refused_with_what_is_allowed(tmp_path):
    r = midca("robot", "sim", "--pose-noise", "0.5", cwd=tmp_path)
    assert r.returncode == 2 and "--pose-noise must be between 0 and 0.05" in r.stderr
    r = midca("run", "--robot", "sim", "--fail-skill", "fly", cwd=tmp_path)
    assert r.returncode == 2 and "unknown skill 'fly' for --fail-skill; known: reach_above, reach, grasp," in r.stderr
    r = midca("robot", "sim", "--model", "mesh", cwd=tmp_path)
    # argparse quotes the choices up to Python 3.12, not from 3.13 on.
    assert r.returncode == 2 and re.search(r"invalid choice: 'mesh' \(choose from '?simple'?, '?full'?\)",
                                           r.stderr)

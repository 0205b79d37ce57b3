"""`midca validate` and `midca plan --format ipc`: plans from anywhere, checked three ways
(each step can be done, the goal holds, the plan decomposes the problem's tasks)."""
from __future__ import annotations

import json

import pytest

from conftest import midca
from test_planners import RING, RING_STATE

SUSSMAN = "kb/domains/blocksworld/problems/sussman.pl"


@pytest.fixture
def ring(tmp_path):
    folder = tmp_path / "ring"
    (folder / "problems").mkdir(parents=True)
    (folder / "domain.pl").write_text(RING + "operator(honk, [], [], []).\n")
    (folder / "problems" / "to_c.pl").write_text(
        f"init([{', '.join(RING_STATE)}]).\ntasks([get_to(c)]).\ngoal([at(c)]).\n")
    return folder


def test_a_plan_midca_found_is_valid_in_each_format(tmp_path):
    as_json = midca("plan", "blocksworld", SUSSMAN, "--json")
    (tmp_path / "p.json").write_text(as_json.stdout)
    steps = json.loads(as_json.stdout)["plan"]
    (tmp_path / "p.txt").write_text("\n".join(steps) + "\n")
    (tmp_path / "p.val").write_text("".join(f"{i}: ({s.replace('(', ' ').replace(',', ' ').rstrip(')')}) [1]\n"
                                            for i, s in enumerate(steps)))
    (tmp_path / "p.ipc").write_text(midca("plan", "blocksworld", SUSSMAN, "--format", "ipc").stdout)
    for name, form in [("p.json", "json"), ("p.txt", "steps"), ("p.val", "steps"), ("p.ipc", "ipc")]:
        r = midca("validate", "blocksworld", SUSSMAN, str(tmp_path / name), "--json")
        assert r.returncode == 0, (name, r.stdout, r.stderr)
        verdict = json.loads(r.stdout)
        assert verdict["valid"] and verdict["actions"] == 6 and verdict["format"] == form


def test_a_step_that_cannot_be_done_is_named_with_its_reason(tmp_path):
    (tmp_path / "bad.txt").write_text("unstack(c,a)\nstack(c,b)\npickup(b)\n")
    r = midca("validate", "blocksworld", SUSSMAN, str(tmp_path / "bad.txt"))
    assert r.returncode == 1
    assert r.stdout.startswith("invalid: step 3, pickup(b): ")


def test_a_plan_that_misses_the_goal_is_invalid(tmp_path):
    (tmp_path / "short.txt").write_text("unstack(c,a)\nputdown(c)\n")
    r = midca("validate", "blocksworld", SUSSMAN, str(tmp_path / "short.txt"))
    assert r.returncode == 1
    assert r.stdout.strip() == "invalid: the goal does not hold at the end: on(a,b), on(b,c)"


def test_an_executable_plan_that_does_not_decompose_the_tasks_is_invalid(ring, tmp_path):
    problem = str(ring / "problems" / "to_c.pl")
    (tmp_path / "walk.txt").write_text("drive(a,b)\ndrive(b,c)\n")
    assert midca("validate", str(ring), problem, str(tmp_path / "walk.txt")).returncode == 0
    # Any walk that ends in c decomposes get_to(c), however it goes round ...
    (tmp_path / "roam.txt").write_text("drive(a,b)\ndrive(b,c)\ndrive(c,b)\ndrive(b,c)\n")
    r = midca("validate", str(ring), problem, str(tmp_path / "roam.txt"), "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["decomposition"] is True
    # ... but no method of get_to honks: executable, the goal holds, and still no solution.
    (tmp_path / "honk.txt").write_text("drive(a,b)\nhonk\ndrive(b,c)\n")
    r = midca("validate", str(ring), problem, str(tmp_path / "honk.txt"), "--json")
    verdict = json.loads(r.stdout)
    assert r.returncode == 1 and verdict["executable"] and verdict["goal"] and verdict["decomposition"] is False
    assert verdict["reason"].startswith("not a decomposition of the initial task network: step 2, honk")
    (tmp_path / "extra.txt").write_text("drive(a,b)\ndrive(b,c)\ndrive(c,d)\ndrive(d,a)\ndrive(a,b)\ndrive(b,c)\n")
    assert midca("validate", str(ring), problem, str(tmp_path / "extra.txt")).returncode == 0
    (tmp_path / "back.txt").write_text("drive(a,d)\ndrive(d,c)\ndrive(c,d)\n")
    r = midca("validate", str(ring), problem, str(tmp_path / "back.txt"), "--json")
    verdict = json.loads(r.stdout)
    assert r.returncode == 1 and verdict["executable"] and verdict["goal"] is False


def test_the_ipc_format_lists_actions_then_the_decomposition(ring):
    r = midca("plan", str(ring), str(ring / "problems" / "to_c.pl"), "--format", "ipc")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "==>" and lines[-1] == "<=="
    root = next(i for i, line in enumerate(lines) if line.startswith("root "))
    actions = [line.split() for line in lines[1:root]]
    methods = [line.split() for line in lines[root + 1:-1]]
    assert all(a[1] == "drive" and len(a) == 4 for a in actions)
    assert all(m[1] == "get_to" and m[3] == "->" and m[4] in {"arrived", "via"} for m in methods)
    ids = {a[0] for a in actions} | {m[0] for m in methods}
    children = {c for m in methods for c in m[5:]}
    assert children | set(lines[root].split()[1:]) == ids
    assert [a[2:] for a in actions][-1] == [actions[-1][2], "c"]


@pytest.mark.parametrize("plan_text, message", [
    ("==>\n0 drive a b\nroot x\n<==\n", "root takes the ids"),
    ("{\"plan\": 3}", "JSON plans are a list"),
    ("drive(a,b\n", "cannot read the step"),
])
def test_a_plan_file_that_cannot_be_read_names_its_line(ring, tmp_path, plan_text, message):
    (tmp_path / "plan").write_text(plan_text)
    r = midca("validate", str(ring), str(ring / "problems" / "to_c.pl"), str(tmp_path / "plan"))
    assert r.returncode != 0 and message in r.stderr and "Traceback" not in r.stderr
    assert str(tmp_path / "plan") in r.stderr or "plan:" in r.stderr


def test_a_missing_plan_file_is_bad_usage(ring):
    r = midca("validate", str(ring), str(ring / "problems" / "to_c.pl"), "no-such-plan")
    assert r.returncode == 2 and "no such plan file: no-such-plan" in r.stderr


def test_a_decomposition_given_with_the_plan_is_checked_step_by_step(ring, tmp_path):
    problem = str(ring / "problems" / "to_c.pl")
    good = midca("plan", str(ring), problem, "--format", "ipc").stdout
    (tmp_path / "good.ipc").write_text(good)
    assert midca("validate", str(ring), problem, str(tmp_path / "good.ipc")).returncode == 0
    # The same actions, with a method line that names the wrong method for its task.
    lines = good.splitlines()
    i = next(i for i, line in enumerate(lines) if " -> via " in line)
    lines[i] = lines[i].replace(" -> via ", " -> arrived ")
    (tmp_path / "wrong.ipc").write_text("\n".join(lines) + "\n")
    r = midca("validate", str(ring), problem, str(tmp_path / "wrong.ipc"), "--json")
    verdict = json.loads(r.stdout)
    assert r.returncode == 1 and verdict["executable"] and verdict["goal"] and verdict["decomposition"] is False
    assert verdict["reason"].startswith("not a decomposition of the initial task network")
    # A root that is not there.
    lines = good.splitlines()
    i = next(i for i, line in enumerate(lines) if line.startswith("root "))
    lines[i] = "root 999"
    (tmp_path / "root.ipc").write_text("\n".join(lines) + "\n")
    r = midca("validate", str(ring), problem, str(tmp_path / "root.ipc"), "--json")
    assert r.returncode == 1 and "no step 999" in json.loads(r.stdout)["reason"]


SAMPLE = __import__("pathlib").Path(__file__).resolve().parents[2] / "shared" / "ipc2020-sample"
FIRST = {"Barman-BDI": "pfile01", "Blocksworld-GTOHP": "p01", "Childsnack": "p01", "Depots": "p01",
         "Rover-GTOHP": "p01", "Satellite-GTOHP": "p01", "Towers": "pfile_01", "Transport": "pfile01"}


@pytest.mark.skipif(not SAMPLE.is_dir(), reason=f"the IPC 2020 sample is not at {SAMPLE}")
@pytest.mark.parametrize("domain", sorted(FIRST))
def test_an_hddl_problem_is_planned_in_its_own_names_and_the_plan_validates(domain, tmp_path):
    folder = SAMPLE / domain
    problem = folder / f"{FIRST[domain]}.hddl"
    r = midca("plan", str(folder / "domain.hddl"), str(problem), "--format", "ipc", "--max-seconds", "60")
    assert r.returncode == 0, r.stdout + r.stderr
    source = (folder / "domain.hddl").read_text().lower()
    lines = r.stdout.splitlines()
    root = next(i for i, line in enumerate(lines) if line.startswith("root"))
    names = {line.split()[1].lower() for line in lines[1:root]}           # the actions' lines
    assert names and all(f"(:action {n}" in " ".join(source.split()) for n in names), names
    (tmp_path / "plan.ipc").write_text(r.stdout)
    checked = midca("validate", str(folder / "domain.hddl"), str(problem), str(tmp_path / "plan.ipc"), "--json")
    assert checked.returncode == 0, checked.stdout + checked.stderr
    verdict = json.loads(checked.stdout)
    assert verdict["valid"] and verdict["decomposition"] and verdict["format"] == "ipc"

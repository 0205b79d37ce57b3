"""The worked example of kb/README.md works as the page says."""
from __future__ import annotations

import json
import re

from conftest import ROOT, edit, midca

README = ROOT / "kb" / "README.md"


def write_example(folder):
    """Write every code block of kb/README.md that starts with `% file: PATH` under folder."""
    written = []
    for block in re.findall(r"```prolog\n(.*?)```", README.read_text(), re.S):
        m = re.match(r"% file: (\S+)\n", block)
        if m:
            path = folder / m[1]
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(block)
            written.append(path)
    return written


def test_courier_example_checks_clean_and_plans_as_documented(tmp_path):
    assert len(write_example(tmp_path)) == 5
    check = midca("check", "courier", cwd=tmp_path)
    assert check.returncode == 0 and check.stderr.strip() == "courier: clean"
    documented = re.findall(r"^\s+\d+\s+(\S+)$", README.read_text().split("$ midca plan courier")[1], re.M)
    for planner in ("htn", "asp"):
        r = midca("plan", "courier", "courier/problems/parcel.pl", "--planner", planner, "--json", cwd=tmp_path)
        out = json.loads(r.stdout)
        assert out["valid"] and out["plan"] == documented, planner


def test_courier_typo_is_reported_as_documented(tmp_path):
    write_example(tmp_path)
    for agent_part in ("agent.pl", "explain.lp", "problems/start.pl"):   # the planning part only
        (tmp_path / "courier" / agent_part).unlink()
    domain = tmp_path / "courier" / "domain.pl"
    edit(domain, ("[at_robot(To)]).", "[at_robto(To)])."))
    r = midca("check", "courier", cwd=tmp_path)
    assert r.returncode == 1
    documented = re.search(r"^courier/domain\.pl:\d+: operator go/2: .*$", README.read_text(), re.M)[0]
    assert r.stdout.strip() == documented


def normalise(line: str) -> str:
    return " ".join(line.split("%")[0].split())


def test_the_arsonist_patterns_shown_are_the_shipped_ones():
    section = README.read_text().split("## Explanation patterns")[1]
    shown = section.split("The arsonist world's patterns, in full:")[1].split("```prolog\n")[1].split("```")[0]
    shipped = {normalise(line) for line in (ROOT / "kb" / "domains" / "arsonist" / "explain.lp").read_text().splitlines()}
    lines = [normalise(line) for line in shown.splitlines() if normalise(line)]
    rules = [line for line in shipped if line and not line.startswith("%")]
    assert sorted(lines) == sorted(rules)


def test_the_explain_session_shown_is_what_midca_prints(tmp_path):
    section = README.read_text().split("## Explanation patterns")[1]
    command, *shown = re.search(r"```\n\$ (midca explain .*?)\n(.*?)\n   \.\.\.\n```", section, re.S).groups()
    args = re.findall(r"'[^']*'|\S+", command)[2:]
    r = midca("explain", *[a.strip("'") for a in args], cwd=ROOT)
    assert r.stdout.startswith(shown[0])


def documented_session(section: str) -> list[tuple[list[str], str]]:
    """(arguments, output) of each `$ midca ...` command shown in a text block of a section."""
    sessions = []
    for block in re.findall(r"```\n(\$ midca .*?)```", section, re.S):
        for command, output in re.findall(r"^\$ midca (.*)\n((?:(?!\$ ).*\n)*)", block, re.M):
            sessions.append((re.findall(r"'[^']*'|\S+", command), output))
    return sessions


def test_the_courier_runs_as_an_agent_as_the_walk_through_says(tmp_path):
    write_example(tmp_path)
    section = README.read_text().split("### The courier as an agent")[1].split("## Experiments")[0]
    sessions = documented_session(section)
    assert [args[0] for args, _ in sessions] == ["check", "run", "run"]
    for args, shown in sessions:
        r = midca(*[a.strip("'") for a in args], cwd=tmp_path)
        assert r.returncode == 0, (args, r.stderr)
        if args[0] == "check":
            assert r.stderr == shown
        elif "--json" in args:
            assert r.stdout.startswith(shown.rstrip("\n").removesuffix("..."))
            out = json.loads(r.stdout)
            assert out["counters"] == ["deliveries", "slips"] and out["slips"] == len(out["events"])
        else:
            assert r.stdout == shown


def test_the_console_steps_the_courier(tmp_path):
    import subprocess
    from conftest import MIDCA
    write_example(tmp_path)
    r = subprocess.run([str(MIDCA), "console", "--domain", "courier", "--seed", "1"],
                       input="skip 6\ngoals\nshow\nquit\n", capture_output=True, text=True,
                       cwd=tmp_path, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "cycle 6: score 10, deliveries 1, slips 1"
    assert lines[1].startswith("selected  priority 1  at(p1,study)")
    assert lines[2].startswith("also: ") and "at(p3,study)" in lines[2]

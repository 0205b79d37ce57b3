"""The console and the trace command, driven as a person would."""
from __future__ import annotations

import json

import pytest

from midca.cycle.agent import Agent
from midca.ui.console import Console

from conftest import midca


@pytest.fixture
def console():
    return Console(Agent.for_domain("arsonist", "gda", settings={"fire_probability": 0}))


def test_enter_runs_one_phase_at_a_time(console):
    assert console.handle("") == "cycle 1 simulate: " + json.dumps({"events": []})
    assert console.handle("") == "cycle 1 perceive: " + json.dumps({"atoms": 18})
    third = console.handle("")
    assert third.startswith("cycle 1 interpret:") and "scheduled goal 1" in third


def test_skip_show_goals_and_memory(console):
    assert console.handle("skip 5") == "cycle 5: score 0, towers 0, fires 0"
    assert console.handle("show").splitlines()[:4] == ["[c]", "[b]", "[a]  [d]", "=========="]
    assert console.handle("memory score") == "score = 0"
    assert console.handle("skip 3") == "cycle 8: score 4, towers 1, fires 0"
    assert console.handle("goals") == "no pending goals"
    console.handle("skip")
    assert console.handle("goals").startswith("selected  priority 1  on(d,b)")


def test_change_the_world_and_ask_why(console):
    console.handle("skip 2")
    assert console.handle("change +onfire(a)") == "changed the world: +onfire(a)"
    console.handle("skip 1")
    assert console.handle("explain") == ("cycle 3: formulated not(onfire(a)) because "
                                         "explanation: catchfire(a)@3 explains onfire(a)")
    assert console.handle("change +onfier(a)").startswith("bad atom onfier(a): unknown predicate")


def test_goals_for_graphviz(console, tmp_path):
    console.handle("skip 1")
    dot = tmp_path / "goals.dot"
    assert console.handle(f"goals --dot {dot}") == f"wrote {dot}"
    assert dot.read_text().startswith("digraph goals {") and "on(c,b)" in dot.read_text()


def test_meta_switch_and_bad_commands(console):
    assert console.handle("meta off") == "meta level off"
    assert console.agent.meta is False
    assert console.handle("meta maybe") == "meta on|off"
    assert console.handle("skp 3") == "unknown command 'skp'; type help for the commands"
    assert console.handle("skip -1") == "skip N: N must be at least 1"
    assert console.handle("memory stat").startswith("unknown memory key 'stat'; known: acting, actions,")
    assert console.handle("quit") is None


def test_help_comes_from_the_commands_docstrings(console):
    listing = console.handle("help").splitlines()
    assert listing[0] == "commands (Enter alone runs the next phase):"
    named = [line.split()[0] for line in listing[1:]]
    assert named == ["skip", "show", "memory", "trace", "goals", "change", "meta", "explain", "help", "quit"]
    assert console.handle("help skip") == "skip [N]: run N whole cycles (default 1)."
    assert console.handle("help skp") == "unknown command 'skp'; type help for the commands"
    assert console.handle("exit") is None and console.handle("q") is None


def test_console_through_the_command(tmp_path):
    r = midca("console", "--set", "fire_probability=0", cwd=tmp_path, timeout=60)
    assert r.returncode == 0          # standard input is empty: the console ends at once


def test_trace_command_summarises_and_filters(tmp_path):
    assert midca("run", "--cycles", "12", "--trace", "t.jsonl", cwd=tmp_path).returncode == 0
    summary = midca("trace", "t.jsonl", cwd=tmp_path)
    assert summary.returncode == 0
    assert summary.stdout.splitlines()[0].startswith("t.jsonl: ") and "cycles 1-12" in summary.stdout
    assert " object  plan " in summary.stdout.replace("plan       ", "plan ")
    plans = midca("trace", "t.jsonl", "--phase", "plan", "--cycle", "1", cwd=tmp_path)
    assert plans.stdout.count("\n") == 1 and '"plan": ["unstack(d,b)"' in plans.stdout
    none = midca("trace", "t.jsonl", "--cycle", "99", cwd=tmp_path)
    assert none.returncode == 1 and none.stdout == ""
    first = (tmp_path / "t.jsonl").read_text().splitlines()[0]
    bad = tmp_path / "bad.jsonl"
    bad.write_text(f"{first}\nnot json\n")
    r = midca("trace", str(bad), cwd=tmp_path)
    assert r.returncode == 2 and "bad.jsonl:2: not a trace record" in r.stderr
    bad.write_text("{}\n")                          # JSON, but no record
    r = midca("trace", str(bad), cwd=tmp_path)
    assert r.returncode == 2 and "bad.jsonl:1: not a trace record" in r.stderr

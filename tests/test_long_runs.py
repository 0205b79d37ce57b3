"""Long runs: what the agent keeps stays bounded, the trace can be rotated and read back
whole, and `midca run` refuses every number out of range.  Behaviour only: no test here
measures time or memory (benchmarks/soak.py does)."""
from __future__ import annotations

import json
from collections import deque

import pytest

from midca.cli import main
from midca.cycle.agent import Agent
from midca.cycle.goals import GoalGraph
from midca.cycle.trace import Trace, TraceFile
from midca.errors import UsageError

from conftest import midca


# -- the goal graph keeps the live goals only ---------------------------------------------------

def test_achieved_and_dropped_goals_leave_the_graph_and_are_counted():
    graph = GoalGraph(log_kept=10)
    for n in range(500):
        graph.formulate((f"g{n}",), n % 3, "exogenous", "test", n)
        graph.select(n)
        (graph.achieve if n % 2 else graph.drop)((f"g{n}",), n, "test")
    assert graph.entries == [] and len(graph.log) == 10
    assert (graph.counts["formulate"], graph.counts["achieve"], graph.counts["drop"]) == (500, 250, 250)
    assert graph.left_out == sum(graph.counts.values()) - 10
    assert [g["goal"] for g in graph.log][-1] == ["g499"]


def test_the_live_goals_keep_their_order_by_priority_then_age():
    graph = GoalGraph()
    for n, priority in enumerate((1, 3, 3, 2)):
        graph.formulate((f"g{n}",), priority, "exogenous", "test", 0)
    graph.achieve(("g1",), 1, "test")
    assert not graph.formulate(("g2",), 9, "exogenous", "again", 1)       # pending already
    graph.formulate(("g1",), 3, "exogenous", "again", 2)                  # achieved: new again
    assert [e.goal for e in graph.pending()] == [("g2",), ("g1",), ("g3",), ("g0",)]
    assert graph.select(3).goal == ("g2",)


def _summary(agent, cycles):
    try:
        return agent.run(cycles)
    finally:
        agent.close()


def test_a_long_run_keeps_what_grows_bounded_and_counts_it_all(monkeypatch):
    """With tiny bounds on what memory keeps, a run's graph stays small and its summary's
    counts are those of the run that keeps everything of a short run."""
    full = _summary(Agent.for_domain("gridworld", seed=1), 50)
    monkeypatch.setattr("midca.cycle.object.act.RECENT", 5)
    agent = Agent.for_domain("gridworld", seed=1)
    agent.memory.set("goals", GoalGraph(log_kept=4))
    agent.world.events = deque(maxlen=3)
    live = []
    agent.run(50, progress=lambda _: live.append(len(agent.memory.get("goals").entries)))
    bounded = _summary(agent, 0)
    assert max(live) <= 2 and len(agent.memory.get("actions")) == 5
    assert len(bounded["goals"]) <= 4 and len(bounded["events"]) == 3
    for key in ("score", "visits", "gusts", "sinkings", "actions", "cycles"):
        assert bounded[key] == full[key], key
    assert bounded["goals"] == full["goals"][-len(bounded["goals"]):]
    assert bounded["events"] == full["events"][-3:]
    assert bounded["left_out"] == {"goals": len(full["goals"]) - len(bounded["goals"]),
                                   "events": len(full["events"]) - 3}
    assert full["left_out"] == {"goals": 0, "events": 0}


# -- the trace rotated, and read back in order -------------------------------------------------

def test_a_rotated_trace_stays_within_its_bound_and_reads_back_whole(tmp_path):
    whole = midca("run", "--cycles", "30", "--trace", "whole.jsonl", cwd=tmp_path)
    r = midca("run", "--cycles", "30", "--trace", "t.jsonl", "--trace-max-mb", "0.01",
              "--trace-keep", "2", cwd=tmp_path)
    assert whole.returncode == 0 and r.returncode == 0, r.stderr
    assert r.stdout == whole.stdout
    files = [tmp_path / name for name in ("t.jsonl.2", "t.jsonl.1", "t.jsonl")]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.jsonl", "t.jsonl.1", "t.jsonl.2", "whole.jsonl"]
    assert all(0 < p.stat().st_size <= 10_000 for p in files)
    kept = "".join(p.read_text() for p in files)          # the oldest files went, the rest in order
    text = (tmp_path / "whole.jsonl").read_text()
    assert text.endswith(kept) and len(kept) < len(text)
    trace = Trace.read(tmp_path / "t.jsonl")
    assert trace.files == files
    indices = [rec.index for rec in trace.records]
    assert indices == list(range(indices[0], indices[0] + len(indices))) and indices[0] > 0
    shown = midca("trace", "t.jsonl", cwd=tmp_path)
    assert shown.returncode == 0
    assert shown.stdout.splitlines()[0] == (f"t.jsonl: {len(indices)} records in 3 files "
                                            f"(t.jsonl.2, t.jsonl.1, t.jsonl), "
                                            f"cycles {trace.records[0].cycle}-30")
    assert "t.jsonl.1 to t.jsonl.2" in r.stderr and "the oldest" in r.stderr


def test_rotation_overwrites_nothing_without_force(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    notes = tmp_path / "t.jsonl.2"
    notes.write_text("a user's notes\n")
    assert main(["run", "--cycles", "2", "--trace", "t.jsonl", "--trace-max-mb", "1"]) == 2
    assert capsys.readouterr().err == "midca run: t.jsonl.2 exists; not overwriting it (use --force)\n"
    assert notes.read_text() == "a user's notes\n" and not (tmp_path / "t.jsonl").exists()
    r = midca("run", "--cycles", "2", "--trace", "t.jsonl", cwd=tmp_path)       # no rotation: not ours
    assert r.returncode == 0 and notes.read_text() == "a user's notes\n"
    assert main(["run", "--cycles", "2", "--trace", "t.jsonl"]) == 2
    assert capsys.readouterr().err == "midca run: t.jsonl exists; not overwriting it (use --force)\n"


def test_with_force_the_older_files_of_a_rotated_trace_go_first(tmp_path):
    for name in ("t.jsonl", "t.jsonl.1", "t.jsonl.3"):
        (tmp_path / name).write_text("old\n")
    out = TraceFile(tmp_path / "t.jsonl", max_mb=0.0001, keep=2, force=True)
    assert not (tmp_path / "t.jsonl.1").exists() and (tmp_path / "t.jsonl.3").exists()   # not ours
    for n in range(5):
        out.write(json.dumps({"index": n, "cycle": 1, "level": "object", "phase": "p",
                              "inputs": {}, "outputs": {"pad": "x" * 60}}) + "\n")
    out.close()
    assert out.rotations == 4 and out.files() == [tmp_path / n for n in ("t.jsonl.2", "t.jsonl.1", "t.jsonl")]
    assert [rec.index for rec in Trace.read(tmp_path / "t.jsonl").records] == [2, 3, 4]


def test_the_trace_reader_takes_no_file_that_does_not_continue_the_next(tmp_path):
    """A FILE.1 that is not the part just before FILE (another run's, or not a trace) is not read."""
    assert midca("run", "--cycles", "3", "--trace", "t.jsonl", cwd=tmp_path).returncode == 0
    first = (tmp_path / "t.jsonl").read_text().splitlines()[0]
    (tmp_path / "t.jsonl.1").write_text(first + "\n")        # an older run's record 0
    (tmp_path / "t.jsonl.2").write_text("not a trace\n")
    trace = Trace.read(tmp_path / "t.jsonl")
    assert trace.files == [tmp_path / "t.jsonl"] and trace.records[0].index == 0


def test_keep_zero_keeps_one_file_within_the_bound(tmp_path):
    out = TraceFile(tmp_path / "t.jsonl", max_mb=0.0002, keep=0)
    for n in range(6):
        out.write(json.dumps({"n": n, "pad": "y" * 50}) + "\n")
    out.close()
    assert [p.name for p in tmp_path.iterdir()] == ["t.jsonl"]
    assert (tmp_path / "t.jsonl").stat().st_size <= 200 and '"n": 5' in (tmp_path / "t.jsonl").read_text()


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_a_trace_onto_a_folder_is_one_line_of_error(tmp_path, capsys, force):
    assert main(["run", "--trace", str(tmp_path), *force]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a folder" in err and "Traceback" not in err


def test_a_trace_in_a_folder_that_is_not_there_is_an_error(tmp_path):
    with pytest.raises(UsageError, match="no folder"):
        TraceFile(tmp_path / "nowhere" / "t.jsonl")


# -- numbers out of range ---------------------------------------------------------------------

BAD = [["--cycles", "0"], ["--cycles", "-1"], ["--seed", "-1"],
       ["--act-wait", "nan"], ["--act-wait", "1"], ["--act-wait", "inf", "--robot", "sim"],
       ["--act-wait", "0", "--robot", "sim"],
       ["--max-seconds", "-1"], ["--max-seconds", "0"], ["--max-seconds", "nan"], ["--max-seconds", "inf"],
       ["--max-nodes", "0"], ["--max-stack", "0"], ["--max-stack", "nan"], ["--max-horizon", "-1"],
       ["--trace-max-mb", "1"], ["--trace", "x", "--trace-max-mb", "0"],
       ["--trace", "x", "--trace-max-mb", "nan"], ["--trace", "x", "--trace-max-mb", "inf"],
       ["--trace", "x", "--trace-max-mb", "-3"], ["--trace", "x", "--trace-keep", "2"],
       ["--trace", "x", "--trace-max-mb", "1", "--trace-keep", "-1"],
       ["--pose-noise", "nan"], ["--drop-prob", "0.5"], ["--pace", "2", "--robot", "ros"],
       ["--drop-prob", "nan", "--robot", "sim"], ["--pace", "inf", "--robot", "sim"]]


@pytest.mark.parametrize("options", BAD, ids=" ".join)
def test_every_number_out_of_range_is_a_usage_error(tmp_path, capsys, monkeypatch, options):
    monkeypatch.chdir(tmp_path)
    assert main(["run", *options]) == 2
    err = capsys.readouterr().err
    assert err.startswith("midca run: --") and err.count("\n") == 1
    assert not (tmp_path / "x").exists()                     # refused before anything was written


def test_the_planner_limits_reach_the_plan_phase():
    from midca.cli import build_parser
    from midca.cli.run import PLAN_SECONDS, planner_limits
    parse = build_parser().parse_args
    assert planner_limits(parse(["run"])) is None             # the phase's own, as before
    limits = planner_limits(parse(["run", "--max-nodes", "7", "--max-stack", "0.5"]))
    assert (limits.max_seconds, limits.max_nodes, limits.max_stack_gb) == (PLAN_SECONDS, 7, 0.5)
    assert planner_limits(parse(["run", "--max-seconds", "2"])).max_seconds == 2

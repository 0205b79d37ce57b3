"""The run viewer (`midca view`) and an experiment's report page, opened in a real headless
Chromium (Debian's `chromium`, which `scripts/setup.sh --tests` installs).

The pages' screenshots are kept in tests/artefacts/ (git-ignored): view-arsonist.png,
view-gridworld.png and report.png, each test's path printed (pytest -s shows it)."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from collections import Counter
from html import unescape
from pathlib import Path

import pytest

from conftest import ROOT, midca

ARTEFACTS = ROOT / "tests" / "artefacts"
CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH: scripts/setup.sh --tests installs Debian's package")


def chromium(page: Path, profile: Path, fragment: str = "", screenshot: Path | None = None) -> str:
    """The DOM of `page` (with `#fragment`) after its scripts ran; with `screenshot`, also a
    1400x1000 PNG of it there."""
    url = page.resolve().as_uri() + (f"#{fragment}" if fragment else "")
    base = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
            f"--user-data-dir={profile}", "--run-all-compositor-stages-before-draw"]
    if screenshot is not None:
        ARTEFACTS.mkdir(exist_ok=True)
        subprocess.run([*base, f"--screenshot={screenshot}", "--window-size=1400,1000", url],
                       capture_output=True, timeout=120, check=True)
        print(f"screenshot: {screenshot}")
    r = subprocess.run([*base, "--dump-dom", url], capture_output=True, text=True, timeout=120, check=True)
    assert 'data-ready="yes"' in r.stdout, "the page's script did not run to its end"
    return r.stdout


def records(trace: Path) -> list[dict]:
    return [json.loads(line) for line in trace.read_text().splitlines()]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Traces of 20 cycles of the arsonist's run and of the gridworld's, and their pages."""
    folder = tmp_path_factory.mktemp("view")
    made = {}
    for name, extra in (("arsonist", []), ("gridworld", ["--domain", "gridworld"])):
        trace, page = folder / f"{name}.jsonl", folder / f"{name}.html"
        r = midca("run", *extra, "--cycles", "20", "--seed", "0", "--trace", str(trace))
        assert r.returncode == 0, r.stderr
        r = midca("view", str(trace), "-o", str(page))
        assert r.returncode == 0, r.stderr
        assert f"states rebuilt in {name}" in r.stdout
        made[name] = (trace, page)
    return made


# --- without a browser ------------------------------------------------------------------

def test_the_page_is_one_file_that_reaches_nothing_outside(runs):
    text = runs["arsonist"][1].read_text()
    assert not re.search(r"""(src|href)=["']?(https?:|//)""", text)
    assert "<link" not in text and "@import" not in text and "fetch(" not in text
    assert '<script type="application/json" id="run-data">' in text


def test_data_cannot_end_its_script():
    from midca.ui.view import embedded
    text = embedded({"atom": "</script><script>alert(1)</script>", "x": "<!-- & \u2028"})
    assert "<" not in text and ">" not in text and "&" not in text and "\u2028" not in text
    assert json.loads(text) == {"atom": "</script><script>alert(1)</script>", "x": "<!-- & \u2028"}


def test_the_page_says_which_cycles_it_holds(runs, tmp_path):
    trace = runs["arsonist"][0]
    r = midca("view", str(trace), "-o", str(tmp_path / "p.html"), "--first-cycle", "5", "--max-cycles", "3")
    assert r.returncode == 0, r.stderr
    data = json.loads(re.search(r'id="run-data">(.*?)</script>', (tmp_path / "p.html").read_text()).group(1))
    assert data["window"] == {"first": 5, "last": 7, "clipped": True}
    assert {rec["cycle"] for rec in data["records"]} == {5, 6, 7}
    assert "cycles 5-7 (clipped)" in r.stdout


@pytest.mark.parametrize("case", ["missing", "folder", "not a trace", "binary", "empty", "exists",
                                  "onto the trace", "no folder", "bad domain", "max cycles"])
def test_bad_input_is_one_line_and_overwrites_nothing(runs, tmp_path, case):
    trace = runs["arsonist"][0]
    out = tmp_path / "out.html"
    args = [str(trace), "-o", str(out)]
    if case == "missing":
        args[0] = str(tmp_path / "none.jsonl")
    elif case == "folder":
        args[0] = str(tmp_path)
    elif case == "not a trace":
        (tmp_path / "x.jsonl").write_text("hello\n")
        args[0] = str(tmp_path / "x.jsonl")
    elif case == "binary":
        (tmp_path / "x.jsonl").write_bytes(b"\xff\xfe\x00\x81")
        args[0] = str(tmp_path / "x.jsonl")
    elif case == "empty":
        (tmp_path / "x.jsonl").write_text("")
        args[0] = str(tmp_path / "x.jsonl")
    elif case == "exists":
        out.write_text("mine")
    elif case == "onto the trace":
        args[2] = str(trace)
        args.append("--force")
    elif case == "no folder":
        args[2] = str(tmp_path / "nowhere" / "out.html")
    elif case == "bad domain":
        args += ["--domain", "no-such-domain"]
    elif case == "max cycles":
        args += ["--max-cycles", "0"]
    before = trace.read_bytes()
    r = midca("view", *args)
    assert r.returncode in (1, 2), r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
    assert trace.read_bytes() == before
    if case == "exists":
        assert out.read_text() == "mine" and "--force" in r.stderr
        assert midca("view", *args, "--force").returncode == 0 and out.read_text() != "mine"
    else:
        assert not out.exists()


# --- in Chromium --------------------------------------------------------------------------

def cells(dom: str) -> list[str]:
    return re.findall(r'<rect class="(cell [^"]*)"', dom)


@needs_chromium
def test_arsonist_page_draws_timeline_goals_discrepancies_and_towers(runs, tmp_path):
    trace, page = runs["arsonist"]
    recs = records(trace)
    disc = next(r for r in recs if r["phase"] == "interpret" and r["outputs"].get("discrepancy"))
    dom = chromium(page, tmp_path / "profile", f"record={disc['index']}",
                   screenshot=ARTEFACTS / "view-arsonist.png")
    assert (ARTEFACTS / "view-arsonist.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the timeline: a cell for each cycle and phase that has records
    assert len(cells(dom)) == len({(r["cycle"], r["level"], r["phase"]) for r in recs})
    assert len(re.findall(r"<rect class=\"cell meta", dom)) == len({r["cycle"] for r in recs if r["level"] == "meta"})
    # the goals of the trace
    goals = {", ".join(f["goal"]) for r in recs if r["phase"] == "interpret" and r["level"] == "object"
             for f in r["outputs"].get("formulated") or []}
    assert goals and {unescape(g) for g in re.findall(r'data-goal="([^"]*)"', dom)} == goals
    # the discrepancy, its explanation and its derivation tree
    li = unescape(re.search(rf'<li class="discrepancy" data-record="{disc["index"]}">(.*?)</li>', dom).group(1))
    event = disc["outputs"]["explanation"]["events"][0]
    assert f"saw {', '.join(disc['outputs']['discrepancy'][1])}" in li
    assert f"explained by {event[1]}@{event[0]}" in li
    assert re.search(rf'<pre class="tree">{re.escape(disc["outputs"]["discrepancy"][1][0])}\s+'
                     rf'by the event {re.escape(event[1])}', li)
    # the record opened from the address, its JSON in the panel
    panel = unescape(re.search(r'<pre id="record-json">(.*?)</pre>', dom, re.S).group(1))
    assert json.loads(panel) == disc
    assert f"record #{disc['index']}: cycle {disc['cycle']}, object interpret" in dom
    # the world's events
    happened = [e for r in recs if r["phase"] == "simulate" for e in r["outputs"]["events"]]
    assert len(re.findall(r'<tr class="event">', dom)) == len(happened)


@needs_chromium
def test_the_towers_drawn_for_a_cycle_are_its_blocks(runs, tmp_path):
    trace, page = runs["arsonist"]
    first_action = next(r for r in records(trace) if r["phase"] == "act")["outputs"]["action"]
    assert first_action == "unstack(d,b)"          # seed 0: the hand holds d in cycle 2
    dom = chromium(page, tmp_path / "profile", "cycle=2")
    assert sorted(re.findall(r'<rect class="block"[^>]*data-name="([^"]*)"', dom)) == ["a", "b", "c"]
    assert "holding(d)" in re.search(r'<p id="state-rest">(.*?)</p>', dom).group(1)
    dom = chromium(page, tmp_path / "profile", "cycle=1")
    assert sorted(re.findall(r'<rect class="block"[^>]*data-name="([^"]*)"', dom)) == ["a", "b", "c", "d"]


@needs_chromium
def test_gridworld_page_draws_the_grid(runs, tmp_path):
    trace, page = runs["gridworld"]
    dom = chromium(page, tmp_path / "profile", "cycle=5", screenshot=ARTEFACTS / "view-gridworld.png")
    chars = Counter(re.findall(r'<rect class="pic-cell"[^>]*data-char="([^"]*)"', dom))
    assert sum(chars.values()) == 36 and chars["W"] + chars["T"] == 1 and chars["~"] >= 1
    assert len(cells(dom)) == len({(r["cycle"], r["level"], r["phase"]) for r in records(trace)})


@needs_chromium
def test_meta_actions_are_listed(tmp_path):
    trace, page = tmp_path / "b.jsonl", tmp_path / "b.html"
    assert midca("run", "--domain", "broken-planner", "--cycles", "3", "--trace", str(trace)).returncode == 0
    assert midca("view", str(trace), "-o", str(page)).returncode == 0
    dom = unescape(chromium(page, tmp_path / "profile"))
    assert re.search(r'<li class="anomaly"><b>cycle 1 anomaly: </b>not\(plan_found\) — explained by flawed_behavior\(htn\)', dom)
    assert re.search(r'<li class="meta-action"><b>cycle 1 meta action: </b>replace\(htn,asp\)', dom)
    assert "flag-action" in dom and "flag-anomaly" in dom


@needs_chromium
def test_the_experiment_report(tmp_path):
    from midca import experiment
    from midca.report import write_report
    exp = experiment.Experiment.load("gridworld", "wind")
    csv_path, png_path, html = tmp_path / "runs.csv", tmp_path / exp.figure, tmp_path / "report.html"
    rows = experiment.run_grid(exp, 1, 3, True, csv_path, engine="pool", jobs=2)
    experiment.plot(experiment.table(rows, exp), png_path, exp, 3)
    write_report(rows, exp, csv_path, png_path, html)
    with pytest.raises(Exception, match="exists"):
        write_report(rows, exp, csv_path, png_path, html)
    dom = chromium(html, tmp_path / "profile", screenshot=ARTEFACTS / "report.png")
    summary = re.search(r'<table id="summary">(.*?)</table>', dom, re.S).group(1)
    assert len(re.findall(r"<tr>", summary)) == len(exp.values) + 1
    assert len(re.findall(r'<td class="n cell"', summary)) == len(exp.values) * len(exp.strategies)
    assert all(f">{s}</th>" in summary for s in exp.strategies)
    runs_table = re.search(r'<table id="runs">(.*?)</table>', dom, re.S).group(1)
    assert len(re.findall(r"<tr>", runs_table)) == len(rows) + 1
    assert re.search(r'<img id="figure" alt="[^"]*" src="data:image/png;base64,iVBOR', dom)

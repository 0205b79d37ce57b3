"""`midca experiment` on Dask: real clusters on loopback, real runs, workers killed.

Every cluster here is on 127.0.0.1 with ports Dask picks, so that these tests run beside
other test files (pytest-xdist) and beside a user's own cluster.  Nothing here depends on
how fast the machine is: a test waits for an event (a row in the CSV), not for a time.
"""
from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from conftest import MIDCA, ROOT, midca

DASK = Path(sys.executable).with_name("dask")
FIGURE4 = ROOT / "docs" / "figure4-runs.csv"


def runs(path: Path) -> list[tuple]:
    """A CSV's runs, sorted, without the `seconds` column (the one thing that varies)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    return sorted(tuple(v for k, v in r.items() if k != "seconds") for r in rows)


def figure4(seeds: int) -> list[tuple]:
    """docs/figure4-runs.csv's runs of the first `seeds` seeds."""
    return [r for r in runs(FIGURE4) if int(r[2]) < seeds]


def rows_in(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


def wait_for(condition, what: str, seconds: float = 120):
    """Poll until `condition()`; a bound only against a hang, not a measure of speed."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if got := condition():
            return got
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def descendants(pid: int) -> list[psutil.Process]:
    return psutil.Process(pid).children(recursive=True)


def alive(procs: list[psutil.Process]) -> list[psutil.Process]:
    return [p for p in procs if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]


def ended(proc: subprocess.Popen, seconds: float = 120) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=seconds)
    return proc.returncode, out, err


@pytest.fixture
def cluster(tmp_path):
    """A Dask cluster started as the README tells a user to: `dask scheduler` and two
    `dask worker` processes (one thread each), on loopback.  Yields (address, workers)."""
    info = tmp_path / "scheduler.json"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                 cwd=tmp_path)
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(info)], **quiet)]
    try:
        address = wait_for(lambda: info.exists() and json.loads(info.read_text() or "{}").get("address"),
                           "the scheduler's address")
        workers = [subprocess.Popen([str(DASK), "worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                                     "--no-dashboard"], **quiet) for _ in range(2)]
        procs += workers
        yield address, workers
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=30)


def test_figure_4_on_a_cluster_of_two_workers_one_killed_mid_sweep(cluster, tmp_path):
    address, workers = cluster
    out = tmp_path / "out"
    sweep = subprocess.Popen([str(MIDCA), "experiment", "arsonist", "fire", "--seeds", "1",
                              "--scheduler", address, "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        wait_for(lambda: rows_in(out / "runs.csv") >= 1 or sweep.poll() is not None, "a first run")
        assert sweep.poll() is None and rows_in(out / "runs.csv") < 30
        os.killpg(workers[0].pid, signal.SIGKILL)       # the worker and its nanny: gone for good
        code, stdout, stderr = ended(sweep)
    finally:
        if sweep.poll() is None:
            sweep.kill()
    assert code == 0, stderr
    assert "Traceback" not in stderr
    assert "30 runs in" in stdout and f"on the Dask cluster at {address}" in stdout
    assert runs(out / "runs.csv") == figure4(1)       # the run the dead worker held was run again


def test_an_interrupted_experiment_resumes_with_the_runs_it_lacks(tmp_path):
    grid = ["experiment", "gridworld", "wind", "--seeds", "1", "--cycles", "20"]
    sweep = subprocess.Popen([str(MIDCA), *grid, "--jobs", "2", "--out", "out"], cwd=tmp_path,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
    csv_path = tmp_path / "out" / "runs.csv"
    try:
        wait_for(lambda: rows_in(csv_path) >= 3 or sweep.poll() is not None, "three runs")
        assert sweep.poll() is None and rows_in(csv_path) < 18
        workers = descendants(sweep.pid)
        assert len([p for p in workers if "python" in p.name()]) >= 2     # the local cluster's workers
        os.killpg(sweep.pid, signal.SIGINT)             # Ctrl-C, as a terminal sends it: to them all
        code, _, stderr = ended(sweep, 30)
    finally:
        if sweep.poll() is None:
            os.killpg(sweep.pid, signal.SIGKILL)
    # (the progress bar may redraw after the line, while the process ends)
    assert code == 130 and "midca: interrupted" in stderr.splitlines(), (code, stderr[-500:])
    assert "Traceback" not in stderr
    wait_for(lambda: not alive(workers), "the workers to end", 10)        # no orphans
    before = csv_path.read_text().splitlines()
    assert 3 <= len(before) - 1 < 18

    again = midca(*grid, "--out", "out", cwd=tmp_path)
    assert again.returncode == 2 and "exists; not overwriting it" in again.stderr
    resumed = midca(*grid, "--jobs", "2", "--out", "out", "--resume", cwd=tmp_path, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    after = csv_path.read_text().splitlines()
    assert after[0] == before[0] and len(after) == 1 + 18
    assert set(before) <= set(after)                    # the runs already done were kept, not re-run
    clean = midca(*grid, "--jobs", "1", "--out", "clean", cwd=tmp_path, timeout=300)
    assert clean.returncode == 0, clean.stderr
    assert runs(csv_path) == runs(tmp_path / "clean" / "runs.csv")
    assert (tmp_path / "out" / "runs.csv").read_text().splitlines()[1:] == sorted(
        after[1:], key=lambda line: (line.split(",")[0], float(line.split(",")[1]), int(line.split(",")[2])))


def test_one_worker_two_workers_and_the_process_pool_run_the_same_runs(tmp_path):
    grid = ["experiment", "arsonist", "fire", "--seeds", "1"]
    one = midca(*grid, "--jobs", "1", "--out", "one", cwd=tmp_path, timeout=300)
    pool = midca(*grid, "--engine", "pool", "--jobs", "2", "--out", "pool", cwd=tmp_path, timeout=300)
    for r in (one, pool):
        assert r.returncode == 0, r.stderr
    assert "30 runs in" in one.stdout and "on 1 local Dask workers" in one.stdout
    assert "on 2 processes" in pool.stdout
    assert runs(tmp_path / "one" / "runs.csv") == runs(tmp_path / "pool" / "runs.csv") == figure4(1)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_scheduler_that_is_not_there_is_one_line_in_bounded_time(tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"          # nothing listens there
    started = time.monotonic()
    r = subprocess.run([str(MIDCA), "experiment", "gridworld", "wind", "--out", "out"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120,
                       env={**os.environ, "DASK_SCHEDULER_ADDRESS": address})
    assert time.monotonic() - started < 60
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith(f"midca experiment: cannot reach a Dask scheduler at {address} within 10 s")
    for bad, message in ((["--scheduler", "nonsense://here"], "cannot reach a Dask scheduler at nonsense://here"),
                         (["--scheduler", address, "--jobs", "2"], "--jobs is the size of a local cluster"),
                         (["--scheduler", address, "--engine", "pool"], "--scheduler is for --engine dask")):
        r = midca("experiment", "gridworld", "wind", "--out", "bad", *bad, cwd=tmp_path)
        assert r.returncode in (1, 2) and "Traceback" not in r.stderr, r.stderr
        assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr

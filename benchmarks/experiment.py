"""The Figure 4 sweep on Dask (1 and 2 local workers) and on the plain process pool, side by side.

The 300 runs of `midca experiment arsonist fire` (10 seeds, 75 cycles) go through the
engines of midca.experiment in this process, as the command would send them; each
result's arrival is timed.  For each engine and number of workers it prints:

- the wall time of the sweep, from starting the workers to closing them;
- the overhead a run: the workers' time not spent in runs, (wall × workers − the runs'
  own `seconds`) / runs, which includes starting the workers and loading the domain;
- the steady overhead a run, without those fixed costs: from the first result of each
  worker to the last result, (span × workers − the later runs' seconds) / later runs;
  on one worker also the median gap between two results minus the later run's seconds,
  and Dask's own overhead a run: that gap on Dask minus the same gap on the pool (the
  part of a run outside its `seconds` that any engine has).

Each configuration is run --rounds times, alternating, and the medians printed, with the
ratio of each wall time to the pool's on as many processes.  It also checks that every
configuration gives the same runs (sorted, without `seconds`), and that they are
docs/figure4-runs.csv's.

    .venv/bin/python benchmarks/experiment.py
    .venv/bin/python benchmarks/experiment.py --rounds 3 --json
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIGURE4 = ROOT / "docs" / "figure4-runs.csv"
CONFIGS = (("dask", 1), ("dask", 2), ("pool", 1), ("pool", 2))


def sweep(engine: str, jobs: int, grid: list[tuple]) -> dict:
    from midca import experiment
    started = time.perf_counter()
    rows = (experiment._dask_runs(grid, jobs, None, experiment.CONNECT_SECONDS) if engine == "dask"
            else experiment._pool_runs(grid, jobs))
    arrivals = []
    with contextlib.closing(rows):
        for row in rows:
            arrivals.append((time.perf_counter() - started, row))
    wall = time.perf_counter() - started
    n = len(arrivals)
    seconds = [row["seconds"] for _, row in arrivals]
    later = arrivals[jobs:]
    span = arrivals[-1][0] - arrivals[jobs - 1][0]
    result = {"wall_s": wall, "runs_s": sum(seconds),
              "overhead_ms": (wall * jobs - sum(seconds)) / n * 1000,
              "steady_overhead_ms": (span * jobs - sum(r["seconds"] for _, r in later)) / len(later) * 1000,
              "runs": sorted(tuple(v for k, v in row.items() if k != "seconds") for _, row in arrivals)}
    if jobs == 1:
        gaps = [(t - t0) - row["seconds"] for (t0, _), (t, row) in zip(arrivals, arrivals[1:])]
        result["median_gap_ms"] = statistics.median(gaps) * 1000
    return result


def figure4() -> list[tuple]:
    from midca.experiment import _typed
    with FIGURE4.open(newline="") as f:
        return sorted(tuple(_typed(v) for k, v in r.items() if k != "seconds") for r in csv.DictReader(f))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=1, help="alternating rounds of every configuration (default 1)")
    p.add_argument("--seeds", type=int, default=10, help="seeds a cell (default 10, the whole Figure 4)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    from midca import experiment
    exp = experiment.Experiment.load("arsonist", "fire")
    grid = exp.jobs(args.seeds, exp.cycles, True)
    got: dict = {c: [] for c in CONFIGS}
    for _ in range(args.rounds):
        for engine, jobs in CONFIGS:
            got[(engine, jobs)].append(sweep(engine, jobs, grid))
    reference = [r for r in figure4() if r[2] < args.seeds]
    same = all(s["runs"] == reference for results in got.values() for s in results)
    med = {f"{e}-{j}": {k: statistics.median(s[k] for s in got[(e, j)])
                        for k in got[(e, j)][0] if k != "runs"} for e, j in CONFIGS}
    for (e, j) in CONFIGS:
        med[f"{e}-{j}"]["wall_ratio_to_pool"] = med[f"{e}-{j}"]["wall_s"] / med[f"pool-{j}"]["wall_s"]
    if args.json:
        print(json.dumps({"runs": len(grid), "rounds": args.rounds, "same_runs_as_docs": same,
                          "dask_overhead_ms": med["dask-1"]["median_gap_ms"] - med["pool-1"]["median_gap_ms"],
                          "configs": med}, indent=2))
        return 0 if same else 1
    print(f"Figure 4 sweep: {len(grid)} runs of 75 cycles; medians of {args.rounds} alternating round(s)")
    print(f"  {'engine':<8}{'workers':>8}{'wall s':>9}{'runs s':>9}{'× pool':>8}"
          f"{'ms/run':>9}{'steady':>9}{'gap':>8}")
    for (e, j) in CONFIGS:
        m = med[f"{e}-{j}"]
        gap = f"{m['median_gap_ms']:8.2f}" if "median_gap_ms" in m else f"{'':8}"
        print(f"  {e:<8}{j:>8}{m['wall_s']:9.2f}{m['runs_s']:9.2f}{m['wall_ratio_to_pool']:8.2f}"
              f"{m['overhead_ms']:9.2f}{m['steady_overhead_ms']:9.2f}{gap}")
    print("  ms/run: (wall × workers − runs s) / runs; steady: the same after each worker's first "
          "result; gap: median time between two results minus the later run's seconds")
    print(f"  Dask's own overhead a run, on one worker (its gap minus the pool's): "
          f"{med['dask-1']['median_gap_ms'] - med['pool-1']['median_gap_ms']:.2f} ms (target: under 5)")
    print(f"  the same runs on every engine and as {FIGURE4.relative_to(ROOT)}: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

"""`midca experiment fire`: the paper's Figure 4, score against fire probability per strategy.

Every (probability, strategy, seed) is one run of the agent in its own
process of a pool; the runs are written to a CSV as they finish, then the
means and standard deviations are printed and plotted.
"""
from __future__ import annotations

import csv
import multiprocessing
import statistics
import time
from pathlib import Path

from midca.phases import STRATEGIES

PROBABILITIES = [round(0.1 * i, 1) for i in range(10)]
FIELDS = ["strategy", "fire_prob", "seed", "score", "towers", "fires", "cycles", "seconds"]


def one_run(job: tuple) -> dict:
    """Run the agent once; runs in a worker process."""
    strategy, p, seed, cycles, meta = job
    from midca.agent import Agent
    started = time.perf_counter()
    s = Agent.for_scenario("arsonist", strategy=strategy, fire_prob=p, seed=seed, meta=meta).run(cycles)
    return {"strategy": strategy, "fire_prob": p, "seed": seed, "score": s["score"],
            "towers": s["towers"], "fires": s["fires"], "cycles": s["cycles"],
            "seconds": round(time.perf_counter() - started, 4)}


def run_grid(seeds: int, jobs: int, cycles: int, meta: bool, progress=None,
             probabilities=PROBABILITIES, strategies=STRATEGIES) -> list[dict]:
    grid = [(s, p, seed, cycles, meta) for p in probabilities for s in strategies for seed in range(seeds)]
    results = []
    ctx = multiprocessing.get_context("spawn")        # each worker starts its own SWI-Prolog
    with ctx.Pool(max(1, jobs)) as pool:
        for row in pool.imap_unordered(one_run, grid):
            results.append(row)
            if progress:
                progress(len(results), len(grid))
    return sorted(results, key=lambda r: (r["strategy"], r["fire_prob"], r["seed"]))


def table(results: list[dict]) -> dict:
    """(strategy, probability) -> (mean, sd, n)."""
    cells: dict = {}
    for r in results:
        cells.setdefault((r["strategy"], r["fire_prob"]), []).append(r["score"])
    return {k: (statistics.mean(v), statistics.stdev(v) if len(v) > 1 else 0.0, len(v))
            for k, v in cells.items()}


def write_csv(results: list[dict], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(results)


def plot(cells: dict, path: Path, cycles: int) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    styles = {"exogenous": ("o", "tab:red"), "statistical": ("s", "tab:blue"), "gda": ("^", "tab:green")}
    for strategy in STRATEGIES:
        ps = sorted(p for s, p in cells if s == strategy)
        if not ps:
            continue
        means = [cells[(strategy, p)][0] for p in ps]
        sds = [cells[(strategy, p)][1] for p in ps]
        marker, colour = styles.get(strategy, ("o", None))
        ax.errorbar(ps, means, yerr=sds, marker=marker, color=colour, capsize=3, label=strategy)
    ax.set_xlabel("probability that a block catches fire, each cycle")
    ax.set_ylabel(f"score in {cycles} cycles")
    ax.set_title("Performance as a function of fire probability (MIDCA 1.3, Figure 4)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


"""`midca experiment DOMAIN NAME`: an experiment a domain declares, run over its grid.

An experiment is a data file of the domain, experiments/NAME.pl (kb/README.md,
"Experiments"): a parameter and the values it takes, the strategies, the
seeds, the cycles of a run, the metric (the score or one of the domain's
tallies), labels for the figure.  Every (value, strategy, seed) is one run
of the agent in its own process of a pool; the runs are written to a CSV,
then the mean and standard deviation of each cell are tabled and plotted.
"""
from __future__ import annotations

import csv
import multiprocessing
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

from midca import interrupt
from midca.errors import KbError, UnknownName
from midca.logic import prolog
from midca.logic.domain import _findings, resolve_domain


@dataclass(frozen=True)
class Experiment:
    """What experiments/NAME.pl declares."""
    domain: Path
    name: str
    parameter: str
    values: tuple
    strategies: tuple[str, ...]
    seeds: int = 10
    cycles: int = 75
    metric: str = "score"
    title: str = ""
    x_label: str = ""
    y_label: str = ""
    figure: str = ""

    @classmethod
    def load(cls, domain: str | Path, name: str) -> "Experiment":
        folder = resolve_domain(domain)
        path = folder / "experiments" / f"{name}.pl"
        if not path.is_file():
            known = sorted(p.stem for p in (folder / "experiments").glob("*.pl"))
            raise UnknownName(f"unknown experiment {name!r} of {folder.name}; known: "
                              f"{', '.join(known) or 'none (the domain has no experiments/*.pl)'}")
        r = prolog.once("agent_read_experiment(F, E)", F=str(path))["E"]
        found = [f for f in _findings(r["findings"])]
        for key in ("vary", "strategies"):
            if key not in r:
                found.append(_missing(path, key))
        if found:
            raise KbError(found)
        parameter, values = r["vary"]
        return cls(folder, name, parameter, tuple(values), tuple(r["strategies"]),
                   r.get("seeds", 10), r.get("cycles", 75), r.get("metric", "score"),
                   r.get("title", f"{folder.name}: {name}"), r.get("x_label", parameter),
                   r.get("y_label", ""), r.get("figure", f"{name}.png"))

    def jobs(self, seeds: int, cycles: int, meta: bool) -> list[tuple]:
        return [(str(self.domain), s, self.parameter, v, seed, cycles, meta)
                for v in self.values for s in self.strategies for seed in range(seeds)]


def _missing(path: Path, key: str):
    from midca.errors import Finding
    return Finding(str(path), 0, f"an experiment needs {key}/{2 if key == 'vary' else 1}")


def one_run(job: tuple) -> dict:
    """Run the agent once; runs in a worker process."""
    domain, strategy, parameter, value, seed, cycles, meta = job
    from midca.cycle.agent import Agent
    started = time.perf_counter()
    with Agent.for_domain(domain, strategy=strategy, seed=seed, meta=meta,
                          settings={parameter: value}) as agent:
        s = agent.run(cycles)
    row = {"strategy": strategy, parameter: value, "seed": seed, "score": s["score"]}
    row.update({name: s[name] for name in s["counters"]})
    row.update(cycles=s["cycles"], seconds=round(time.perf_counter() - started, 4))
    return row


def run_grid(exp: Experiment, seeds: int, jobs: int, cycles: int, meta: bool,
             progress=None) -> list[dict]:
    grid = exp.jobs(seeds, cycles, meta)
    results = []
    ctx = multiprocessing.get_context("spawn")        # each worker starts its own SWI-Prolog
    with ctx.Pool(max(1, jobs), initializer=interrupt.install) as pool:   # Ctrl-C ends workers too
        for row in pool.imap_unordered(one_run, grid):
            results.append(row)
            if progress:
                progress(len(results), len(grid))
    return sorted(results, key=lambda r: (r["strategy"], r[exp.parameter], r["seed"]))


def table(results: list[dict], exp: Experiment) -> dict:
    """(strategy, value) -> (mean, sd, n) of the experiment's metric."""
    if results and exp.metric not in results[0]:
        raise UnknownName(f"unknown metric {exp.metric!r}; known: score, "
                          + ", ".join(k for k in results[0] if k not in ("strategy", "seed", "cycles",
                                                                          "seconds", exp.parameter)))
    cells: dict = {}
    for r in results:
        cells.setdefault((r["strategy"], r[exp.parameter]), []).append(r[exp.metric])
    return {k: (statistics.mean(v), statistics.stdev(v) if len(v) > 1 else 0.0, len(v))
            for k, v in cells.items()}


def write_csv(results: list[dict], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(results[0]) if results else [])
        w.writeheader()
        w.writerows(results)


def plot(cells: dict, path: Path, exp: Experiment, cycles: int) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    markers = "os^DvP*X"
    for i, strategy in enumerate(exp.strategies):
        xs = sorted(x for s, x in cells if s == strategy)
        if not xs:
            continue
        means = [cells[(strategy, x)][0] for x in xs]
        sds = [cells[(strategy, x)][1] for x in xs]
        ax.errorbar(xs, means, yerr=sds, marker=markers[i % len(markers)], capsize=3, label=strategy)
    ax.set_xlabel(exp.x_label)
    ax.set_ylabel(exp.y_label or f"{exp.metric} in {cycles} cycles")
    ax.set_title(exp.title)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)

"""`midca experiment fire`: the paper's Figure 4, as a CSV, a PNG and a table."""
from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import sys
import time
from pathlib import Path

from midca.cli import table
from midca.errors import UsageError

HELP = ("run an experiment of the paper: `fire` is Figure 4, score against "
        "fire probability (0 to 0.9) for each strategy")
EXAMPLES = ["midca experiment fire", "midca experiment fire --seeds 3 --jobs 2 --out results/"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", choices=["fire"], help="the experiment (fire)")
    p.add_argument("--seeds", type=int, default=10, help="runs per cell (default 10)")
    p.add_argument("--jobs", type=int, default=multiprocessing.cpu_count(),
                   help="worker processes (default: one per core)")
    p.add_argument("--cycles", type=int, default=75, help="cycles a run (default 75)")
    p.add_argument("--no-meta", action="store_true", help="run without the meta level")
    p.add_argument("--out", default="fire-experiment", help="folder for runs.csv and figure4.png "
                                                            "(default: fire-experiment/)")


def run(args: argparse.Namespace) -> int:
    from midca import experiment
    if args.seeds < 1 or args.jobs < 1 or args.cycles < 1:
        raise UsageError("--seeds, --jobs and --cycles must be at least 1")
    out = Path(args.out)
    csv_path, png_path = out / "runs.csv", out / "figure4.png"
    for p in (csv_path, png_path):
        if p.exists():
            raise UsageError(f"{p} exists; not overwriting it (choose another --out)")
    out.mkdir(parents=True, exist_ok=True)
    total = len(experiment.PROBABILITIES) * len(experiment.STRATEGIES) * args.seeds
    started = time.perf_counter()
    with _progress(total) as progress:
        results = experiment.run_grid(args.seeds, args.jobs, args.cycles, not args.no_meta, progress)
    seconds = time.perf_counter() - started
    cells = experiment.table(results)
    experiment.write_csv(results, csv_path)
    experiment.plot(cells, png_path, args.cycles)
    print(f"mean score ± sd over {args.seeds} seeds, {args.cycles} cycles, by fire probability")
    ps = sorted({p for _, p in cells})
    table.show(["fire probability", *experiment.STRATEGIES],
               [[f"{p:g}"] + [f"{c[0]:.1f} ± {c[1]:.1f}" if (c := cells.get((s, p))) else ""
                              for s in experiment.STRATEGIES] for p in ps],
               right=range(len(experiment.STRATEGIES) + 1))
    print(f"{total} runs in {seconds:.1f} s on {args.jobs} processes; wrote {csv_path} and {png_path}")
    return 0


@contextlib.contextmanager
def _progress(total: int):
    """A callback told the runs done so far, shown on standard error: a bar on a
    terminal, else a line every tenth of the runs."""
    if not sys.stderr.isatty():
        def report(done: int, all_: int) -> None:
            if done % max(1, all_ // 10) == 0 or done == all_:
                print(f"{done}/{all_} runs", file=sys.stderr, flush=True)
        yield report
        return
    from rich.console import Console
    from rich.progress import Progress
    with Progress(console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("runs", total=total)
        yield lambda done, _: bar.update(task, completed=done)

"""`midca experiment DOMAIN NAME`: an experiment the domain declares, as a CSV, a PNG and a table."""
from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import sys
import time
from pathlib import Path

from midca.cli import table
from midca.errors import UsageError

HELP = ("run an experiment a domain declares in its experiments/NAME.pl (a parameter's values, "
        "strategies, seeds, cycles, metric); the paper's Figure 4 is one (kb/README.md, Experiments)")
EXAMPLES = ["midca experiment gridworld wind", "midca experiment gridworld wind --seeds 3 --jobs 2 --out results/"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name or folder")
    p.add_argument("name", help="the experiment: a file experiments/NAME.pl of the domain")
    p.add_argument("--seeds", type=int, help="runs per cell (default: the experiment's)")
    p.add_argument("--jobs", type=int, default=multiprocessing.cpu_count(),
                   help="worker processes (default: one per core)")
    p.add_argument("--cycles", type=int, help="cycles a run (default: the experiment's)")
    p.add_argument("--no-meta", action="store_true", help="run without the meta level")
    p.add_argument("--out", help="folder for runs.csv and the figure (default: NAME-experiment/)")


def run(args: argparse.Namespace) -> int:
    from midca import experiment
    exp = experiment.Experiment.load(args.domain, args.name)
    seeds = exp.seeds if args.seeds is None else args.seeds
    cycles = exp.cycles if args.cycles is None else args.cycles
    if seeds < 1 or args.jobs < 1 or cycles < 1:
        raise UsageError("--seeds, --jobs and --cycles must be at least 1")
    out = Path(args.out or f"{exp.name}-experiment")
    csv_path, png_path = out / "runs.csv", out / exp.figure
    for p in (csv_path, png_path):
        if p.exists():
            raise UsageError(f"{p} exists; not overwriting it (choose another --out)")
    out.mkdir(parents=True, exist_ok=True)
    total = len(exp.jobs(seeds, cycles, not args.no_meta))
    started = time.perf_counter()
    with _progress(total) as progress:
        results = experiment.run_grid(exp, seeds, args.jobs, cycles, not args.no_meta, progress)
    seconds = time.perf_counter() - started
    cells = experiment.table(results, exp)
    experiment.write_csv(results, csv_path)
    experiment.plot(cells, png_path, exp, cycles)
    print(f"{exp.title}: mean {exp.metric} ± sd over {seeds} seeds, {cycles} cycles, by {exp.parameter}")
    xs = sorted({x for _, x in cells})
    table.show([exp.parameter, *exp.strategies],
               [[f"{x:g}"] + [f"{c[0]:.1f} ± {c[1]:.1f}" if (c := cells.get((s, x))) else ""
                              for s in exp.strategies] for x in xs],
               right=range(len(exp.strategies) + 1))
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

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
DESCRIPTION = (HELP + ". The runs go to a local Dask cluster (--jobs worker processes on "
               "127.0.0.1), to an existing one (--scheduler, or DASK_SCHEDULER_ADDRESS), or to a plain "
               "process pool (--engine pool); each is appended to runs.csv as it finishes, and "
               "--resume runs only those the CSV lacks.")
EXAMPLES = ["midca experiment gridworld wind",
            "midca experiment gridworld wind --seeds 3 --jobs 2 --out results/",
            "midca experiment gridworld wind --scheduler tcp://10.0.0.5:8786",
            "midca experiment gridworld wind --out results/ --resume"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name or folder")
    p.add_argument("name", help="the experiment: a file experiments/NAME.pl of the domain")
    p.add_argument("--seeds", type=int, help="runs per cell (default: the experiment's)")
    p.add_argument("--jobs", type=int,
                   help="local worker processes (default: one per core); not with --scheduler")
    p.add_argument("--cycles", type=int, help="cycles a run (default: the experiment's)")
    p.add_argument("--no-meta", action="store_true", help="run without the meta level")
    p.add_argument("--out", help="folder for runs.csv and the figure (default: NAME-experiment/)")
    p.add_argument("--engine", choices=("dask", "pool"), default="dask",
                   help="dask (default): a Dask cluster, local or at --scheduler; pool: a process pool here")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="the Dask scheduler of a cluster to run on (default: DASK_SCHEDULER_ADDRESS if "
                        "set, else a local cluster); its workers must have midca set up")
    p.add_argument("--resume", action="store_true",
                   help="keep the runs already in --out's runs.csv and run only the rest")


def run(args: argparse.Namespace) -> int:
    from midca import experiment
    from midca.report import write_report
    exp = experiment.Experiment.load(args.domain, args.name)
    seeds = exp.seeds if args.seeds is None else args.seeds
    cycles = exp.cycles if args.cycles is None else args.cycles
    scheduler = _scheduler(args)
    if scheduler and args.jobs is not None:
        raise UsageError("--jobs is the size of a local cluster; the cluster at --scheduler has its own workers")
    jobs = multiprocessing.cpu_count() if args.jobs is None else args.jobs
    if seeds < 1 or jobs < 1 or cycles < 1:
        raise UsageError("--seeds, --jobs and --cycles must be at least 1")
    out = Path(args.out or f"{exp.name}-experiment")
    csv_path, png_path, html_path = out / "runs.csv", out / exp.figure, out / "report.html"
    if not args.resume:
        for p in (csv_path, png_path, html_path):
            if p.exists():
                raise UsageError(f"{p} exists; not overwriting it (choose another --out, or --resume)")
    out.mkdir(parents=True, exist_ok=True)
    total = len(exp.jobs(seeds, cycles, not args.no_meta))
    started = time.perf_counter()
    with _progress(total) as progress:
        results = experiment.run_grid(exp, seeds, cycles, not args.no_meta, csv_path, engine=args.engine,
                                      jobs=jobs, scheduler=scheduler, resume=args.resume,
                                      progress=_warming_plot(progress))
    seconds = time.perf_counter() - started
    cells = experiment.table(results, exp)
    experiment.plot(cells, png_path, exp, cycles)
    write_report(results, exp, csv_path, png_path, html_path, force=args.resume)
    print(f"{exp.title}: mean {exp.metric} ± sd over {seeds} seeds, {cycles} cycles, by {exp.parameter}")
    xs = sorted({x for _, x in cells})
    table.show([exp.parameter, *exp.strategies],
               [[f"{x:g}"] + [f"{c[0]:.1f} ± {c[1]:.1f}" if (c := cells.get((s, x))) else ""
                              for s in exp.strategies] for x in xs],
               right=range(len(exp.strategies) + 1))
    where = (f"the Dask cluster at {scheduler}" if scheduler
             else f"{jobs} local Dask workers" if args.engine == "dask" else f"{jobs} processes")
    print(f"{total} runs in {seconds:.1f} s on {where}; wrote {csv_path}, {png_path} and {html_path}")
    return 0


def _scheduler(args: argparse.Namespace) -> str | None:
    """--scheduler, else Dask's own setting (DASK_SCHEDULER_ADDRESS, or its config files)."""
    if args.scheduler:
        if args.engine != "dask":
            raise UsageError("--scheduler is for --engine dask")
        return args.scheduler
    if args.engine != "dask":
        return None
    import dask
    return dask.config.get("scheduler-address", None) or None


def _warming_plot(progress):
    """progress, that also has the figure's modules imported, in a thread, once the first
    run is done: by then the workers are up, and this process only waits for their results
    (while they start, the import would hold them up)."""
    from midca import experiment
    warming = []

    def report(done: int, all_: int) -> None:
        if not warming:
            warming.append(experiment.warm_plot())
        progress(done, all_)
    return report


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

"""`midca experiment DOMAIN NAME`: an experiment a domain declares, run over its grid.

An experiment is a data file of the domain, experiments/NAME.pl (kb/README.md,
"Experiments"): a parameter and the values it takes, the strategies, the
seeds, the cycles of a run, the metric (the score or one of the domain's
tallies), labels for the figure.  Every (value, strategy, seed) is one run of
the agent, in a worker process of its own SWI-Prolog and clingo: by default a
worker of a Dask cluster (a local one on this machine's loopback, or one at a
scheduler's address spanning several machines), else of a plain process pool.
Each run is appended to the CSV as it finishes, so an interrupted experiment
resumes with the runs it lacks; at the end the CSV is put in grid order, and the
mean and standard deviation of each cell are tabled and plotted.  A run's seed
fixes it: the CSV is the same, but for its `seconds` column, on one worker or many.
"""
from __future__ import annotations

import contextlib
import csv
import io
import multiprocessing
import os
import signal
import statistics
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from midca import interrupt
from midca.errors import KbError, MidcaError, UnknownName, UsageError
from midca.logic import prolog
from midca.logic.domain import TRUST, _findings, resolve_domain, shipped_domains, trusting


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
        domain = self.domain_spec()
        return [(domain, s, self.parameter, v, seed, cycles, meta)
                for v in self.values for s in self.strategies for seed in range(seeds)]

    def domain_spec(self) -> str:
        """How a worker finds the domain: by name if it ships with midca (a worker on
        another machine has its own copy), else by its path (the same on every machine
        of a cluster only on a shared file system)."""
        shipped = shipped_domains().get(self.domain.name)
        if shipped is not None and shipped.resolve() == self.domain.resolve():
            return self.domain.name
        return str(self.domain)


def _missing(path: Path, key: str):
    from midca.errors import Finding
    return Finding(str(path), 0, f"an experiment needs {key}/{2 if key == 'vary' else 1}")


def one_run(job: tuple) -> dict:
    """Run the agent once; runs in a worker process."""
    domain, strategy, parameter, value, seed, cycles, meta = job
    from midca.cycle.agent import Agent
    from midca.logic.domain import Domain
    Domain.parameters_vary = True          # this process's runs go over a parameter's values
    started = time.perf_counter()
    with Agent.for_domain(domain, strategy=strategy, seed=seed, meta=meta,
                          settings={parameter: value}) as agent:
        s = agent.run(cycles)
    row = {"strategy": strategy, parameter: value, "seed": seed, "score": s["score"]}
    row.update({name: s[name] for name in s["counters"]})
    row.update(cycles=s["cycles"], seconds=round(time.perf_counter() - started, 4))
    return row


ENGINES = ("dask", "pool")
CONNECT_SECONDS = 10.0     # to reach a Dask scheduler, and for it to have a worker
RUNS_A_TASK = 5            # at most, on Dask (fewer when there are few runs a worker)
# A local cluster's workers do not sample their stacks every 10 ms for Dask's dashboard:
# there is none, and the sampling thread would only take time from the runs.  They are
# forked from a fresh server process (which has no Prolog, nothing but Python) rather than
# each started anew: the cluster starts in 0.65 s instead of 1.0 and closes in 0.04
# instead of 0.3.
LOCAL_WORKERS = {"distributed.worker.profile.enabled": False,
                 "distributed.worker.multiprocessing-method": "forkserver"}


class ClusterError(MidcaError):
    """A Dask cluster that cannot be reached or used."""


def run_grid(exp: Experiment, seeds: int, cycles: int, meta: bool, csv_path: Path, *,
             engine: str = "dask", jobs: int = 1, scheduler: str | None = None,
             resume: bool = False, progress=None,
             connect_seconds: float = CONNECT_SECONDS) -> list[dict]:
    """Run the grid's runs not yet in `csv_path` (all of them unless `resume`), appending
    each to it as it finishes; then put the CSV in grid order and return its rows.

    `engine` "dask" runs on the cluster at `scheduler` (an address such as
    tcp://HOST:8786), or on a local cluster of `jobs` worker processes of one thread
    each on 127.0.0.1; "pool" on a process pool of `jobs` processes.  A worker that
    dies loses the run it held, which the scheduler gives another worker."""
    if engine not in ENGINES:
        raise UsageError(f"unknown engine {engine!r}; known: {', '.join(ENGINES)}")
    if scheduler and engine != "dask":
        raise UsageError("a scheduler's address is for the dask engine")
    grid = exp.jobs(seeds, cycles, meta)
    runs = RunsCsv(csv_path, exp.parameter, resume)
    todo = [job for job in grid if _job_cell(job) not in runs.done]
    done = len(grid) - len(todo)
    if progress and done:
        progress(done, len(grid))
    if todo:
        rows = (_dask_runs(todo, jobs, scheduler, connect_seconds) if engine == "dask"
                else _pool_runs(todo, jobs))
        with runs, contextlib.closing(rows):
            for row in rows:
                runs.add(row)
                done += 1
                if progress:
                    progress(done, len(grid))
    return runs.finish()


def _job_cell(job: tuple) -> tuple[str, str, str]:
    _, strategy, _, value, seed, _, _ = job
    return str(strategy), str(value), str(seed)


def _pool_runs(grid: list[tuple], jobs: int):
    ctx = multiprocessing.get_context("spawn")        # each worker starts its own SWI-Prolog
    with ctx.Pool(max(1, min(jobs, len(grid))), initializer=interrupt.install) as pool:   # Ctrl-C ends workers too
        yield from pool.imap_unordered(one_run, grid)


def _dask_runs(grid: list[tuple], jobs: int, scheduler: str | None, connect_seconds: float):
    """The rows of the grid's runs as they finish on a Dask cluster: the one at
    `scheduler`, or a local one started here and closed at the end (or at Ctrl-C)."""
    import logging
    import dask
    from distributed import Client, LocalCluster, as_completed
    logging.getLogger("distributed").setLevel(logging.CRITICAL)   # a worker's death is handled, not news
    cluster = client = None
    try:
        if scheduler:
            client = _connect(scheduler, connect_seconds)
        else:
            with dask.config.set(LOCAL_WORKERS):       # kept by the nannies for restarts too
                cluster = LocalCluster(host="127.0.0.1", scheduler_port=0, n_workers=max(1, min(jobs, len(grid))),
                                       threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=logging.CRITICAL)
            client = Client(cluster)
        # A few runs a task: each task costs the scheduler and the workers a few ms (as much
        # as a tenth of a run), and enough tasks are left to keep every worker busy.
        workers = max(1, sum(client.nthreads().values()))
        size = max(1, min(RUNS_A_TASK, len(grid) // (8 * workers)))
        chunks = [grid[i:i + size] for i in range(0, len(grid), size)]
        # pure=False: each submission its own task, even of runs another client asked for
        futures = client.map(_worker_runs, chunks, trust=trusting(), pure=False)
        finished = as_completed(futures)
        del futures                                   # a run's result is let go once written
        for batch in finished.batches():              # those finished meanwhile: one gather
            for rows in client.gather(batch):
                yield from rows
            del batch
    except BaseException:
        if cluster is not None:                       # Ctrl-C: end the local workers at once
            _kill_local_workers(cluster)
        raise
    finally:
        with contextlib.suppress(Exception):
            if client is not None:
                client.close(timeout=2)
            if cluster is not None:
                cluster.close(timeout=2)


def _connect(scheduler: str, seconds: float):
    from distributed import Client
    try:
        client = Client(scheduler, timeout=seconds)
    except Exception as e:
        raise ClusterError(f"cannot reach a Dask scheduler at {scheduler} within {seconds:g} s: "
                           f"{_one_line(e)}") from None
    try:
        client.wait_for_workers(1, timeout=seconds)
    except Exception:
        client.close()
        raise ClusterError(f"the Dask scheduler at {scheduler} has no workers (none joined within "
                           f"{seconds:g} s): start some with `dask worker {scheduler}`") from None
    return client


def _one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else e.__class__.__name__


def _kill_local_workers(cluster) -> None:
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(nanny, "pid", None)
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


_RUNNER = None     # the one thread of a Dask worker's process that runs the agent


def _worker_runs(jobs: list[tuple], trust: bool) -> list[dict]:
    """Runs on a Dask worker, in the one thread of the process that ever runs midca
    (SWI-Prolog's time limits crash a process whose Prolog two Python threads use, and
    a worker may have several threads: `dask worker --nthreads 4`)."""
    global _RUNNER
    if _RUNNER is None:
        from concurrent.futures import ThreadPoolExecutor
        _RUNNER = ThreadPoolExecutor(1, thread_name_prefix="midca-run")
    return [_RUNNER.submit(_trusted_run, job, trust).result() for job in jobs]


def _trusted_run(job: tuple, trust: bool) -> dict:
    """One run, trusting the domain as the user who asked for it does (a worker on
    another machine does not have their environment)."""
    before = os.environ.get(TRUST)
    os.environ[TRUST] = "1" if trust else ""
    try:
        return one_run(job)
    finally:
        if before is None:
            os.environ.pop(TRUST, None)
        else:
            os.environ[TRUST] = before


class RunsCsv:
    """runs.csv, a row appended (and flushed) as each run finishes, the header once.
    With `resume`, the runs already in it are `done`; else an existing file is refused."""

    def __init__(self, path: Path, parameter: str, resume: bool):
        self.path, self.parameter = path, parameter
        self.fields: list[str] | None = None
        self.done: set[tuple[str, str, str]] = set()
        self._file = self._writer = None
        if path.exists() and not resume:
            raise UsageError(f"{path} exists; not overwriting it (choose another --out, or --resume)")
        if resume and path.exists():
            text = path.read_text()
            if text and not text.endswith("\n"):      # a row cut short when the process was killed
                text = text[:text.rfind("\n") + 1]
                path.write_text(text)
            reader = csv.DictReader(io.StringIO(text))
            rows = list(reader)
            if reader.fieldnames:
                missing = {"strategy", parameter, "seed"} - set(reader.fieldnames)
                if missing:
                    raise UsageError(f"{path} is not a CSV of this experiment's runs (no column "
                                     f"{', '.join(sorted(missing))}); not resuming it")
                self.fields = list(reader.fieldnames)
            self.done = {self._cell(r) for r in rows}

    def _cell(self, row: dict) -> tuple[str, str, str]:
        return str(row["strategy"]), str(row[self.parameter]), str(row["seed"])

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def add(self, row: dict) -> None:
        if self._file is None:
            fresh = self.fields is None
            if fresh:
                self.fields = list(row)
            self._file = self.path.open("w" if fresh else "a", newline="")
            self._writer = csv.DictWriter(self._file, fieldnames=self.fields)
            if fresh:
                self._writer.writeheader()
        if list(row) != self.fields:
            raise UsageError(f"{self.path}'s columns ({', '.join(self.fields)}) are not this "
                             f"experiment's ({', '.join(row)}); not resuming it")
        self._writer.writerow(row)
        self._file.flush()
        self.done.add(self._cell(row))

    def finish(self) -> list[dict]:
        """The CSV's rows, typed and in grid order; the file rewritten in that order."""
        if not self.path.exists():
            return []
        with self.path.open(newline="") as f:
            rows = [{k: _typed(v) for k, v in r.items()} for r in csv.DictReader(f)]
        rows.sort(key=lambda r: (r["strategy"], r[self.parameter], r["seed"]))
        tmp = self.path.with_name(self.path.name + ".tmp")
        write_csv(rows, tmp, self.fields)
        os.replace(tmp, self.path)                   # never half a CSV, whenever it stops
        return rows


def _typed(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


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


def write_csv(results: list[dict], path: Path, fields: list[str] | None = None) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields or (list(results[0]) if results else []))
        w.writeheader()
        w.writerows(results)


def warm_plot() -> threading.Thread:
    """Import what plot() needs in a thread of its own, to call while the runs go on: this
    process spends the runs waiting for results, and would otherwise import it at the end,
    after the last run, when nothing else is left to do."""
    thread = threading.Thread(target=_figure_class, name="midca-warm-plot", daemon=True)
    thread.start()
    return thread


def _figure_class():
    from matplotlib.figure import Figure      # no pyplot: no global figure or backend state
    return Figure


def plot(cells: dict, path: Path, exp: Experiment, cycles: int) -> None:
    fig = _figure_class()(figsize=(6.4, 4.2), dpi=120)
    ax = fig.subplots()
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
    fig.savefig(path)                         # a PNG through Agg, as its suffix says

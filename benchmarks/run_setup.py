"""Setting up and closing an experiment's run: files' stamps kept, against reading them each time.

An experiment's worker makes an agent for every run: it loads the domain and the meta
domain (taking back their kept modules), reads the start problem and closes the agent
after.  Each load asks what the domain's files hold; midca/logic/stamps.py keeps a file's
digest (and a folder's subfolders) while its stamp is unchanged.  The peer is the plain
way, the files read and hashed, the folders listed, at every ask.  Both run the same
runs' set-ups (no cycles) of the Figure 4 grid in this process, in alternating rounds;
prints the median milliseconds a run and the ratio.

    .venv/bin/python benchmarks/run_setup.py
    .venv/bin/python benchmarks/run_setup.py --rounds 10 --runs 100
"""
from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import sys
import time
from pathlib import Path

from midca.cycle.agent import Agent
from midca.experiment import Experiment, one_run
from midca.logic import stamps
from midca.logic.domain import Domain


def _digest_plain(path) -> str:
    try:
        return hashlib.sha1(Path(path).read_bytes()).hexdigest()
    except OSError:
        return "gone"


def _subfolders_plain(folder) -> tuple[str, ...]:
    try:
        return tuple(sorted(e.name for e in os.scandir(folder) if e.is_dir()))
    except OSError:
        return ()


def set_ups(jobs) -> float:
    """Milliseconds a run to make its agent and close it."""
    started = time.perf_counter()
    for domain, strategy, parameter, value, seed, _, meta in jobs:
        with Agent.for_domain(domain, strategy=strategy, seed=seed, meta=meta,
                              settings={parameter: value}) as agent:
            agent.summary()
    return (time.perf_counter() - started) / len(jobs) * 1000


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=6, help="alternating rounds (default 6)")
    p.add_argument("--runs", type=int, default=80, help="runs' set-ups a round (default 80)")
    args = p.parse_args(argv)
    grid = Experiment.load("arsonist", "fire").jobs(10, 75, True)[::2][:args.runs + 1]
    one_run(grid[0])                                   # load, ground and remember once
    Domain.parameters_vary = True                      # as in an experiment's worker
    kept = stamps.digest, stamps.subfolders
    times: dict[str, list[float]] = {"stamps kept": [], "read each time": []}
    for _ in range(args.rounds):
        stamps.digest, stamps.subfolders = _digest_plain, _subfolders_plain
        times["read each time"].append(set_ups(grid[1:]))
        stamps.digest, stamps.subfolders = kept
        times["stamps kept"].append(set_ups(grid[1:]))
    new, old = (statistics.median(times[k]) for k in ("stamps kept", "read each time"))
    print(f"set-up and close of a Figure 4 run (median of {args.rounds} alternating rounds of "
          f"{len(grid) - 1} runs): {new:.2f} ms with stamps kept, {old:.2f} ms reading the files "
          f"each time ({new / old:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

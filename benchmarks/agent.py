"""The agent's speed against an earlier commit of midca, side by side in one run.

Milliseconds of CPU per object-level cycle in the arsonist experiment (gda, fire probability
0.3, 75 cycles, seeds 0..S-1), with the meta level off and on, for this checkout and for
a baseline commit (default b5cdf1d, the last before the agent's vocabulary moved into
the logic files).  Each checkout and meta level is measured in a process of its own (each
embeds its own SWI-Prolog; neither level profits from what the other's runs remembered,
while a process's later runs reuse what its earlier ones did, as an experiment's runs do),
in rounds that alternate between the two so that a busy machine slows both
alike, as CPU time (what other processes take of the machine does not count); the
medians over all rounds and their ratio are printed.  With --sweep, the wall
time of the whole Figure 4 grid (300 runs on --jobs processes) too, in --sweep-rounds
alternating rounds (the median of each).

The baseline is checked out with `git worktree` into a temporary folder and run from this
checkout's .venv (its Python packages are the same), never installed.

    .venv/bin/python benchmarks/agent.py
    .venv/bin/python benchmarks/agent.py --rounds 5 --sweep --json
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = "b5cdf1d"

MEASURE = """
import json, sys, time
seeds, meta = int(sys.argv[1]), sys.argv[3] == "on"
try:
    from midca.cycle.agent import Agent
except ImportError:                                    # before 2026-12 (b5cdf1d, say)
    from midca.agent import Agent
    make = lambda seed, meta: Agent.for_scenario("arsonist", strategy="gda", fire_prob=0.3,
                                                 seed=seed, meta=meta)
else:
    make = lambda seed, meta: Agent.for_domain("arsonist", "gda", seed, meta=meta,
                                               settings={"fire_probability": 0.3})
make(0, meta).run(3)                                   # load and ground once
times = []
for seed in range(seeds):
    agent = make(seed, meta)
    started = time.process_time()
    agent.run(75)
    times.append((time.process_time() - started) / 75 * 1000)
print(json.dumps(times))
"""


def baseline_path(rev: str) -> Path:
    """A folder whose `midca` package is the baseline's, laid out as an install would."""
    base = Path(tempfile.gettempdir()) / f"midca-baseline-{rev}"
    tree, package = base / "tree", base / "path"
    if not (package / "midca").is_dir():
        # a run stopped half-way may have left the work tree without the package folder
        if not (tree / "midca").is_dir():
            subprocess.run(["git", "-C", str(ROOT), "worktree", "prune"], check=False, capture_output=True)
            r = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--force", "--detach", str(tree), rev],
                               capture_output=True, text=True, check=False)
            if r.returncode:
                raise SystemExit(f"cannot check out the baseline {rev} in {tree}: "
                                 f"{r.stderr.strip().splitlines()[-1:]}")
        package.mkdir(parents=True, exist_ok=True)
        (package / "midca").symlink_to(tree / "midca")
        for sub in ("planners", "explain", "robot", "kb"):       # pyproject.toml's package-dir
            link = tree / "midca" / sub
            if not link.exists():
                link.symlink_to(tree / sub)
    return package


def measure(which: str, seeds: int, path: Path | None, meta: str) -> list[float]:
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = str(path)
    r = subprocess.run([sys.executable, "-c", MEASURE, str(seeds), which, meta], capture_output=True,
                       text=True, env=env, cwd=tempfile.gettempdir(), check=False)
    if r.returncode:
        raise SystemExit(f"the {which} agent failed: {r.stderr.strip().splitlines()[-1:]}")
    return json.loads(r.stdout)


def sweep(which: str, jobs: int, path: Path | None) -> float:
    env = dict(os.environ)
    out = Path(tempfile.mkdtemp(prefix=f"midca-sweep-{which}-"))
    args = ["experiment", "arsonist", "fire", "--jobs", str(jobs), "--out", str(out)]
    if which == "old":
        env["PYTHONPATH"] = str(path)
        if not (path / "midca" / "cycle").is_dir():        # before 2026-12: no DOMAIN argument
            args.remove("arsonist")
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "midca", *args], env=env, cwd=tempfile.gettempdir(),
                   check=True, capture_output=True)
    return time.perf_counter() - started


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--baseline", default=BASELINE, help=f"the commit to compare with (default {BASELINE})")
    p.add_argument("--seeds", type=int, default=10, help="runs per measurement (default 10)")
    p.add_argument("--rounds", type=int, default=5, help="alternating rounds (default 5)")
    p.add_argument("--sweep", action="store_true", help="time the Figure 4 grid too")
    p.add_argument("--jobs", type=int, default=2, help="processes for the sweep (default 2)")
    p.add_argument("--sweep-rounds", type=int, default=2, help="alternating sweeps (default 2)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    old_path = baseline_path(args.baseline)
    times = {(w, m): [] for w in ("new", "old") for m in ("off", "on")}
    for _ in range(args.rounds):
        for which, path in (("new", None), ("old", old_path)):
            for meta in ("off", "on"):
                times[(which, meta)] += measure(which, args.seeds, path, meta)
    med = {k: statistics.median(v) for k, v in times.items()}
    result = {"baseline": args.baseline, "seeds": args.seeds, "rounds": args.rounds,
              **{f"ms_per_cycle_{w}_meta_{m}": v for (w, m), v in med.items()},
              "ratio_meta_off": med[("new", "off")] / med[("old", "off")],
              "ratio_meta_on": med[("new", "on")] / med[("old", "on")]}
    if args.sweep:
        sweeps = {"new": [], "old": []}
        for _ in range(args.sweep_rounds):
            sweeps["new"].append(sweep("new", args.jobs, None))
            sweeps["old"].append(sweep("old", args.jobs, old_path))
        result["sweep_seconds_new"] = statistics.median(sweeps["new"])
        result["sweep_seconds_old"] = statistics.median(sweeps["old"])
        result["ratio_sweep"] = result["sweep_seconds_new"] / result["sweep_seconds_old"]
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    n = args.seeds * args.rounds
    print(f"ms of CPU per object-level cycle (arsonist, gda, p = 0.3, 75 cycles; median of {n} runs, "
          f"{args.rounds} alternating rounds)")
    print(f"  {'':14} {'this checkout':>14} {args.baseline:>10} {'ratio':>7}")
    for m in ("off", "on"):
        print(f"  meta level {m:<3} {med[('new', m)]:14.2f} {med[('old', m)]:10.2f} "
              f"{med[('new', m)] / med[('old', m)]:6.2f}x")
    if args.sweep:
        print(f"Figure 4 grid, 300 runs on {args.jobs} processes (median of {args.sweep_rounds}): "
              f"{result['sweep_seconds_new']:.1f} s against {result['sweep_seconds_old']:.1f} s "
              f"({result['ratio_sweep']:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

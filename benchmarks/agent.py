"""The agent's speed: milliseconds per object-level cycle, and the wall time of the fire sweep.

Runs the arsonist experiment (gda, fire probability 0.3, 75 cycles) over
several seeds with the meta level off and on, in this one process, and
prints the medians and their ratio; then times `midca experiment fire`'s
grid (10 probabilities x 3 strategies x SEEDS seeds) on --jobs processes.

The original MIDCA cannot run here (its code is not part of this project);
the notes measured it at 10-14 ms a cycle and about 6 minutes for the grid
on this machine, which the last lines print for comparison, as quoted.

    .venv/bin/python benchmarks/agent.py
    .venv/bin/python benchmarks/agent.py --seeds 3 --no-sweep
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from midca.cycle.agent import Agent
from midca import experiment


def ms_per_cycle(meta: bool, seeds: int, cycles: int = 75) -> list[float]:
    times = []
    for seed in range(seeds):
        agent = Agent.for_scenario("arsonist", strategy="gda", fire_prob=0.3, seed=seed, meta=meta)
        started = time.perf_counter()
        agent.run(cycles)
        times.append((time.perf_counter() - started) / cycles * 1000)
    return times


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, default=10, help="runs per measurement (default 10)")
    p.add_argument("--jobs", type=int, default=2, help="processes for the sweep (default 2)")
    p.add_argument("--no-sweep", action="store_true", help="skip the sweep")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    Agent.for_scenario("arsonist").run(3)                        # warm: load and ground once
    off = statistics.median(ms_per_cycle(False, args.seeds))
    on = statistics.median(ms_per_cycle(True, args.seeds))
    result = {"ms_per_cycle_meta_off": off, "ms_per_cycle_meta_on": on, "meta_cost_ratio": on / off}
    if not args.no_sweep:
        started = time.perf_counter()
        runs = experiment.run_grid(10, args.jobs, 75, True)
        result.update(sweep_seconds=time.perf_counter() - started, sweep_runs=len(runs), jobs=args.jobs)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"ms per object-level cycle (gda, p=0.3, 75 cycles, median of {args.seeds} seeds)")
    print(f"  meta level off  {off:6.2f}")
    print(f"  meta level on   {on:6.2f}   ({on / off:.2f}x the cost of off)")
    if "sweep_seconds" in result:
        print(f"fire sweep: {result['sweep_runs']} runs of 75 cycles in {result['sweep_seconds']:.1f} s "
              f"on {args.jobs} processes")
    print("the original, as quoted in shared/notes (not run here): 10-14 ms a cycle, about 6 min "
          f"for its grid; ratio to midca with meta on: {10 / on:.0f}-{14 / on:.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""A long run of the agent: does its memory and its time a cycle stay flat?

Runs one agent (by default the arsonist experiment of `midca run`: gda, seed 0, the meta level
on) for --cycles cycles (default 1,000,000) in this process, and every --window cycles
prints the cycle reached, the process's resident memory (RSS, from /proc/self/statm), the
median CPU milliseconds a cycle over the window, the goals live in the goal graph and the
wall time so far.  The figures after the first 1,000 cycles are the reference: the last
line says how far the last window is from them (RSS difference in MB, ratio of the median
times).  CPU time (time.process_time) counts this process only, so a busy machine slows
the run but not its figures much.

    .venv/bin/python benchmarks/soak.py                        # 1,000,000 cycles, meta on
    .venv/bin/python benchmarks/soak.py --cycles 200000 --window 20000
    .venv/bin/python benchmarks/soak.py --cycles 50000 --no-meta --set fire_probability=0.5
    .venv/bin/python benchmarks/soak.py --cycles 100000 --trace /tmp/soak.jsonl --trace-max-mb 50

With --json, one JSON object a window and one for the verdict, instead of the table.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

REFERENCE = 1_000            # the figures after this many cycles are the reference


def rss_mb() -> float:
    """The resident memory of this process, in MB."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def live_goals(agent) -> int:
    return sum(len(agent.memory.get(k).pending()) for k in ("goals", "meta_goals"))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cycles", type=int, default=1_000_000, help="cycles to run (default 1,000,000)")
    p.add_argument("--window", type=int, default=50_000,
                   help="cycles between two lines of figures (default 50,000)")
    p.add_argument("--domain", help="the domain (default: kb/defaults.pl's, the arsonist world)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="NAME=VALUE")
    p.add_argument("--no-meta", action="store_true", help="run without the meta level")
    p.add_argument("--trace", metavar="FILE", help="write the trace too (overwrites FILE)")
    p.add_argument("--trace-max-mb", type=float, help="with --trace: rotate it at this size")
    p.add_argument("--json", action="store_true", help="JSON lines instead of the table")
    args = p.parse_args(argv)
    if args.cycles < REFERENCE or args.window < 1:
        p.error(f"--cycles must be at least {REFERENCE}, --window at least 1")

    from midca.cycle.agent import Agent
    from midca.logic.domain import default_domain
    settings = dict(item.split("=", 1) for item in args.settings)
    out = None
    if args.trace:
        from midca.cycle.trace import TraceFile
        out = TraceFile(args.trace, args.trace_max_mb, force=True)
    agent = Agent.for_domain(args.domain or default_domain(), None, args.seed, not args.no_meta,
                             out, settings=settings)
    show = (lambda row: print(json.dumps(row), flush=True)) if args.json else \
        (lambda row: print(f"{row['cycle']:>9,}  {row['rss_mb']:8.1f}  {row['median_ms']:9.3f}  "
                           f"{row['live_goals']:>10}  {row['wall_s']:8.0f}", flush=True))
    if not args.json:
        print(f"{agent.domain.name}, strategy {agent.strategy}, seed {args.seed}, meta level "
              f"{'off' if args.no_meta else 'on'}, {args.cycles:,} cycles")
        print(f"{'cycle':>9}  {'RSS MB':>8}  {'median ms':>9}  {'live goals':>10}  {'wall s':>8}")
    started, times, reference, row = time.perf_counter(), [], None, None
    for cycle in range(1, args.cycles + 1):
        t = time.process_time()
        agent.run_cycle()
        times.append(time.process_time() - t)
        if cycle == REFERENCE or cycle % args.window == 0 or cycle == args.cycles:
            row = {"cycle": cycle, "rss_mb": round(rss_mb(), 2),
                   "median_ms": round(statistics.median(times) * 1000, 4),
                   "live_goals": live_goals(agent), "wall_s": round(time.perf_counter() - started, 1)}
            if cycle == REFERENCE:
                reference = row
            show(row)
            times = []
    if out is not None:
        out.close()
    verdict = {"cycles": args.cycles, "rss_growth_mb": round(row["rss_mb"] - reference["rss_mb"], 2),
               "time_ratio": round(row["median_ms"] / reference["median_ms"], 3),
               "reference": reference, "last": row}
    if args.json:
        print(json.dumps(verdict))
    else:
        print(f"after {args.cycles:,} cycles against the first {REFERENCE:,}: RSS "
              f"{verdict['rss_growth_mb']:+.1f} MB ({reference['rss_mb']:.1f} -> {row['rss_mb']:.1f}), "
              f"median time a cycle x{verdict['time_ratio']:.2f} "
              f"({reference['median_ms']:.3f} -> {row['median_ms']:.3f} ms)")
    agent.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

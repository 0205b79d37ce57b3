"""Latency of one `explain` call in the arsonist world, grounded once against grounded per call.

Blocks b1..bN stand on the table, a free arsonist is about, and F of the
blocks are seen burning, one a cycle: a history of F episodes.  Each
configuration is explained R times with the program grounded once and reused
(how midca runs), and R times with a fresh grounding per call (the peer);
medians and their ratio.

    .venv/bin/python benchmarks/explain.py
    .venv/bin/python benchmarks/explain.py --json
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from midca.logic.domain import Domain
from midca.explain import Episode, Explainer

SIZES = [10, 100, 1000]
FIRES = [1, 5, 10]


def world(blocks: int) -> list[str]:
    atoms = ["handempty", "arsonist(firebug)", "free(firebug)", "location(barn)", "hides(firebug,barn)"]
    for i in range(1, blocks + 1):
        atoms += [f"block(b{i})", f"ontable(b{i})", f"clear(b{i})"]
    return atoms


def timed(call, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        call()
        times.append(time.perf_counter() - started)
    return times


def run(repeats: int, limit: int) -> list[dict]:
    domain = Domain.load("arsonist")
    rows = []
    for n in SIZES:
        state = world(n)
        for fires in FIRES:
            history = [Episode(i, frozenset(state + [f"onfire(b{j})" for j in range(1, i)]),
                               (f"onfire(b{i})",), (f"not(onfire(b{i}))",))
                       for i in range(1, fires + 1)]
            kept = Explainer(domain)

            def reused():
                return kept.explain(history, limit=limit)

            def fresh():
                return Explainer(domain).explain(history, limit=limit)

            best = reused()[0]                       # warm: ground once
            assert best.cost == (2 if fires == 1 else 3), best
            warm = statistics.median(timed(reused, repeats))
            cold = statistics.median(timed(fresh, repeats))
            rows.append({"blocks": n, "fires": fires, "reused_ms": warm * 1000,
                         "fresh_ms": cold * 1000, "ratio": cold / warm,
                         "best": best.assumptions()})
            print(f"{n} blocks, {fires} fires: {warm * 1000:.2f} ms reused, "
                  f"{cold * 1000:.2f} ms grounded afresh", file=sys.stderr, flush=True)
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=51, help="calls per configuration (default 51)")
    p.add_argument("--limit", type=int, default=5, help="explanations asked for (default 5)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    rows = run(args.repeats, args.limit)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"\nOne explain call, arsonist world, median of {args.repeats} (ms); limit {args.limit}")
    print(f"{'blocks':>7} {'fires':>6} {'reused':>8} {'afresh':>8} {'ratio':>6}  best explanation")
    for r in rows:
        print(f"{r['blocks']:>7} {r['fires']:>6} {r['reused_ms']:>8.2f} {r['fresh_ms']:>8.2f} "
              f"{r['ratio']:>5.1f}x  {', '.join(r['best'])[:60]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

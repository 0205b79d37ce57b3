"""midca's HTN planner against GTPyhop 2.0.2's blocks_htn, side by side on the same problems.

Random blocks-world problems (midca's generator, fixed seeds) of 10 to 10,000
blocks are planned by both in this one process; every plan of either is
checked by simulating it with midca's γ.  Also times the ASP planner on 5 to
20 blocks.  Prints a table per size (median seconds, the ratio, plan
lengths), or JSON with --json.

    .venv/bin/python benchmarks/planner_blocks.py            # everything (a few minutes)
    .venv/bin/python benchmarks/planner_blocks.py --quick    # up to 1,000 blocks
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import re
import statistics
import sys
import time

from midca.logic import prolog
from midca.logic.domain import Domain
from midca.planners import Limits, Plan, plan, validate

SIZES = [10, 100, 500, 1000, 2000, 10000]
GTPYHOP_UP_TO = 2000
ASP_SIZES = [5, 10, 15, 20]


def problem(domain: Domain, blocks: int, seed: int) -> tuple[list[str], list[str]]:
    r = prolog.once("set_random(seed(S)), M:generate(N, _I, _G), "
                    "maplist(term_text, _I, I), maplist(term_text, _G, G)",
                    M=domain.module, N=blocks, S=seed)
    return r["I"], r["G"]


def gtpyhop_planner():
    """GTPyhop's blocks_htn example, quiet, and a function that plans a midca problem with it."""
    with contextlib.redirect_stdout(io.StringIO()):
        import gtpyhop
        import gtpyhop.examples.blocks_htn as blocks_htn
        gtpyhop.set_current_domain(blocks_htn.the_domain)
        gtpyhop.set_verbose_level(0)
    sys.setrecursionlimit(100_000)

    def solve(init: list[str], goal: list[str]) -> tuple[float, list[str]]:
        state = gtpyhop.State("s")
        state.pos, state.clear = {}, {}
        state.holding = {"hand": False}
        for a in init:
            if m := re.fullmatch(r"on\((\w+),(\w+)\)", a):
                state.pos[m[1]] = m[2]
            elif m := re.fullmatch(r"ontable\((\w+)\)", a):
                state.pos[m[1]] = "table"
        for b in state.pos:
            state.clear[b] = True
        for below in list(state.pos.values()):
            if below != "table":
                state.clear[below] = False
        mgoal = gtpyhop.Multigoal("g")
        mgoal.pos = {}
        for a in goal:
            if m := re.fullmatch(r"on\((\w+),(\w+)\)", a):
                mgoal.pos[m[1]] = m[2]
            elif m := re.fullmatch(r"ontable\((\w+)\)", a):
                mgoal.pos[m[1]] = "table"
        with contextlib.redirect_stdout(io.StringIO()):
            started = time.perf_counter()
            result = gtpyhop.find_plan(state, [("achieve", mgoal)])
            seconds = time.perf_counter() - started
        return seconds, [f"{a[0]}({','.join(a[1:])})" for a in result]

    return solve


def median(xs):
    return statistics.median(xs) if xs else None


def run(sizes, seeds_for, asp_sizes, asp_seconds, progress) -> dict:
    bw = Domain.load("blocksworld")
    gtpyhop = gtpyhop_planner()
    rows = []
    for n in sizes:
        midca_t, midca_len, gt_t, gt_len = [], [], [], []
        for seed in seeds_for(n):
            init, goal = problem(bw, n, seed)
            result = plan(bw, init, goal, Limits(max_seconds=600, max_nodes=10**8))
            assert isinstance(result, Plan), result
            assert validate(bw, init, result.actions, goal).ok, "invalid midca plan"
            midca_t.append(result.seconds)
            midca_len.append(len(result))
            if n <= GTPYHOP_UP_TO:
                seconds, actions = gtpyhop(init, goal)
                assert validate(bw, init, actions, goal).ok, "invalid GTPyhop plan"
                gt_t.append(seconds)
                gt_len.append(len(actions))
            progress(f"{n} blocks, seed {seed}: midca {result.seconds:.3f} s"
                     + (f", GTPyhop {gt_t[-1]:.3f} s" if gt_t else ""))
        row = {"blocks": n, "problems": len(midca_t),
               "midca_seconds": median(midca_t), "midca_length": median(midca_len),
               "gtpyhop_seconds": median(gt_t), "gtpyhop_length": median(gt_len)}
        if gt_t:
            row["speedup"] = row["gtpyhop_seconds"] / row["midca_seconds"]
            row["length_ratio"] = statistics.median(m / g for m, g in zip(midca_len, gt_len))
        rows.append(row)
    asp_rows = []
    for n in asp_sizes:
        for seed in (1, 2, 3):
            init, goal = problem(bw, n, seed)
            result = plan(bw, init, goal, Limits(max_seconds=asp_seconds, max_horizon=4 * n),
                          planner="asp")
            htn = plan(bw, init, goal)
            entry = {"blocks": n, "seed": seed, "seconds": result.seconds,
                     "horizon": result.stats.get("horizon"), "htn_length": len(htn),
                     "length": len(result) if isinstance(result, Plan) else None}
            if isinstance(result, Plan):
                assert validate(bw, init, result.actions, goal).ok, "invalid ASP plan"
            asp_rows.append(entry)
            progress(f"ASP {n} blocks, seed {seed}: "
                     + (f"{entry['length']} steps in {result.seconds:.2f} s" if entry["length"] is not None
                        else f"no plan in {asp_seconds:g} s (horizon {entry['horizon']})"))
    return {"htn": rows, "asp": asp_rows, "growth": growth(rows)}


def growth(rows) -> float | None:
    """The exponent k in time ~ blocks^k between the two largest sizes."""
    big = [r for r in rows if r["midca_seconds"]][-2:]
    if len(big) < 2:
        return None
    (a, b) = big
    return math.log(b["midca_seconds"] / a["midca_seconds"]) / math.log(b["blocks"] / a["blocks"])


def show(results) -> None:
    print("\nHTN planning, random blocks-world problems (medians over the problems of each size)")
    print(f"{'blocks':>7} {'n':>2} {'midca s':>9} {'GTPyhop s':>10} {'speed-up':>9} "
          f"{'midca len':>10} {'GTPyhop len':>12} {'len ratio':>10}")
    for r in results["htn"]:
        have = r["gtpyhop_seconds"] is not None
        gt = f"{r['gtpyhop_seconds']:.4f}" if have else "-"
        speedup = f"{r['speedup']:.1f}x" if have else "-"
        gt_len = f"{r['gtpyhop_length']:g}" if have else "-"
        ratio = f"{r['length_ratio']:.3f}" if have else "-"
        print(f"{r['blocks']:>7} {r['problems']:>2} {r['midca_seconds']:>9.4f} {gt:>10} {speedup:>9} "
              f"{r['midca_length']:>10g} {gt_len:>12} {ratio:>10}")
    if results["growth"] is not None:
        print(f"midca's time grows as blocks^{results['growth']:.2f} between the two largest sizes")
    if results["asp"]:
        print("\nASP planner (shortest plans), 3 problems a size")
        print(f"{'blocks':>7} {'seed':>5} {'seconds':>9} {'HTN length':>11}  shortest plan")
        for r in results["asp"]:
            found = (f"{r['length']} steps" if r["length"] is not None
                     else f"none yet: no plan of up to {r['horizon'] - 1} steps")
            print(f"{r['blocks']:>7} {r['seed']:>5} {r['seconds']:>9.2f} {r['htn_length']:>11}  {found}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="sizes up to 1,000 and ASP up to 10 blocks")
    p.add_argument("--seeds", type=int, default=5, help="problems per size below 2,000 (default 5)")
    p.add_argument("--asp-seconds", type=float, default=60, help="time limit per ASP problem")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    sizes = [n for n in SIZES if n <= 1000] if args.quick else SIZES
    asp_sizes = [n for n in ASP_SIZES if n <= 10] if args.quick else ASP_SIZES

    def seeds_for(n):
        return range(1, (args.seeds if n < 2000 else 3) + 1)

    def progress(line):
        print(line, file=sys.stderr, flush=True)

    results = run(sizes, seeds_for, asp_sizes, args.asp_seconds, progress)
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        show(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())

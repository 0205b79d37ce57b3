"""Where midca's planners spend their time: a profile of planning and of checking a plan.

A map for where to look next, not a measure of speed (a profiler slows what it watches,
unevenly); the benchmarks beside it measure.

  - htn (default): SWI-Prolog's profiler over the HTN search for one random blocks-world
    problem of --blocks blocks (midca's generator, --seed), then over checking the plan it
    found by simulation (γ, kb_apply/4).  Each runs in a Prolog thread of its own, as the
    profiler watches only the thread that calls it; the search is the planner's own
    (htn.pl's plan/4, which htn_plan/4 runs in its worker thread).
  - asp: Python's cProfile over --problems calls of the ASP planner on random problems of
    --blocks blocks (seeds from --seed on), after one call that warms it up: clingo's
    grounding and solving are its C calls, beside the analysis in Python and the
    grounding of the operators in Prolog.

    .venv/bin/python benchmarks/profile_plan.py --blocks 100000
    .venv/bin/python benchmarks/profile_plan.py --planner asp --blocks 10 --problems 5
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import time

from midca.logic import prolog
from midca.logic.domain import Domain, joined, lines
from midca.planners import Limits, Plan, plan

STACK = 4 * 2**30          # the profiled calls' Prolog stacks: 100,000 blocks need about 1 GB


def problem(domain: Domain, blocks: int, seed: int) -> tuple[list[str], list[str]]:
    r = prolog.once("set_random(seed(S)), M:generate(N, _I, _G), "
                    "maplist(term_text, _I, I), maplist(term_text, _G, G)",
                    M=domain.module, N=blocks, S=seed)
    return r["I"], r["G"]


def prolog_profile(goal: str, top: int, **inputs) -> float:
    """Seconds for `goal` (which binds _R) under SWI-Prolog's profiler, whose table it prints."""
    started = time.perf_counter()
    prolog.once(f"midca_util:in_worker(profile(({goal}), [top({top}), cumulative(false)]), B)",
                B=STACK, **inputs)
    return time.perf_counter() - started


def htn(domain: Domain, blocks: int, seed: int, top: int) -> None:
    init, goal = problem(domain, blocks, seed)
    found = plan(domain, init, goal, Limits(max_seconds=600, max_nodes=10**8, max_stack_gb=4))
    if not isinstance(found, Plan):
        raise SystemExit(f"no plan to profile: {found.reason}")
    print(f"# the HTN search, {blocks} blocks, seed {seed} ({len(found)} actions)", flush=True)
    domain.set_state(init, goal)
    seconds = prolog_profile("maplist(term_string, _G, Gs), "
                             "midca_htn:plan(M, [achieve(_G)], [keep_state(false)], _R)",
                             top, M=domain.module, Gs=list(goal))
    print(f"# {seconds:.2f} s under the profiler\n", flush=True)
    print(f"# checking the plan by simulation ({len(found)} actions)", flush=True)
    seconds = prolog_profile("midca_gamma:kb_apply(M, S, As, _R)", top,
                             M=domain.module, S=joined(init), As=lines(found.actions))
    print(f"# {seconds:.2f} s under the profiler", flush=True)


def asp(domain: Domain, blocks: int, seed: int, problems: int, top: int) -> None:
    init, goal = problem(domain, min(blocks, 4), seed)
    plan(domain, init, goal, planner="asp")                    # imports, first loads
    tasks = [problem(domain, blocks, s) for s in range(seed, seed + problems)]
    profiler = cProfile.Profile()
    started = time.perf_counter()
    profiler.enable()
    for init, goal in tasks:
        found = plan(domain, init, goal, Limits(max_seconds=600, max_horizon=4 * blocks), planner="asp")
        if not isinstance(found, Plan):
            raise SystemExit(f"no plan to profile: {found.reason}")
    profiler.disable()
    seconds = time.perf_counter() - started
    print(f"# the ASP planner, {problems} problems of {blocks} blocks: {seconds:.2f} s under the "
          f"profiler ({1000 * seconds / problems:.0f} ms a plan)")
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(top)
    print(out.getvalue())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--planner", choices=("htn", "asp"), default="htn")
    p.add_argument("--blocks", type=int, default=None, help="default: 100,000 (htn), 10 (asp)")
    p.add_argument("--seed", type=int, default=1, help="the (first) problem's seed (default 1)")
    p.add_argument("--problems", type=int, default=5, help="asp: problems profiled (default 5)")
    p.add_argument("--top", type=int, default=30, help="rows of each table (default 30)")
    args = p.parse_args(argv)
    if args.blocks is not None and args.blocks < 1 or args.problems < 1 or args.top < 1:
        p.error("--blocks, --problems and --top must be at least 1")
    domain = Domain.load("blocksworld")
    if args.planner == "htn":
        htn(domain, args.blocks or 100_000, args.seed, args.top)
    else:
        asp(domain, args.blocks or 10, args.seed, args.problems, args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""midca's ASP planner against a plain clingo blocks-world encoding, side by side.

The peer is the textbook encoding written for this benchmark: one `move(X,Y,T)` a step
(block X onto block Y or the table), inertia on `on/2` only, clearness derived, the
horizon grown one step at a time with multi-shot solving as in clingo's incmode, so
its first plan is a shortest one.  midca's planner knows nothing of blocks: it reads
the four operators of kb/domains/blocksworld (pick up, put down, stack, unstack), so
its optimal plans are twice as long as the peer's, in actions, for the same moves.

Both plan the same random problems (midca's generator, fixed seeds) in this one process,
one after the other; every plan of either is checked by simulating it with midca's γ
(the peer's moves turned into the two actions each is), and both must be optimal: midca's
plan must have exactly twice as many actions as the peer's has moves.  Prints a row per
problem and the medians per size (seconds, the ratio midca/peer), or JSON with --json.

    .venv/bin/python benchmarks/asp_blocks.py                    # 10, 12, 15, 20 blocks, seeds 1-3
    .venv/bin/python benchmarks/asp_blocks.py --sizes 10 12 --seeds 5
    .venv/bin/python benchmarks/asp_blocks.py --sizes 10 --seeds 5 --repeats 5   # small: median of 5
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import re
import statistics
import sys
import time

import clingo

from midca.logic import prolog
from midca.logic.domain import Domain
from midca.planners import Limits, Plan, plan, validate

SIZES = [10, 12, 15, 20]

PEER = """
% Input: block(X); init_on(X,Y) and goal_on(X,Y), Y a block or the table.

#program base.
% Define: the places a block can go, and the initial state
place(table).
place(X) :- block(X).
on(X,Y,0) :- init_on(X,Y).

#program step(t).
% Guess: one move a step, of block X onto place Y
1 { move(X,Y,t) : block(X), place(Y), X != Y } 1.
% Check: X is clear, Y is clear unless it is the table, X is not there already
:- move(X,_,t), on(_,X,t-1).
:- move(_,Y,t), block(Y), on(_,Y,t-1).
:- move(X,Y,t), on(X,Y,t-1).
% Define: the effect of the move, and inertia
moved(X,t) :- move(X,_,t).
on(X,Y,t) :- move(X,Y,t).
on(X,Y,t) :- on(X,Y,t-1), not moved(X,t).

#program check(t).
% Check: the goal holds after step t, while query(t) is true
#external query(t).
:- query(t), goal_on(X,Y), not on(X,Y,t).

% Output
#show move/3.
"""


def problem(domain: Domain, blocks: int, seed: int) -> tuple[list[str], list[str]]:
    r = prolog.once("set_random(seed(S)), M:generate(N, _I, _G), "
                    "maplist(term_text, _I, I), maplist(term_text, _G, G)",
                    M=domain.module, N=blocks, S=seed)
    return r["I"], r["G"]


def positions(atoms: list[str]) -> dict[str, str]:
    """block -> what it is on ('table' for the table), from on/2 and ontable/1 atoms."""
    where = {}
    for a in atoms:
        if m := re.fullmatch(r"on\((\w+),(\w+)\)", a):
            where[m[1]] = m[2]
        elif m := re.fullmatch(r"ontable\((\w+)\)", a):
            where[m[1]] = "table"
    return where


def peer(init: list[str], goal: list[str], seconds: float) -> tuple[float, list[tuple[str, str]] | None]:
    """The peer's time and shortest plan (moves (block, destination)), or None past `seconds`."""
    started = time.perf_counter()
    deadline = started + seconds
    blocks = [m[1] for a in init if (m := re.fullmatch(r"block\((\w+)\)", a))]
    facts = [f"block({b})." for b in blocks]
    facts += [f"init_on({x},{y})." for x, y in positions(init).items()]
    facts += [f"goal_on({x},{y})." for x, y in positions(goal).items()]
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], "\n".join(facts) + PEER)   # the facts before PEER's #program parts
    ctl.ground([("base", [])])
    t = 0
    while True:
        parts = [("check", [clingo.Number(t)])]
        if t > 0:
            parts.insert(0, ("step", [clingo.Number(t)]))
        ctl.ground(parts)
        query = clingo.Function("query", [clingo.Number(t)])
        ctl.assign_external(query, True)
        moves: list[clingo.Symbol] = []
        with ctl.solve(on_model=lambda m: moves.extend(m.symbols(shown=True)) or False,
                       async_=True) as handle:
            if not handle.wait(max(0.0, deadline - time.perf_counter())):
                handle.cancel()
                return time.perf_counter() - started, None
            if handle.get().satisfiable:
                steps = sorted((s.arguments[2].number, str(s.arguments[0]), str(s.arguments[1]))
                               for s in moves)
                return time.perf_counter() - started, [(x, y) for _, x, y in steps]
        ctl.release_external(query)
        t += 1


def as_actions(init: list[str], moves: list[tuple[str, str]]) -> list[str]:
    """The peer's moves as the four operators' actions, for midca's γ to check."""
    where = positions(init)
    actions = []
    for x, y in moves:
        actions.append(f"pickup({x})" if where[x] == "table" else f"unstack({x},{where[x]})")
        actions.append(f"putdown({x})" if y == "table" else f"stack({x},{y})")
        where[x] = y
    return actions


def run(sizes, seeds, seconds, progress, repeats: int = 1) -> dict:
    bw = Domain.load("blocksworld")
    init, goal = problem(bw, 4, 0)                      # warm both up: imports, first loads
    plan(bw, init, goal, planner="asp")
    peer(init, goal, seconds)
    rows = []
    for n in sizes:
        for seed in seeds:
            init, goal = problem(bw, n, seed)
            # each planner in turn, `repeats` times: a problem's time is its median (the
            # same plans each time; only the times vary, on a shared machine)
            peer_times, midca_times = [], []
            for _ in range(repeats):
                peer_s, moves = peer(init, goal, seconds)
                peer_times.append(peer_s)
                result = plan(bw, init, goal, Limits(max_seconds=seconds, max_horizon=4 * n),
                              planner="asp")
                midca_times.append(result.seconds)
            peer_s = statistics.median(peer_times)
            if isinstance(result, Plan):
                result = dataclasses.replace(result, seconds=statistics.median(midca_times))
            if moves is not None:
                v = validate(bw, init, as_actions(init, moves), goal)
                assert v.ok, f"the peer's plan fails: {v.reason}"
            found = isinstance(result, Plan) and result.stats.get("optimal", False)
            if isinstance(result, Plan):
                v = validate(bw, init, result.actions, goal)
                assert v.ok, f"midca's plan fails: {v.reason}"
            if found and moves is not None:
                assert len(result) == 2 * len(moves), "the plans are not equally long: one is not optimal"
            row = {"blocks": n, "seed": seed,
                   "peer_seconds": peer_s if moves is not None else None,
                   "peer_moves": len(moves) if moves is not None else None,
                   "midca_seconds": result.seconds if found else None,
                   "midca_actions": len(result) if found else None}
            if moves is not None and found:
                row["ratio"] = result.seconds / peer_s
            rows.append(row)
            progress(f"{n} blocks, seed {seed}: peer {_s(row['peer_seconds'], seconds)}, "
                     f"midca {_s(row['midca_seconds'], seconds)}")
    return {"seconds_limit": seconds, "rows": rows, "medians": medians(rows, sizes)}


def medians(rows, sizes) -> list[dict]:
    out = []
    for n in sizes:
        mine = [r for r in rows if r["blocks"] == n]
        both = [r for r in mine if "ratio" in r]
        out.append({"blocks": n, "problems": len(mine), "both_solved": len(both),
                    "peer_seconds": _median([r["peer_seconds"] for r in mine]),
                    "midca_seconds": _median([r["midca_seconds"] for r in mine]),
                    "ratio": _median([r["ratio"] for r in both])})
    return out


def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def _s(x, limit) -> str:
    return f"{x:.2f} s" if x is not None else f">{limit:g} s"


def show(results) -> None:
    limit = results["seconds_limit"]
    print("\nOptimal plans, random blocks-world problems: a plain clingo encoding (move/3) "
          "and midca's ASP planner (four operators)")
    print(f"{'blocks':>6} {'seed':>4} {'peer s':>8} {'midca s':>8} {'midca/peer':>10} "
          f"{'moves':>6} {'actions':>8}")
    for r in results["rows"]:
        ratio = f"{r['ratio']:.2f}" if "ratio" in r else "-"
        print(f"{r['blocks']:>6} {r['seed']:>4} {_s(r['peer_seconds'], limit):>8} "
              f"{_s(r['midca_seconds'], limit):>8} {ratio:>10} "
              f"{r['peer_moves'] if r['peer_moves'] is not None else '-':>6} "
              f"{r['midca_actions'] if r['midca_actions'] is not None else '-':>8}")
    print("\nMedians per size (seconds over the problems each solved; the ratio over those both did)")
    print(f"{'blocks':>6} {'solved':>10} {'peer s':>8} {'midca s':>8} {'midca/peer':>10}")
    for m in results["medians"]:
        solved = f"{m['both_solved']}/{m['problems']}"
        peer_s = f"{m['peer_seconds']:.2f}" if m["peer_seconds"] is not None else "-"
        midca_s = f"{m['midca_seconds']:.2f}" if m["midca_seconds"] is not None else "-"
        ratio = f"{m['ratio']:.2f}" if m["ratio"] is not None else "-"
        print(f"{m['blocks']:>6} {solved:>10} {peer_s:>8} {midca_s:>8} {ratio:>10}")
    print("Every plan was checked by simulation; each pair solved has midca's plan twice the "
          "peer's moves.")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=SIZES, help="numbers of blocks")
    p.add_argument("--seeds", type=int, default=3, help="problems per size: seeds 1..N (default 3)")
    p.add_argument("--seconds", type=float, default=60, help="time limit per planner and problem")
    p.add_argument("--repeats", type=int, default=1,
                   help="solves of each problem by each planner, in turn; its time is their median "
                        "(default 1)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    if args.repeats < 1:
        p.error("--repeats must be at least 1")

    def progress(line):
        print(line, file=sys.stderr, flush=True)

    results = run(args.sizes, range(1, args.seeds + 1), args.seconds, progress, args.repeats)
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        show(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())

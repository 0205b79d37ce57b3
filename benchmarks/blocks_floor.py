"""midca's HTN planner against a plain-Python floor: the same Gupta–Nau methods, side by side.

The floor (`floor_plan`) is kb/domains/blocksworld/methods.pl written out by hand in
Python: a dict per block (what it is on, whether it is clear), the goal as dicts, and the
same Home / Stuck / Done bookkeeping, taken in the same order, so that it finds the very
plan midca finds.  It has no HTN engine, no search and no backtracking: it is what the
methods cost when nothing general stands between them and the machine, the floor that
midca's engine is measured against.  `floor_check` checks a plan by simulation the same
plain way (the four operators on a set of atoms).  benchmarks/blocks_floor.pl is the same
again as a bare Prolog loop, with a check of its own (the methods' own axioms, the state in
SWI-Prolog's fastest mutable store, a global variable a block, no engine): what the methods
and a check cost in SWI-Prolog itself, run in this process through janus.

For each size, random problems (midca's generator, fixed seeds) are written to files and
solved twice: by `midca plan blocksworld FILE --json` in a process of its own (its peak
memory measured by the operating system; its planning and checking times as midca reports
them), and by both floors in this process.  Every plan is checked by simulation: midca's by
`midca plan` itself (γ), the floors' by their checks, and the plans are compared.
Prints medians per size: seconds (plan, check, the whole `midca plan` process), the ratios
midca/floor and Prolog floor/floor, plan lengths, peak memory; --json for the rows.

    .venv/bin/python benchmarks/blocks_floor.py                  # 1,000 / 10,000 / 100,000
    .venv/bin/python benchmarks/blocks_floor.py --sizes 1000,10000 --seeds 3
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MIDCA = [sys.executable, "-m", "midca"]
ATOM = re.compile(r"(\w+)(?:\((\w+)(?:,(\w+))?\))?$")


def parse(atoms):
    """(name, args) of each atom text such as on(b1,b2): the floor's input, read once."""
    for a in atoms:
        m = ATOM.match(a)
        if m is None:
            raise ValueError(f"not a blocks-world atom: {a}")
        yield m[1], tuple(x for x in m.groups()[1:] if x is not None)


def floor_plan(init: list[str], goal: list[str]) -> list[str] | None:
    """The plan of kb/domains/blocksworld/methods.pl for init and goal (atom texts), or
    None if the methods find none.  Facts are taken in the order midca stores them (sorted,
    as Prolog compares atoms: by character codes, as Python compares these names)."""
    below, clear = {}, set()            # below[x]: the block x is on, or "table"
    holding = None
    for name, args in parse(init):
        if name == "on":
            below[args[0]] = args[1]
        elif name == "ontable":
            below[args[0]] = "table"
        elif name == "clear":
            clear.add(args[0])
        elif name == "holding":
            holding = args[0]
    goal_on, goal_table, goal_clear, under = {}, set(), set(), {}
    for name, args in parse(goal):
        if name == "on":
            goal_on[args[0]] = args[1]
            under.setdefault(args[1], []).append(args[0])   # goal(on(Z, Y)) for Y, in goal order
        elif name == "ontable":
            goal_table.add(args[0])
        elif name == "clear":
            goal_clear.add(args[0])
    plan: list[str] = []

    def goal_holds() -> bool:
        return (all(below.get(x) == y for x, y in goal_on.items())
                and all(below.get(x) == "table" for x in goal_table)
                and all(x in clear for x in goal_clear))

    if holding is not None and not goal_holds():        # method free_hand
        plan.append(f"putdown({holding})")
        below[holding] = "table"
        clear.add(holding)

    def in_place(x: str) -> bool:
        while True:
            y = below[x]
            if y == "table":
                return x not in goal_on
            if not (goal_on.get(x) == y or (x not in goal_on and x not in goal_table
                                            and y not in under and y not in goal_clear)):
                return False
            x = y

    def ready(x: str) -> str | None:
        """Where x can go now: x is clear, misplaced, and its place is free (ready/3)."""
        if x not in clear or x in done:
            return None
        to = goal_on.get(x, "table")
        return to if to == "table" or (to in clear and to in done) else None

    def stuck(x: str) -> bool:
        return x in clear and below[x] != "table" and x not in done

    done = {x for x in below if in_place(x)}                        # initially_done
    clear_order = sorted(clear)
    # Home and Stuck as stacks, their first element last: a method's [New|Home0] is a push
    home = [x for x in clear_order if ready(x) is not None][::-1]    # candidates
    aside = [x for x in clear_order if stuck(x) and ready(x) is None][::-1]
    while True:
        x = None                        # choose_move: the first of Home that can go home,
        while home:                     # the stale ones before it dropped (first/4) ...
            b = home.pop()
            to = ready(b)
            if to is not None:
                x, kind = b, "home"
                break
        if x is None:                   # ... else the first of Stuck still stuck, aside
            while aside:
                b = aside.pop()
                if stuck(b):
                    x, to, kind = b, "table", "aside"
                    break
        if x is None:
            return plan if goal_holds() else None
        frm = below[x]                  # position/2, then move(X, To)'s two actions
        if to == "table":
            plan += [f"unstack({x},{frm})", f"putdown({x})"]
        elif frm == "table":
            plan += [f"pickup({x})", f"stack({x},{to})"]
        else:
            plan += [f"unstack({x},{frm})", f"stack({x},{to})"]
        below[x] = to
        if frm != "table":
            clear.add(frm)
        if to != "table":
            clear.discard(to)
        if kind == "home":              # after_move: now_done/4, then freed/8
            done.add(x)
        else:
            home = []
        new = [z for z in under.get(x, ()) if ready(z) is not None] if kind == "home" else []
        if frm != "table":
            if ready(frm) is not None:
                new.append(frm)
            if frm in done:
                new += [z for z in under.get(frm, ()) if ready(z) is not None]
            if stuck(frm) and ready(frm) is None:
                aside.append(frm)
        home.extend(reversed(new))


def floor_check(init: list[str], plan: list[str], goal: list[str]) -> bool:
    """Apply the plan with the four operators to the set of atoms, and check the goal."""
    state = set(init)
    for a in plan:
        m = ATOM.match(a)
        op, x, y = m[1], m[2], m[3]
        if op == "pickup":
            pre, dele, add = {f"clear({x})", f"ontable({x})", "handempty"}, None, {f"holding({x})"}
        elif op == "putdown":
            pre, dele, add = {f"holding({x})"}, None, {f"ontable({x})", f"clear({x})", "handempty"}
        elif op == "stack":
            pre, dele, add = {f"holding({x})", f"clear({y})", f"block({y})"}, {f"holding({x})", f"clear({y})"}, \
                {f"on({x},{y})", f"clear({x})", "handempty"}
            if x == y:
                return False
        elif op == "unstack":
            pre, dele, add = {f"on({x},{y})", f"clear({x})", "handempty"}, None, {f"holding({x})", f"clear({y})"}
        else:
            return False
        if not pre <= state:
            return False
        state -= dele if dele is not None else pre
        state |= add
    return set(goal) <= state


def _prolog():
    from midca.logic import prolog
    jn = prolog.janus()
    if not jn.query_once("current_predicate(blocks_floor:floor_plan/3)")["truth"]:
        jn.query_once("use_module(F)", {"F": str(HERE / "blocks_floor.pl")})
    return jn


def prolog_floor_plan(init: list[str], goal: list[str]) -> str | None:
    """The plan of blocks_floor.pl's bare Prolog loop for init and goal (atom texts): one
    text, an action a line, as midca hands a plan back."""
    r = _prolog().query_once("blocks_floor:floor_plan(I, G, P)", {"I": init, "G": goal})
    return r["P"] if r["truth"] else None


def prolog_floor_check(init: list[str], plan: str, goal: list[str]) -> bool:
    """blocks_floor.pl's check of a plan (one text, an action a line) by simulation."""
    r = _prolog().query_once("blocks_floor:floor_check(I, P, G, V)", {"I": init, "P": plan, "G": goal})
    return r["truth"] is True and r["V"] == "true"


def midca_plan(problem: Path, scratch: Path) -> dict:
    """`midca plan blocksworld PROBLEM --json` in a process of its own: what it reports,
    with the process's wall time and peak resident memory (from wait4, this child only)."""
    out = scratch / (problem.stem + ".json")
    cmd = [*MIDCA, "plan", "blocksworld", str(problem), "--json", "--max-seconds", "600",
           "--max-nodes", str(10**9), "--max-stack", "4"]
    started = time.perf_counter()
    with open(out, "w") as f:
        proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.PIPE, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - started
    r = json.loads(out.read_text() or "{}")
    return {"status": r.get("status"), "valid": r.get("valid"), "plan": r.get("plan") or [],
            "plan_seconds": r.get("seconds"), "check_seconds": r.get("check_seconds"),
            "process_seconds": wall, "peak_mb": usage.ru_maxrss / 1024, "exit": status}


def generate(blocks: int, seed: int, folder: Path) -> Path:
    path = folder / f"b{blocks}-s{seed}.pl"
    subprocess.run([*MIDCA, "gen", "blocksworld", "--blocks", str(blocks), "--seed", str(seed),
                    "-o", str(path), "--force"], check=True, capture_output=True)
    return path


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def timed(f, *args):
    """(f(*args), the seconds it took)."""
    started = time.perf_counter()
    result = f(*args)
    return result, time.perf_counter() - started


def run(sizes, seeds, folder: Path, progress) -> list[dict]:
    from midca.logic.domain import Problem
    rows = []
    for n in sizes:
        runs = []
        for seed in range(1, seeds + 1):
            path = generate(n, seed, folder)
            m = midca_plan(path, folder)
            p = Problem.load(path)
            init, goal = sorted(p.init), list(p.goal)
            fp, floor_seconds = timed(floor_plan, init, goal)
            floor_ok, floor_check_seconds = timed(lambda: fp is not None and floor_check(init, fp, goal))
            pl, prolog_seconds = timed(prolog_floor_plan, init, goal)
            pl_ok, prolog_check_seconds = timed(lambda: pl is not None and prolog_floor_check(init, pl, goal))
            assert m["status"] == "plan" and m["valid"] is True, f"midca: {m['status']}, valid {m['valid']}"
            assert floor_ok, "the floor's plan does not hold when simulated"
            assert pl is not None and pl.splitlines() == fp, "the Prolog floor's plan is not the floor's"
            assert pl_ok, "the Prolog floor's check refuses its plan"
            runs.append({**{k: v for k, v in m.items() if k != "plan"}, "length": len(m["plan"]),
                         "floor_seconds": floor_seconds, "floor_check_seconds": floor_check_seconds,
                         "floor_length": len(fp), "prolog_floor_seconds": prolog_seconds,
                         "prolog_check_seconds": prolog_check_seconds,
                         "same_plan": m["plan"] == fp})
            r = runs[-1]
            progress(f"{n} blocks, seed {seed}: midca plan {r['plan_seconds']:.3f} s + check "
                     f"{r['check_seconds']:.3f} s ({r['process_seconds']:.2f} s, {r['peak_mb']:.0f} MB), "
                     f"floor {floor_seconds:.3f} s + {floor_check_seconds:.3f} s, "
                     f"Prolog floor {prolog_seconds:.3f} s + {prolog_check_seconds:.3f} s, "
                     f"{'same plan' if r['same_plan'] else 'other plan'}")
        row = {"blocks": n, "problems": len(runs)}
        for key in ("plan_seconds", "check_seconds", "process_seconds", "peak_mb", "length",
                    "floor_seconds", "floor_check_seconds", "floor_length", "prolog_floor_seconds",
                    "prolog_check_seconds"):
            row[key] = median([r[key] for r in runs])
        row["ratio_plan"] = median([r["plan_seconds"] / r["floor_seconds"] for r in runs])
        row["ratio_plan_check"] = median([(r["plan_seconds"] + r["check_seconds"])
                                          / (r["floor_seconds"] + r["floor_check_seconds"]) for r in runs])
        row["ratio_prolog_floor"] = median([r["prolog_floor_seconds"] / r["floor_seconds"] for r in runs])
        row["ratio_prolog_floor_check"] = median([(r["prolog_floor_seconds"] + r["prolog_check_seconds"])
                                                  / (r["floor_seconds"] + r["floor_check_seconds"])
                                                  for r in runs])
        row["ratio_plan_prolog_floor"] = median([r["plan_seconds"] / r["prolog_floor_seconds"] for r in runs])
        row["same_plans"] = sum(r["same_plan"] for r in runs)
        row["us_per_block"] = row["plan_seconds"] / n * 1e6
        rows.append(row)
    return rows


def show(rows) -> None:
    print("\nRandom blocks-world problems, medians per size: midca (a `midca plan` process), the "
          "plain-Python floor and the bare Prolog loop (PL)")
    print(f"{'blocks':>7} {'n':>2} {'plan s':>8} {'check s':>8} {'process s':>9} {'peak MB':>8} "
          f"{'floor s':>8} {'floor ck':>8} {'PL s':>7} {'PL ck':>7} {'x plan':>7} {'x p+c':>6} "
          f"{'PL x':>5} {'PL x p+c':>8} {'x PL':>5} {'us/block':>8} {'length':>7} {'floor len':>9} "
          f"{'same':>5}")
    for r in rows:
        print(f"{r['blocks']:>7} {r['problems']:>2} {r['plan_seconds']:>8.3f} {r['check_seconds']:>8.3f} "
              f"{r['process_seconds']:>9.2f} {r['peak_mb']:>8.0f} {r['floor_seconds']:>8.3f} "
              f"{r['floor_check_seconds']:>8.3f} {r['prolog_floor_seconds']:>7.3f} "
              f"{r['prolog_check_seconds']:>7.3f} {r['ratio_plan']:>7.1f} {r['ratio_plan_check']:>6.1f} "
              f"{r['ratio_prolog_floor']:>5.1f} {r['ratio_prolog_floor_check']:>8.1f} "
              f"{r['ratio_plan_prolog_floor']:>5.1f} {r['us_per_block']:>8.1f} {r['length']:>7g} "
              f"{r['floor_length']:>9g} {r['same_plans']:>2}/{r['problems']}")
    print("x plan, x p+c: midca / the Python floor (planning; planning and checking); PL x, PL x p+c: "
          "the Prolog floor / the Python floor (the same); x PL: midca's planning / the Prolog floor's")
    if len(rows) > 1:
        first, last = rows[0], rows[-1]
        print(f"midca's planning time per block, {last['blocks']:,} against {first['blocks']:,} blocks: "
              f"{last['us_per_block'] / first['us_per_block']:.2f}x")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", default="1000,10000,100000", help="comma-separated numbers of blocks")
    p.add_argument("--seeds", type=int, default=3, help="problems per size (default 3)")
    p.add_argument("--keep", type=Path, help="write the problems and midca's answers here")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = p.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]

    def progress(line):
        print(line, file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        rows = run(sizes, args.seeds, folder, progress)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        show(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

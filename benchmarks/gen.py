"""`midca gen blocksworld --blocks N`, the whole command, beside a plain-Python generator.

The peer draws the same distribution (Slaney and Thiébaux's uniform states: the number
of towers by its Lah weight, then a random permutation cut at random places) with
Python's `random` and writes the problem in the same layout, in this process; midca's
time is the whole command, its start-up (Python, SWI-Prolog, the domain) included.  Each
size is run R times, alternating; medians.

    .venv/bin/python benchmarks/gen.py
    .venv/bin/python benchmarks/gen.py --sizes 1000 100000 --repeats 5
"""
from __future__ import annotations

import argparse
import math
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MIDCA = Path(sys.executable).with_name("midca")


def towers(n: int, rng: random.Random) -> list[list[str]]:
    """A uniformly random state of n blocks, as towers bottom first."""
    logs, log = [], 0.0
    for k in range(1, n + 1):                    # log L(n,k) / L(n,1)
        logs.append(log)
        log += math.log(n - k) - math.log(k * (k + 1)) if k < n else 0.0
    top = max(logs)
    k = rng.choices(range(1, n + 1), weights=[math.exp(x - top) for x in logs])[0]
    blocks = [f"b{i}" for i in range(1, n + 1)]
    rng.shuffle(blocks)
    cuts = sorted(rng.sample(range(1, n), k - 1))
    return [blocks[i:j] for i, j in zip([0] + cuts, cuts + [n])]


def peer(n: int, seed: int) -> str:
    rng = random.Random(seed)
    init = [f"block(b{i})" for i in range(1, n + 1)]
    for t in towers(n, rng):
        init += [f"ontable({t[0]})"] + [f"on({a},{b})" for b, a in zip(t, t[1:])] + [f"clear({t[-1]})"]
    goal = [a for t in towers(n, rng) for a in [f"ontable({t[0]})"] + [f"on({a},{b})" for b, a in zip(t, t[1:])]]
    lines = [f"% A random problem of size {n}, seed {seed}."]
    for name, items in (("init", init + ["handempty"]), ("goal", goal)):
        lines.append(f"{name}([ " + ",\n       ".join(items) + "\n     ]).")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    print(f"{'blocks':>8} {'midca gen (s)':>14} {'Python peer (s)':>16} {'ratio':>7}")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "problem.pl"
        for n in args.sizes:
            ours, theirs = [], []
            for r in range(args.repeats):
                t = time.perf_counter()
                subprocess.run([str(MIDCA), "gen", "blocksworld", "--blocks", str(n), "--seed", str(r),
                                "-o", str(out), "--force"], check=True, capture_output=True)
                ours.append(time.perf_counter() - t)
                t = time.perf_counter()
                (Path(tmp) / "peer.pl").write_text(peer(n, r))
                theirs.append(time.perf_counter() - t)
            a, b = statistics.median(ours), statistics.median(theirs)
            print(f"{n:>8,} {a:>14.2f} {b:>16.2f} {a / b:>6.1f}x", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

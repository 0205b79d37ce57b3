"""`midca gen DOMAIN`: a random problem from the domain's generator."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from midca.errors import UsageError

HELP = "write a random problem of a domain that has a generator (generate/3)"
EXAMPLES = ["midca gen blocksworld --size 1000 --seed 3   # writes blocksworld-1000-s3.pl",
            "midca gen gridworld --size 8 --seed 1 -o - | less"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain")
    p.add_argument("--size", "--blocks", dest="size", type=int, required=True,
                   help="the problem's size, as the domain's generate/3 reads it (the blocks "
                        "world: the number of blocks; the windy grid: its side); --blocks is "
                        "another name for it")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("-o", "--output",
                   help="the file to write, - for standard output (default: DOMAIN-SIZE-sSEED.pl)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")


def run(args: argparse.Namespace) -> int:
    from midca.logic.domain import Domain
    if args.size < 1:
        raise UsageError("--size must be at least 1")
    out = None if args.output == "-" else Path(args.output or f"{args.domain}-{args.size}-s{args.seed}.pl")
    if out and out.exists() and not args.force:
        raise UsageError(f"{out} exists; not overwriting it (use --force)")
    text = Domain.load(args.domain).generate(args.size, args.seed)
    if out:
        out.write_text(text)
        print(f"wrote {out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0

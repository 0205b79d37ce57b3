"""`midca trace FILE`: a saved trace, summarised or filtered.

A trace rotated by `midca run --trace-max-mb` is read whole: its older files FILE.N ...
FILE.1 first, then FILE (`midca.cycle.trace.Trace.read`)."""
from __future__ import annotations

import argparse
import json
from collections import Counter

from midca.cli import table

HELP = ("summarise a trace written by midca run --trace, or show its records (a rotated "
        "trace's older files FILE.N ... FILE.1 first)")
EXAMPLES = ["midca trace run.jsonl", "midca trace run.jsonl --cycle 12 --level meta"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file")
    p.add_argument("--cycle", type=int, help="only this cycle")
    p.add_argument("--phase", help="only this phase (e.g. plan)")
    p.add_argument("--level", choices=["object", "meta"], help="only this level")


def run(args: argparse.Namespace) -> int:
    from midca.cycle.trace import Trace
    trace = Trace.read(args.file)
    records = trace.records
    if args.cycle is None and args.phase is None and args.level is None:
        cycles = {r.cycle for r in records}
        files = f" in {len(trace.files)} files ({', '.join(f.name for f in trace.files)})" \
            if len(trace.files) > 1 else ""
        print(f"{args.file}: {len(records)} records{files}, "
              f"cycles {min(cycles, default=0)}-{max(cycles, default=0)}")
        counts = Counter((r.level, r.phase) for r in records)
        table.show(["level", "phase", "records"],
                   [[level, phase, str(n)] for (level, phase), n in sorted(counts.items())], right=[2])
        return 0
    chosen = [r for r in records
              if (args.cycle is None or r.cycle == args.cycle)
              and (args.phase is None or r.phase == args.phase)
              and (args.level is None or r.level == args.level)]
    for r in chosen:
        print(f"#{r.index} cycle {r.cycle} {r.level} {r.phase}: {json.dumps(r.outputs)}")
    return 0 if chosen else 1

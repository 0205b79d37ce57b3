"""`midca view TRACE`: a saved trace as one self-contained HTML page (`midca.ui.view`)."""
from __future__ import annotations

import argparse

HELP = ("write a trace of midca run --trace as one self-contained HTML page: a timeline of "
        "cycles by phases, the goals, the state drawn, discrepancies with their explanations, "
        "the world's events and the meta level's actions; click a record for its JSON")
EXAMPLES = ["midca view run.jsonl -o run.html",
            "midca view run.jsonl -o run.html --domain gridworld --first-cycle 500 --max-cycles 100"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="the trace (a rotated one is read whole)")
    p.add_argument("-o", "--output", help="the page to write (default: FILE with .html for its suffix)")
    p.add_argument("--domain", help="the run's domain, a name or folder (default: the shipped domain "
                                    "whose replay agrees with the trace)")
    p.add_argument("--problem", help="the run's start problem (default: the domain's problems/start.pl)")
    p.add_argument("--first-cycle", type=int, help="the first cycle the page holds (default: the first)")
    p.add_argument("--max-cycles", type=int, default=200,
                   help="the most cycles the page holds (default 200; the page says when it holds fewer "
                        "than the trace)")
    p.add_argument("--force", action="store_true", help="overwrite the page if it is there")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path
    from midca.ui.view import write_page
    out = args.output or str(Path(args.file).with_suffix(".html"))
    done = write_page(args.file, out, args.domain, args.problem, args.first_cycle, args.max_cycles,
                      args.force)
    w = done["cycles"]
    print(f"{done['out']}: cycles {w['first']}-{w['last']}{' (clipped)' if w['clipped'] else ''}, "
          f"{done['records']} records, {done['bytes'] // 1024} KB; {done['note']}")
    return 0

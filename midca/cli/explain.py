"""`midca explain DOMAIN`: observations explained by abduction, with the goals they call for."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from midca.errors import UsageError

HELP = ("explain observations by abduction over the domain's explanation "
        "patterns, and give the goals the explanations call for")
EXAMPLES = ["midca explain gridworld --expect 'at(c(1,1))' --observe 'not(at(c(1,1)))' 'at(c(2,1))'",
            "midca explain meta --state kb/meta/problems/impasse.pl --observe 'not(plan_found)' --json",
            "midca explain gridworld --history seen.pl --observe trapped",
            "midca explain gridworld -i"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name (or meta) or folder")
    p.add_argument("--state", help="a file whose init/1 is the state before the observations "
                                   "(default: the domain's problems/start.pl, when there is one)")
    p.add_argument("--expect", nargs="+", default=[], metavar="ATOM", help="what was expected")
    p.add_argument("--observe", nargs="+", default=[], metavar="ATOM",
                   help="what was observed (not(Atom) for a negation)")
    p.add_argument("--history", help="a file of earlier discrepancy(Cycle, Expected, Observed) facts, "
                                     "oldest first; each is explained at its own cycle")
    p.add_argument("--all", action="store_true", help="every explanation, not only the best three")
    p.add_argument("--json", action="store_true", help="print JSON for programs")
    p.add_argument("-i", "--interactive", action="store_true",
                   help="an interactive shell (line editing, history, tab completion)")


def run(args: argparse.Namespace) -> int:
    from midca.logic.domain import START, Domain, Problem
    from midca.explain import explain, history
    from midca.explain.text import render
    domain = Domain.load(args.domain)
    if args.state and not Path(args.state).is_file():
        raise UsageError(f"no such state file: {args.state}")
    state_file = Path(args.state) if args.state else domain.folder / START
    state = Problem.load(state_file).init if state_file.is_file() else frozenset()
    earlier = Problem.load(args.history, need_init=False).history if args.history else ()
    bad = domain.bad_literals([*args.expect, *args.observe])
    if bad:
        raise UsageError("\n".join(bad))
    if args.interactive:
        from midca.ui.shell import ExplainShell
        return ExplainShell(domain, state, args.expect, args.observe, earlier).run()
    if not args.observe and not earlier:
        raise UsageError("nothing to explain: give --observe ATOM ... (or --history FILE, or -i)")
    result = explain(domain, history(state, args.expect, args.observe, earlier),
                     limit=1000 if args.all else 10)
    print(json.dumps(result.as_dict()) if args.json
          else "\n".join(render(result, most=None if args.all else 3)))
    return 0 if result.complete else 1

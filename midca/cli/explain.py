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
    p.add_argument("--max-seconds", type=float, default=60.0, metavar="S",
                   help="wall-time limit of the explanation: the domain's rules, grounding the "
                        "patterns and solving (default 60; reached: an error, exit 1)")
    p.add_argument("--max-memory", type=float, default=4.0, metavar="GB",
                   help="how much the process may grow while grounding the patterns "
                        "(default 4 GB, at least 0.1)")
    p.add_argument("--json", action="store_true", help="print JSON for programs")
    p.add_argument("-i", "--interactive", action="store_true",
                   help="an interactive shell (line editing, history, tab completion)")


def run(args: argparse.Namespace) -> int:
    from midca import limits as guard
    from midca.logic.domain import Domain
    seconds = guard.check_seconds("--max-seconds", args.max_seconds)
    memory = guard.check_gigabytes("--max-memory", args.max_memory, least=0.1)
    if args.interactive:                # a shell lasts as long as its user wants
        return _explain(args, Domain.load(args.domain), seconds, memory)
    # the limit covers loading the domain too (its pattern files are ground to check them);
    # the watchdog stops what no limit inside can (a call into clingo's grounder)
    with guard.within(seconds), guard.Watchdog("explain", seconds):
        return _explain(args, Domain.load(args.domain), seconds, memory)


def _explain(args: argparse.Namespace, domain, seconds: float, memory: float) -> int:
    from midca.logic.domain import START, Problem
    from midca.explain import Explainer, history
    from midca.explain.text import render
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
    episodes = history(state, args.expect, args.observe, earlier)
    explainer = Explainer(domain, max(10, len(episodes)), max_seconds=seconds, max_memory_gb=memory)
    result = explainer.explain(episodes, limit=1000 if args.all else 10)   # by the deadline of `within`
    print(json.dumps(result.as_dict()) if args.json
          else "\n".join(render(result, most=None if args.all else 3)))
    return 0 if result.complete else 1

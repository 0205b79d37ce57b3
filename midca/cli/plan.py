"""`midca plan DOMAIN PROBLEM`: a plan for a problem file, checked by simulating it."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from midca.errors import KbError, UsageError

HELP = "plan for a problem file's goal or tasks, and check the plan by simulating it"
EXAMPLES = ["midca plan blocksworld kb/domains/blocksworld/problems/sussman.pl",
            "midca plan gridworld kb/domains/gridworld/problems/start.pl --planner asp --json"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name under kb/domains/ or a folder")
    p.add_argument("problem", help="a problem file: init/1 and goal/1 or tasks/1")
    p.add_argument("--planner", choices=["htn", "asp"], default="htn", help="default: htn")
    p.add_argument("--max-seconds", type=float, default=60.0, help="wall-time limit (default 60)")
    p.add_argument("--max-nodes", type=int, default=2_000_000, help="HTN search-node limit")
    p.add_argument("--max-horizon", type=int, default=40, help="ASP plan-length limit (default 40)")
    p.add_argument("--json", action="store_true", help="print JSON for programs")


def run(args: argparse.Namespace) -> int:
    from midca.logic.domain import Domain, Problem
    from midca.planners import Limits, Plan, Tasks, plan, validate
    domain = Domain.load(args.domain)
    if not Path(args.problem).is_file():
        raise UsageError(f"no such problem file: {args.problem}")
    problem = Problem.load(args.problem)
    if not problem.goal and not problem.tasks:
        raise KbError(f"{args.problem}: the problem has neither goal/1 nor tasks/1")
    target = Tasks(problem.tasks) if problem.tasks else problem.goal
    limits = Limits(args.max_seconds, args.max_nodes, args.max_horizon)
    result = plan(domain, problem.init, target, limits, planner=args.planner)
    found = isinstance(result, Plan)
    valid = validate(domain, problem.init, result.actions, problem.goal) if found else None
    if args.json:
        out = {"status": "plan" if found else "impasse",
               "plan": list(result.actions) if found else None,
               "reason": None if found else result.reason,
               "seconds": round(result.seconds, 6), "planner": args.planner}
        if found:
            out.update(cost=result.cost, valid=valid.ok)
        print(json.dumps(out))
    elif found:
        print(f"{domain.name}: "
              + (f"tasks {', '.join(problem.tasks)}" if problem.tasks else f"goal {', '.join(problem.goal)}"))
        for i, a in enumerate(result.actions, 1):
            print(f"{i:4d}  {a}")
        if valid.ok:
            _draw(domain, problem.init, valid.transition.state)
        check = "checked by simulation" if valid.ok else f"INVALID: {valid.reason}"
        print(f"{len(result)} actions, cost {result.cost:g}, {args.planner} planner, "
              f"{result.seconds:.3f} s; {check}")
    else:
        print(f"impasse ({args.planner} planner, {result.seconds:.3f} s): {result.reason}")
    return 0 if found and valid.ok else 1


def _draw(domain, before, after, most: int = 40) -> None:
    """Draw the state before and after as stacks, when the domain can and the world is small."""
    from midca.ui.show import draw_stacks, side_by_side
    first, last = domain.stacks(before), domain.stacks(after)
    if first is None or last is None or sum(map(len, first)) > most:
        return
    print()
    for line in side_by_side(draw_stacks(first), draw_stacks(last)):
        print("      " + line)
    print()

"""`midca validate DOMAIN PROBLEM PLAN`: is a plan, from midca or anywhere else, a solution?

It checks that each step can be done where it comes (γ over the domain's operators), that
the goal holds at the end, and, for a problem with tasks, that the plan is a decomposition
of the initial task network: the plan's own decomposition where it gives one (IPC 2020's
format), else any: the HTN planner searches for a decomposition whose actions are exactly
the plan's (bounded by the plan's length, so a left recursion cannot run away)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from midca.errors import UsageError

HELP = "check a plan (midca's JSON, IPC 2020's format, or one step a line) against a problem"
EXAMPLES = ["midca validate blocksworld kb/domains/blocksworld/problems/sussman.pl plan.txt",
            "midca validate domain.hddl p01.hddl p01.plan --json"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name under kb/domains/, a folder, or an HDDL/PDDL domain file")
    p.add_argument("problem", help="a problem file: midca's, HDDL or PDDL")
    p.add_argument("plan", help="the plan: midca's JSON, IPC 2020's format (==> ... <==), or one step a "
                                "line, name(arg,...) or (name arg ...)")
    p.add_argument("--max-seconds", type=float, default=60.0,
                   help="wall-time limit of the search for a decomposition (default 60)")
    p.add_argument("--max-stack", type=float, default=1.0, metavar="GB",
                   help="the Prolog stacks of that search (default 1 GB)")
    p.add_argument("--json", action="store_true", help="print JSON for programs")


def run(args: argparse.Namespace) -> int:
    from midca.cli.plan import open_problem
    from midca.lang import ipc
    from midca.planners import Limits, Plan, Tasks, htn, validate
    if not (args.max_seconds > 0 and args.max_stack > 0):
        raise UsageError("--max-seconds and --max-stack must be above 0")
    if not Path(args.plan).is_file():
        raise UsageError(f"no such plan file: {args.plan}")
    domain, problem, names, _ = open_problem(args.domain, args.problem)
    read = ipc.read_plan(Path(args.plan).read_text(errors="replace"), names, args.plan)
    verdict = {"valid": False, "actions": len(read.actions), "format": read.format,
               "executable": False, "goal": None, "decomposition": None, "reason": ""}
    check = validate(domain, problem.init, read.actions, problem.goal)
    verdict["executable"] = check.transition.ok
    if not check.transition.ok:
        t = check.transition
        verdict.update(step=t.failed_step, reason=f"step {t.failed_step}, "
                       f"{ipc.source_text(t.failed_action, names)}: {t.reason}")
    else:
        verdict["goal"] = not check.unmet
        if check.unmet:
            verdict["reason"] = "the goal does not hold at the end: " + ", ".join(check.unmet)
        elif problem.tasks:
            found = htn.plan(domain, problem.init, Tasks(problem.tasks, goal=problem.goal),
                             Limits(max_seconds=args.max_seconds, max_nodes=10**9,
                                    max_stack_gb=args.max_stack), follow=read.actions,
                             tree=read.decomposition)
            verdict["decomposition"] = isinstance(found, Plan)
            if not isinstance(found, Plan):
                verdict["reason"] = ("undecided: " if found.timed_out else
                                     "not a decomposition of the initial task network: ") + found.reason
        verdict["valid"] = verdict["goal"] and verdict["decomposition"] is not False
    if args.json:
        print(json.dumps(verdict))
    elif verdict["valid"]:
        what = ["executable", "the goal holds" if problem.goal else "no goal to reach"]
        if problem.tasks:
            what.append("a decomposition of the initial tasks")
        print(f"valid: {len(read.actions)} actions; " + ", ".join(what))
    else:
        print(f"invalid: {verdict['reason']}")
    return 0 if verdict["valid"] else 1

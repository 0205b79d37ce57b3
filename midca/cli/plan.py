"""`midca plan DOMAIN PROBLEM`: a plan for a problem file, checked by simulating it.

DOMAIN and PROBLEM are midca's own (a domain folder or name, a problem file) or HDDL/PDDL
files, which are translated first (`midca.lang`); a plan is then printed in the source's
names."""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from midca.errors import KbError, UsageError

HELP = "plan for a problem's goal or tasks (midca's files, HDDL or PDDL), and check the plan by simulating it"
EXAMPLES = ["midca plan blocksworld kb/domains/blocksworld/problems/sussman.pl",
            "midca plan gridworld kb/domains/gridworld/problems/start.pl --planner asp --json",
            "midca plan domain.hddl p01.hddl --format ipc",
            "midca plan domain.pddl problem.pddl"]
FORMATS = ("text", "json", "ipc")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name under kb/domains/, a folder, or an HDDL/PDDL domain file")
    p.add_argument("problem", help="a problem file: midca's (init/1 and goal/1 or tasks/1), HDDL or PDDL")
    p.add_argument("--planner", choices=["htn", "asp"],
                   help="default: htn, or asp for a PDDL domain (it has no methods)")
    p.add_argument("--max-seconds", type=float, default=60.0, metavar="S",
                   help="wall-time limit of planning and checking the plan, the domain's axioms, "
                        "grounding and the search included (default 60; reached: an impasse, exit 1)")
    p.add_argument("--max-nodes", type=int, default=2_000_000, metavar="N",
                   help="HTN search-node limit (default 2,000,000)")
    p.add_argument("--max-stack", type=float, default=1.0, metavar="GB",
                   help="the HTN search's Prolog stacks (default 1 GB, at least 0.001)")
    p.add_argument("--max-memory", type=float, default=4.0, metavar="GB",
                   help="how much the process may grow while planning, either planner, clingo "
                        "included (default 4 GB, at least 0.1)")
    p.add_argument("--max-horizon", type=int, default=40, metavar="N",
                   help="ASP plan-length limit (default 40, 0 or more)")
    p.add_argument("--format", choices=FORMATS, default="text",
                   help="text (default), json (for programs), or ipc: IPC 2020's plan format with "
                        "the decomposition, for the competition's verifier")
    p.add_argument("--json", action="store_true", help="the same as --format json")


def open_problem(domain_arg: str, problem_arg: str):
    """(Domain, Problem, names, language) for a midca domain and problem file, or for HDDL or
    PDDL files translated on the way (`names` maps the source's names to midca's)."""
    from midca.logic.domain import Domain, Problem
    from midca.lang.ipc import SAME
    if not Path(problem_arg).is_file():
        raise UsageError(f"no such problem file: {problem_arg}")
    domain_path = Path(domain_arg)
    if domain_path.is_file():
        from midca import lang
        if not lang.is_source(domain_path):
            raise UsageError(f"{domain_arg}: a domain is a folder, a name under kb/domains/, "
                             "or an HDDL/PDDL file (.hddl, .pddl)")
        domain, problem, names = lang.load(domain_path, problem_arg)
        return domain, problem, names, "pddl" if domain_path.suffix.lower() == ".pddl" else "hddl"
    domain = Domain.load(domain_arg)
    problem = Problem.load(problem_arg)
    domain.check_types(problem)
    return domain, problem, SAME, "midca"


def run(args: argparse.Namespace) -> int:
    from midca import limits as guard
    from midca.lang import ipc
    from midca.planners import MIN_MEMORY_GB, MIN_STACK_GB, Limits, Plan, Tasks, plan, validate
    if args.json:
        args.format = "json"
    seconds = guard.check_seconds("--max-seconds", args.max_seconds)
    limits = Limits(seconds, guard.check_count("--max-nodes", args.max_nodes),
                    guard.check_count("--max-horizon", args.max_horizon, least=0),
                    guard.check_gigabytes("--max-stack", args.max_stack, least=MIN_STACK_GB),
                    guard.check_gigabytes("--max-memory", args.max_memory, least=MIN_MEMORY_GB))
    domain, problem, names, language = open_problem(args.domain, args.problem)
    if not problem.goal and not problem.tasks:
        raise KbError(f"{args.problem}: the problem has neither a goal nor tasks")
    planner = args.planner or ("asp" if language == "pddl" else "htn")
    target = Tasks(problem.tasks, goal=problem.goal) if problem.tasks else problem.goal
    # the limit covers planning and checking; the watchdog stops what no limit inside can (a
    # call into clingo's grounder that outlives the deadline)
    deadline = time.monotonic() + seconds
    with guard.Watchdog("plan", seconds):
        result = plan(domain, problem.init, target, limits, planner=planner,
                      decomposition=args.format == "ipc")
        found = isinstance(result, Plan)
        checking = time.perf_counter()
        valid, unchecked = None, None
        if found:
            try:
                valid = validate(domain, problem.init, result.actions, problem.goal,
                                 max_seconds=deadline - time.monotonic())
            except guard.LimitReached as e:
                unchecked = str(e)
        checked = time.perf_counter() - checking
    shown = ipc.source_texts(result.actions, names) if found else []
    if args.format == "json":
        out = {"status": "plan" if found else "impasse",
               "plan": shown if found else None,
               "reason": None if found else result.reason,
               "seconds": round(result.seconds, 6), "planner": planner}
        if found:
            out.update(cost=result.cost, valid=valid.ok if valid else None, check_seconds=round(checked, 6))
            if unchecked:
                out["reason"] = unchecked
        print(json.dumps(out))
    elif args.format == "ipc":
        if found:
            print(ipc.write(result.actions, result.decomposition, names), end="")
        else:
            print(f"; impasse ({planner} planner, {result.seconds:.3f} s): {result.reason}")
    elif found:
        print(f"{domain.name}: "
              + (f"tasks {', '.join(problem.tasks)}" if problem.tasks else f"goal {', '.join(problem.goal)}"))
        for i, a in enumerate(shown, 1):
            print(f"{i:4d}  {a}")
        if valid and valid.ok and language == "midca":
            _draw(domain, problem.init, valid.transition.state)
        check = (f"NOT CHECKED: {unchecked}" if unchecked else
                 "checked by simulation" if valid.ok else f"INVALID: {valid.reason}")
        print(f"{len(result)} actions, cost {result.cost:g}, {planner} planner, "
              f"{result.seconds:.3f} s; {check}")
    else:
        print(f"impasse ({planner} planner, {result.seconds:.3f} s): {result.reason}")
    return 0 if found and valid and valid.ok else 1


def _draw(domain, before, after, most: int = 40) -> None:
    """Draw the state before and after as stacks, when the domain can and the world is small."""
    from midca.ui.show import draw_stacks, side_by_side
    if len(before) > 100 * most:        # no world of `most` pieces has so many atoms: do not
        return                          # make the stacks of a large one only to throw them away
    first, last = domain.stacks(before), domain.stacks(after)
    if first is None or last is None or sum(map(len, first)) > most:
        return
    print()
    for line in side_by_side(draw_stacks(first), draw_stacks(last)):
        print("      " + line)
    print()

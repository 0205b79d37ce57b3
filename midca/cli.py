"""The `midca` command line: one verb per job, output for people or (--json) for programs.

Exit codes: 0 success, 1 the job failed (an impasse, errors in a file), 2 bad usage.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing
import os
import sys
import time
from pathlib import Path

from midca import __version__
from midca.errors import KbError, MidcaError, UsageError, shown_path
from midca.prolog import PrologUnavailable


def _examples(*lines: str) -> str:
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="midca",
        description="midca: a goal-reasoning agent with a metacognitive level, "
                    "over knowledge bases in SWI-Prolog and ASP.",
        epilog=_examples("midca run", "midca plan blocksworld problem.pl --planner asp",
                         "midca explain arsonist --observe 'not(clear(c))'",
                         "midca check kb/domains/arsonist", "midca doctor"),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"midca {__version__}")
    verbs = p.add_subparsers(dest="verb", metavar="VERB")

    def verb(name, help, examples):
        return verbs.add_parser(name, help=help, description=help, epilog=_examples(*examples),
                                formatter_class=argparse.RawDescriptionHelpFormatter)

    run = verb("run", "run the agent: the arsonist experiment of MIDCA 1.3 by default "
                      "(gda goals, fire probability 0.3, 75 cycles, seed 0)",
               ["midca run", "midca run --strategy exogenous --fire-prob 0.5 --seed 3 --json",
                "midca run --scenario broken-planner", "midca run --trace run.jsonl"])
    _agent_options(run)
    run.add_argument("--trace", metavar="FILE", help="write the trace as JSON lines to FILE")
    run.add_argument("--force", action="store_true", help="overwrite the trace file")
    run.add_argument("--json", action="store_true", help="print the summary as JSON")

    console = verb("console", "step the agent a phase at a time and look into its memory, "
                              "trace and goals",
                   ["midca console", "midca console --strategy statistical --fire-prob 0.5",
                    "midca console --robot sim --gui"])
    _agent_options(console)

    tr = verb("trace", "summarise a trace written by midca run --trace, or show its records",
              ["midca trace run.jsonl", "midca trace run.jsonl --cycle 12 --level meta"])
    tr.add_argument("file")
    tr.add_argument("--cycle", type=int, help="only this cycle")
    tr.add_argument("--phase", help="only this phase (e.g. plan)")
    tr.add_argument("--level", choices=["object", "meta"], help="only this level")

    robot = verb("robot", "run the simulated Baxter as a ROS 2 node of its own (topics in "
                          "robot/README.md); it stops by itself after --max-seconds",
                 ["midca robot sim", "midca robot sim --gui --model full",
                  "midca robot sim --fail-skill grasp --pose-noise 0.003 --max-seconds 120"])
    robot.add_argument("what", choices=["sim"], help="sim: the simulated Baxter in PyBullet")
    from midca.robot import launch
    robot.add_argument("--domain", default="arsonist", help="whose start state to lay out (default: arsonist)")
    robot.add_argument("--seed", type=int, default=0, help="for the layout and the faults (default 0)")
    robot.add_argument("--max-seconds", type=float, default=600.0, help="wall time to run (default 600)")
    launch.add_arguments(robot)

    exp = verb("experiment", "run an experiment of the paper: `fire` is Figure 4, score against "
                             "fire probability (0 to 0.9) for each strategy",
               ["midca experiment fire", "midca experiment fire --seeds 3 --jobs 2 --out results/"])
    exp.add_argument("name", choices=["fire"], help="the experiment (fire)")
    exp.add_argument("--seeds", type=int, default=10, help="runs per cell (default 10)")
    exp.add_argument("--jobs", type=int, default=multiprocessing.cpu_count(),
                     help="worker processes (default: one per core)")
    exp.add_argument("--cycles", type=int, default=75, help="cycles a run (default 75)")
    exp.add_argument("--no-meta", action="store_true", help="run without the meta level")
    exp.add_argument("--out", default="fire-experiment", help="folder for runs.csv and figure4.png "
                                                              "(default: fire-experiment/)")

    plan = verb("plan", "plan for a problem file's goal or tasks, and check the plan by simulating it",
                ["midca plan blocksworld kb/domains/blocksworld/problems/sussman.pl",
                 "midca plan arsonist kb/domains/arsonist/problems/start.pl --planner asp --json"])
    plan.add_argument("domain", help="a domain name under kb/domains/ or a folder")
    plan.add_argument("problem", help="a problem file: init/1 and goal/1 or tasks/1")
    _planner_options(plan)

    check = verb("check", "lint a domain: syntax, undefined predicates, unknown tasks, "
                          "unbound effect variables, unsafe ASP rules",
                 ["midca check kb/domains/blocksworld", "midca check my_domain/"])
    check.add_argument("domain", help="a domain folder (or a name under kb/domains/)")

    ex = verb("explain", "explain observations by abduction over the domain's explanation "
                         "patterns, and give the goals the explanations call for",
              ["midca explain arsonist --state kb/domains/arsonist/problems/start.pl "
               "--expect 'clear(c)' --observe 'not(clear(c))'",
               "midca explain meta --state kb/meta/problems/impasse.pl --observe 'not(plan_found)' --json",
               "midca explain arsonist -i"])
    ex.add_argument("domain", help="a domain name (or meta) or folder")
    ex.add_argument("--state", help="a file whose init/1 is the state before the observations "
                                    "(default: the domain's problems/start.pl, when there is one)")
    ex.add_argument("--expect", nargs="+", default=[], metavar="ATOM", help="what was expected")
    ex.add_argument("--observe", nargs="+", default=[], metavar="ATOM",
                    help="what was observed (not(Atom) for a negation)")
    ex.add_argument("--history", help="a file of earlier discrepancy(Expected, Observed) facts, oldest first")
    ex.add_argument("--all", action="store_true", help="every explanation, not only the best three")
    ex.add_argument("--json", action="store_true", help="print JSON for programs")
    ex.add_argument("-i", "--interactive", action="store_true",
                    help="an interactive shell (line editing, history, tab completion)")

    learn = verb("learn", "learn goal-formulation rules from a domain's labelled examples "
                          "(examples/*.pl) and write them to its learned.pl",
                 ["midca learn arsonist"])
    learn.add_argument("domain", help="a domain name or folder")

    gen = verb("gen", "write a random problem of a domain that has a generator (generate/3)",
               ["midca gen blocksworld --blocks 1000 --seed 3   # writes blocksworld-1000-s3.pl",
                "midca gen blocksworld --blocks 20 -o - | less"])
    gen.add_argument("domain")
    gen.add_argument("--blocks", "--size", dest="size", type=int, required=True,
                     help="the problem's size (for the blocks world: the number of blocks)")
    gen.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    gen.add_argument("-o", "--output",
                     help="the file to write, - for standard output (default: DOMAIN-SIZE-sSEED.pl)")
    gen.add_argument("--force", action="store_true", help="overwrite an existing output file")

    verb("doctor", "check that every part midca needs is installed and works",
         ["midca doctor"])
    return p


def _agent_options(p: argparse.ArgumentParser) -> None:
    from midca.robot import launch
    p.add_argument("--domain", "--scenario", dest="domain", metavar="NAME", default="arsonist",
                   help="the domain: a name under kb/domains/ or kb/scenarios/ (such as "
                        "broken-planner), or a folder (default: arsonist); --scenario is "
                        "another name for this option")
    p.add_argument("--strategy", default="gda", choices=["exogenous", "statistical", "gda"],
                   help="how the agent formulates goals (default: gda)")
    p.add_argument("--fire-prob", type=float, default=0.3, help="fire probability a cycle (default 0.3)")
    p.add_argument("--cycles", type=int, default=75, help="cycles to run (default 75)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--planner", choices=["htn", "asp"], default="htn", help="the planner to start with")
    p.add_argument("--no-meta", action="store_true", help="run without the meta level")
    p.add_argument("--robot", choices=["sim", "ros"],
                   help="act through a robot node: sim starts `midca robot sim` (and stops it), "
                        "ros connects to one already running")
    launch.add_arguments(p, "with --robot sim: ")


def _robot(args, node_seconds: float):
    """With --robot, the (bus, alive) context of the robot node, which lives at most
    `node_seconds` when it is started here."""
    from midca.domain import resolve_domain
    from midca.robot.launch import NodeOptions, connect
    if args.robot == "ros":
        return connect()
    options = NodeOptions.from_args(args, domain=str(resolve_domain(args.domain)),
                                    max_seconds=node_seconds)
    options.check()
    return connect(options)


def _agent(args, trace_out=None, robot=None):
    from midca.agent import Agent
    if not 0 <= args.fire_prob <= 1:
        raise UsageError("--fire-prob must be between 0 and 1")
    if args.cycles < 1:
        raise UsageError("--cycles must be at least 1")
    if robot is None:
        return Agent.for_scenario(args.domain, args.strategy, args.fire_prob,
                                  args.seed, not args.no_meta, trace_out, args.planner)
    from midca.domain import Domain, Problem, resolve_domain
    from midca.robot.world import RobotWorld
    folder = resolve_domain(args.domain)
    domain = Domain.load(folder)
    bus, alive = robot
    world = RobotWorld(domain, Problem.load(folder / "problems" / "start.pl").init, bus)
    world.wait_ready(alive=alive)
    return Agent(domain, world, args.strategy, not args.no_meta, args.planner, trace_out)


def _planner_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--planner", choices=["htn", "asp"], default="htn", help="default: htn")
    p.add_argument("--max-seconds", type=float, default=60.0, help="wall-time limit (default 60)")
    p.add_argument("--max-nodes", type=int, default=2_000_000, help="HTN search-node limit")
    p.add_argument("--max-horizon", type=int, default=40, help="ASP plan-length limit (default 40)")
    p.add_argument("--json", action="store_true", help="print JSON for programs")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return 2
    try:
        return COMMANDS[args.verb](args)
    except KbError as e:               # its findings name the file and line
        print(e, file=sys.stderr)
        return e.exit_code
    except MidcaError as e:
        print(f"midca {args.verb}: {e}", file=sys.stderr)
        return e.exit_code
    except PrologUnavailable as e:
        print(f"midca: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("midca: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:            # the reader went away (| head): not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as e:             # a bug in midca: one line, the traceback on request
        if os.environ.get("MIDCA_DEBUG"):
            raise
        print(f"midca {args.verb}: internal error: {e.__class__.__name__}: {e} "
              "(set MIDCA_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


# --- verbs ------------------------------------------------------------------

def cmd_run(args) -> int:
    trace_path = Path(args.trace) if args.trace else None
    if trace_path and trace_path.exists() and not args.force:
        raise UsageError(f"{trace_path} exists; not overwriting it (use --force)")
    from midca.robot.world import RobotLost
    agent = None
    try:
        with (trace_path.open("w") if trace_path else contextlib.nullcontext()) as out, \
                (_robot(args, 60 + 10 * args.cycles) if args.robot else contextlib.nullcontext()) as robot:
            agent = _agent(args, out, robot)
            summary = agent.run(args.cycles)
    except RobotLost as e:
        print(f"midca run: {e}" + (f"; stopped at cycle {agent.cycle}" if agent else "")
              + (f", trace saved in {trace_path}" if trace_path and agent else ""), file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"{args.domain}: {summary['cycles']} cycles, strategy {summary['strategy']}, "
          f"fire probability {args.fire_prob:g}, seed {args.seed}, "
          f"meta level {'on' if summary['meta'] else 'off'}")
    print(f"score {summary['score']}   towers {summary['towers']}   fires {summary['fires']}   "
          f"actions {summary['actions']}")
    print("goals:")
    for g in summary["goals"]:
        print(f"  cycle {g['cycle']:>3}  {g['op']:<9} {', '.join(g['goal'])}   ({g['reason']})")
    if summary["meta_actions"]:
        print("meta actions:")
        for m in summary["meta_actions"]:
            print(f"  cycle {m['cycle']:>3}  {m['action']}   for {', '.join(m['for'])}")
    else:
        print("meta actions: none")
    if trace_path:
        print(f"trace: {trace_path} ({agent.trace.count} records)", file=sys.stderr)
    return 0


CONSOLE_NODE_SECONDS = 3600      # a console on the robot may sit idle; the node still stops


def cmd_console(args) -> int:
    from midca.ui.console import Console
    from midca.robot.world import RobotLost
    try:
        with (_robot(args, CONSOLE_NODE_SECONDS) if args.robot else contextlib.nullcontext()) as robot:
            return Console(_agent(args, robot=robot)).run()
    except RobotLost as e:
        print(f"midca console: {e}", file=sys.stderr)
        return 1


def cmd_trace(args) -> int:
    from midca.trace import Trace
    records = Trace.read(args.file).records
    chosen = [r for r in records
              if (args.cycle is None or r.cycle == args.cycle)
              and (args.phase is None or r.phase == args.phase)
              and (args.level is None or r.level == args.level)]
    if args.cycle is None and args.phase is None and args.level is None:
        from collections import Counter
        cycles = {r.cycle for r in records}
        print(f"{args.file}: {len(records)} records, cycles {min(cycles, default=0)}-{max(cycles, default=0)}")
        for (level, phase), n in sorted(Counter((r.level, r.phase) for r in records).items()):
            print(f"  {level:<7} {phase:<10} {n:>6}")
        return 0
    for r in chosen:
        print(f"#{r.index} cycle {r.cycle} {r.level} {r.phase}: {json.dumps(r.outputs)}")
    return 0 if chosen else 1


def cmd_robot(args) -> int:
    from midca.robot import launch
    options = launch.NodeOptions.from_args(args)
    options.check()
    return launch.run_node(options)


def cmd_experiment(args) -> int:
    from midca import experiment
    if args.seeds < 1 or args.jobs < 1 or args.cycles < 1:
        raise UsageError("--seeds, --jobs and --cycles must be at least 1")
    out = Path(args.out)
    csv_path, png_path = out / "runs.csv", out / "figure4.png"
    for p in (csv_path, png_path):
        if p.exists():
            raise UsageError(f"{p} exists; not overwriting it (choose another --out)")
    out.mkdir(parents=True, exist_ok=True)
    total = len(experiment.PROBABILITIES) * len(experiment.STRATEGIES) * args.seeds
    started = time.perf_counter()
    if sys.stderr.isatty():
        from rich.progress import Progress
        with Progress(transient=True) as bar:
            task = bar.add_task("runs", total=total)
            results = experiment.run_grid(args.seeds, args.jobs, args.cycles, not args.no_meta,
                                          lambda done, _: bar.update(task, completed=done))
    else:
        def report(done, all_):
            if done % max(1, all_ // 10) == 0 or done == all_:
                print(f"{done}/{all_} runs", file=sys.stderr, flush=True)
        results = experiment.run_grid(args.seeds, args.jobs, args.cycles, not args.no_meta, report)
    seconds = time.perf_counter() - started
    cells = experiment.table(results)
    experiment.write_csv(results, csv_path)
    experiment.plot(cells, png_path, args.cycles)
    print(f"mean score ± sd over {args.seeds} seeds, {args.cycles} cycles, by fire probability")
    print("\n".join(experiment.format_table(cells)))
    print(f"{total} runs in {seconds:.1f} s on {args.jobs} processes; wrote {csv_path} and {png_path}")
    return 0


def cmd_plan(args) -> int:
    from midca.domain import Domain, Problem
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
    valid = None
    if isinstance(result, Plan):
        valid = validate(domain, problem.init, result.actions, problem.goal)
    if args.json:
        out = {"status": "plan" if isinstance(result, Plan) else "impasse",
               "plan": list(result.actions) if isinstance(result, Plan) else None,
               "reason": None if isinstance(result, Plan) else result.reason,
               "seconds": round(result.seconds, 6), "planner": args.planner}
        if valid is not None:
            out.update(cost=result.cost, valid=valid.ok)
        print(json.dumps(out))
    elif isinstance(result, Plan):
        print(f"{domain.name}: {'tasks ' + ', '.join(problem.tasks) if problem.tasks else 'goal ' + ', '.join(problem.goal)}")
        for i, a in enumerate(result.actions, 1):
            print(f"{i:4d}  {a}")
        if valid.ok:
            _draw(domain, problem.init, valid.transition.state)
        check = "checked by simulation" if valid.ok else f"INVALID: {valid.reason}"
        print(f"{len(result)} actions, cost {result.cost:g}, {args.planner} planner, "
              f"{result.seconds:.3f} s; {check}")
    else:
        print(f"impasse ({args.planner} planner, {result.seconds:.3f} s): {result.reason}")
    if valid is not None and not valid.ok:
        return 1
    return 0 if isinstance(result, Plan) else 1


def _draw(domain, before, after, most: int = 40) -> None:
    """Draw the state before and after as towers, when the domain can and the world is small."""
    from midca.ui.show import draw_towers, side_by_side
    first, last = domain.towers(before), domain.towers(after)
    if first is None or last is None or sum(map(len, first)) > most:
        return
    print()
    for line in side_by_side(draw_towers(first), draw_towers(last)):
        print("      " + line)
    print()


def cmd_check(args) -> int:
    from midca.domain import Domain
    domain = Domain.load(args.domain, strict=False)
    for f in domain.findings:
        print(f)
    errors, warnings = len(domain.errors), len(domain.findings) - len(domain.errors)
    where = shown_path(str(domain.folder))
    summary = f"{where}: {errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}"
    print(summary if domain.findings else f"{where}: clean", file=sys.stderr)
    return 1 if errors else 0


def cmd_explain(args) -> int:
    from midca.domain import Domain, Problem, resolve_domain
    from midca.explain import explain
    from midca.explain.text import render
    domain = Domain.load(args.domain)
    state_file = args.state or (resolve_domain(args.domain) / "problems" / "start.pl")
    if args.state and not Path(args.state).is_file():
        raise UsageError(f"no such state file: {args.state}")
    state = Problem.load(state_file).init if Path(state_file).is_file() else frozenset()
    history = Problem.load(args.history, need_init=False).history if args.history else ()
    bad = domain.bad_literals([*args.expect, *args.observe])
    if bad:
        raise UsageError("\n".join(bad))
    if args.interactive:
        from midca.ui.shell import ExplainShell
        return ExplainShell(domain, state, args.expect, args.observe, history).run()
    if not args.observe and not history:
        raise UsageError("nothing to explain: give --observe ATOM ... (or --history FILE, or -i)")
    result = explain(domain, state, args.expect, args.observe, history, limit=1000 if args.all else 10)
    if args.json:
        print(json.dumps(result.as_dict()))
    else:
        print("\n".join(render(result, most=None if args.all else 3)))
    return 0 if result else 1


def cmd_learn(args) -> int:
    from midca.domain import resolve_domain
    from midca.learn import write_rules
    out, rules = write_rules(resolve_domain(args.domain))
    for r in rules:
        print(r)
    print(f"wrote {shown_path(str(out))}: {len(rules)} rule{'s' * (len(rules) != 1)}", file=sys.stderr)
    return 0 if rules else 1


def cmd_gen(args) -> int:
    from midca.domain import Domain
    if args.size < 1:
        raise UsageError("--blocks must be at least 1")
    out = None if args.output == "-" else Path(args.output or f"{args.domain}-{args.size}-s{args.seed}.pl")
    if out and out.exists() and not args.force:
        raise UsageError(f"{out} exists; not overwriting it (use --force)")
    domain = Domain.load(args.domain)
    text = domain.generate(args.size, args.seed)
    if out:
        out.write_text(text)
        print(f"wrote {out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def cmd_doctor(args) -> int:
    from midca.doctor import report
    ok = True
    for name, version, fix in report():
        if fix:
            ok = False
            print(f"  {name:<12} MISSING  {fix}")
        else:
            print(f"  {name:<12} {version}")
    print("all required parts work" if ok else "some parts are missing: see above", file=sys.stderr)
    return 0 if ok else 1


COMMANDS = {"run": cmd_run, "robot": cmd_robot, "console": cmd_console, "trace": cmd_trace, "experiment": cmd_experiment, "plan": cmd_plan, "check": cmd_check, "explain": cmd_explain,
            "learn": cmd_learn, "gen": cmd_gen, "doctor": cmd_doctor}

if __name__ == "__main__":
    sys.exit(main())

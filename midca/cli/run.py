"""`midca run`: run the agent for some cycles and print what it did.

The agent's options live here, for `midca console` too; with `--robot` the agent acts
through a robot node (`midca.robot.launch`).
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from pathlib import Path

from midca.errors import MidcaError, UsageError

HELP = ("run the agent on a domain, in its built-in world or on a robot: by default the "
        "paper's house-building experiment (kb/defaults.pl), 75 cycles, seed 0")
EXAMPLES = ["midca run", "midca run --domain gridworld --set wind_probability=0.5 --seed 3 --json",
            "midca run --strategy exogenous --set patience=40",
            "midca run --domain broken-planner", "midca run --domain my_domain/ --problem my_domain/problems/big.pl",
            "midca run --trace run.jsonl",
            "midca run --cycles 1000000 --trace run.jsonl --trace-max-mb 100 --trace-keep 2",
            "midca run --domain blocksworld --max-seconds 2 --max-nodes 100000"]
TRACE_KEEP = 4           # older files a rotated trace keeps by default
PLAN_SECONDS = 10.0      # the Plan phase's time limit when --max-seconds is not given


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_agent_arguments(p)
    p.add_argument("--trace", metavar="FILE", help="write the trace as JSON lines to FILE")
    p.add_argument("--trace-max-mb", type=float, metavar="MB",
                   help="with --trace: when FILE would pass MB megabytes, rename it FILE.1 (FILE.1 "
                        "becoming FILE.2, and so on) and go on in a new FILE (default: no limit)")
    p.add_argument("--trace-keep", type=int, metavar="N",
                   help=f"with --trace-max-mb: how many older files to keep, FILE.1 to FILE.N; "
                        f"the oldest goes (default {TRACE_KEEP})")
    p.add_argument("--force", action="store_true",
                   help="overwrite the trace file (and, with --trace-max-mb, delete its older files)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    check_agent_options(args)
    check_trace_options(args)
    trace_path = Path(args.trace) if args.trace else None
    from midca.cycle.trace import TraceFile
    from midca.robot.world import RobotLost
    agent = out = None
    try:
        with (TraceFile(trace_path, args.trace_max_mb, args.trace_keep, args.force) if trace_path
              else contextlib.nullcontext()) as out, \
                robot_node(args, 60 + 10 * args.cycles) as robot:
            agent = make_agent(args, out, robot)
            summary = agent.run(args.cycles)
    except RobotLost as e:
        raise MidcaError(f"{e}" + (f"; stopped at cycle {agent.cycle}" if agent else "")
                         + (f", trace saved in {trace_path}" if trace_path and agent else "")) from None
    print(json.dumps(summary) if args.json else "\n".join(for_people(summary, args)))
    if trace_path and not args.json:
        print(f"trace: {trace_described(out, agent.trace.count)}", file=sys.stderr)
    return 0


def check_trace_options(args: argparse.Namespace) -> None:
    """Refuse trace options out of range, or given without the one they go with."""
    if args.trace_max_mb is not None:
        if not args.trace:
            raise UsageError("--trace-max-mb needs --trace FILE")
        if not (math.isfinite(args.trace_max_mb) and args.trace_max_mb > 0):
            raise UsageError("--trace-max-mb must be a number of megabytes above 0")
    if args.trace_keep is not None:
        if args.trace_max_mb is None:
            raise UsageError("--trace-keep needs --trace-max-mb (without it the trace is one file)")
        if args.trace_keep < 0:
            raise UsageError("--trace-keep must be 0 or more")
    else:
        args.trace_keep = TRACE_KEEP


def trace_described(out, records: int) -> str:
    """Where the trace is, for people: its file, and the older ones of a rotated trace."""
    older = out.files()[:-1]
    if not older:
        return f"{out.path} ({records} records)"
    dropped = f"; the oldest of {out.rotations} went" if out.rotations > len(older) else ""
    return (f"{out.path} and {len(older)} older file{'s' if len(older) > 1 else ''} "
            f"{older[-1].name}{f' to {older[0].name}' if len(older) > 1 else ''} "
            f"({records} records written{dropped}; midca trace {out.path} reads them in order)")


def for_people(summary: dict, args: argparse.Namespace) -> list[str]:
    from midca.ui.console import counts
    settings = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in summary["parameters"].items())
    lines = [f"{summary['domain']}: {summary['cycles']} cycles, strategy {summary['strategy']}, "
             f"seed {args.seed}, meta level {'on' if summary['meta'] else 'off'}",
             f"parameters: {settings or 'none'}",
             f"{counts(summary)}, actions {summary['actions']}",
             "goals:"]
    if summary["left_out"]["goals"]:
        lines.append(f"  (the last {len(summary['goals'])}; {summary['left_out']['goals']} earlier not kept)")
    lines += [f"  cycle {g['cycle']:>3}  {g['op']:<9} {', '.join(g['goal'])}   ({g['reason']})"
              for g in summary["goals"]]
    lines += ["meta actions:"] if summary["meta_actions"] else ["meta actions: none"]
    lines += [f"  cycle {m['cycle']:>3}  {m['action']}   for {', '.join(m['for'])}"
              for m in summary["meta_actions"]]
    if summary["unexplained"]:
        lines.append("unexplained (set aside by the meta level):")
        lines += [f"  cycle {c:>3}  {literal}" for c, literal in summary["unexplained"]]
    return lines


# --- the agent, for run and console -------------------------------------------

def add_agent_arguments(p: argparse.ArgumentParser) -> None:
    from midca.robot import launch
    p.add_argument("--domain", "--scenario", dest="domain", metavar="NAME",
                   help="the domain: a name under kb/domains/ or kb/scenarios/ (such as "
                        "broken-planner), or a folder (default: the one kb/defaults.pl names); "
                        "--scenario is another name for this option")
    p.add_argument("--problem", metavar="FILE",
                   help="the problem to start from: its init/1 is the world's start state, its "
                        "goal/1 the exogenous goal when the domain schedules none (default: the "
                        "domain's problems/start.pl)")
    p.add_argument("--strategy", help="where goals come from: exogenous, statistical, gda or a "
                                      "strategy the domain declares (default: the domain's, else gda)")
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="NAME=VALUE",
                   help="set a parameter of the domain or of the meta level (repeatable); an "\
                        "unknown name is refused with the list of known ones")
    p.add_argument("--cycles", type=int, default=75, help="cycles to run (default 75)")
    p.add_argument("--seed", type=int, default=0, help="random seed, 0 or more (default 0)")
    p.add_argument("--planner", choices=["htn", "asp"], default="htn", help="the planner to start with")
    p.add_argument("--max-seconds", type=float, metavar="SECONDS",
                   help=f"the Plan phase's wall-time limit a plan (default {PLAN_SECONDS:g})")
    p.add_argument("--max-nodes", type=int, help="HTN search-node limit a plan (default 2000000)")
    p.add_argument("--max-stack", type=float, metavar="GB",
                   help="the HTN search's Prolog stacks (default 1 GB)")
    p.add_argument("--max-horizon", type=int, help="ASP plan-length limit (default 40)")
    p.add_argument("--no-meta", action="store_true", help="run without the meta level")
    p.add_argument("--robot", choices=["sim", "ros"],
                   help="act through a robot node: sim starts `midca robot sim` (and stops it), "
                        "ros connects to one already running on the ROS 2 network "
                        "(robot/README.md says how to reach a real robot's)")
    p.add_argument("--act-wait", type=float, metavar="SECONDS",
                   help="with --robot: how long a cycle waits for the robot's action; one that "
                        "takes longer goes on into the next cycles, and is cancelled if the goal "
                        "it serves changes (default: each cycle waits until the action is done)")
    launch.add_arguments(p, "with --robot sim: ")


def check_agent_options(args: argparse.Namespace) -> None:
    """Refuse bad options before anything starts (a robot node among them); fill in the
    default domain."""
    from midca.logic.domain import default_domain
    if args.cycles < 1:
        raise UsageError("--cycles must be at least 1")
    if args.seed < 0:
        raise UsageError("--seed must be 0 or more")
    if args.act_wait is not None and not (args.robot and math.isfinite(args.act_wait) and args.act_wait > 0):
        raise UsageError("--act-wait needs --robot and a number of seconds above 0")
    for name, value in (("seconds", args.max_seconds), ("stack", args.max_stack)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise UsageError(f"--max-{name} must be a number above 0")
    if args.max_nodes is not None and args.max_nodes < 1:
        raise UsageError("--max-nodes must be at least 1")
    if args.max_horizon is not None and args.max_horizon < 0:
        raise UsageError("--max-horizon must be 0 or more")
    if args.robot != "sim":                 # with it, the node's own check says what is wrong
        from midca.robot.launch import NodeOptions
        default = NodeOptions()
        for name in ("pose_noise", "drop_prob", "pace"):
            if getattr(args, name) != getattr(default, name):    # nan too
                raise UsageError(f"--{name.replace('_', '-')} is for --robot sim only")
    args.domain = args.domain or default_domain()
    settings = {}
    for item in args.settings:
        name, eq, value = item.partition("=")
        if not eq or not name.strip() or not value.strip():
            raise UsageError(f"--set {item}: write NAME=VALUE, for example --set history=20")
        settings[name.strip()] = value.strip()
    args.parameters = settings


def robot_node(args: argparse.Namespace, seconds: float):
    """With --robot, a context giving (link, alive) for the robot node, which lives at most
    `seconds` when it is started here; without, a context giving None."""
    if not args.robot:
        return contextlib.nullcontext()
    from midca.logic.domain import resolve_domain
    from midca.robot.launch import NodeOptions, connect
    if args.robot == "ros":
        return connect()
    options = NodeOptions.from_args(args, domain=str(resolve_domain(args.domain)), max_seconds=seconds)
    options.check()
    return connect(options)


def make_agent(args: argparse.Namespace, trace_out=None, robot=None):
    """The agent the options describe, in the built-in world or (given `robot`, the
    (link, alive) of `robot_node`) in the robot's."""
    from midca.cycle.agent import Agent
    if robot is None:
        agent = Agent.for_domain(args.domain, args.strategy, args.seed, not args.no_meta, trace_out,
                                 args.planner, args.parameters, args.problem)
        agent.ctx.planner_limits = planner_limits(args)
        return agent
    from midca.cycle.goals import task_goal
    from midca.logic.domain import Domain, Problem, resolve_domain, start_problem
    from midca.robot.world import RobotWorld
    domain = Domain.load(args.domain)
    start = Problem.load(start_problem(resolve_domain(args.domain), args.problem))
    link, alive = robot
    world = RobotWorld(domain, start.init, link, act_wait=args.act_wait)
    world.wait_ready(alive=alive)
    agent = Agent(domain, world, args.strategy, not args.no_meta, args.planner, trace_out,
                  settings=args.parameters, goal=task_goal(start.tasks, start.goal))
    agent.ctx.planner_limits = planner_limits(args)
    return agent


def planner_limits(args: argparse.Namespace):
    """The Plan phase's limits the options set (the others as `midca plan`'s defaults, but
    PLAN_SECONDS of time), or None for the phase's own when none is set."""
    from midca.planners import Limits
    given = {"max_seconds": args.max_seconds, "max_nodes": args.max_nodes,
             "max_stack_gb": args.max_stack, "max_horizon": args.max_horizon}
    if all(v is None for v in given.values()):
        return None
    return Limits(**{"max_seconds": PLAN_SECONDS, **{k: v for k, v in given.items() if v is not None}})

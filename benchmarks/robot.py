"""The simulated Baxter over ROS 2 (rclpy): the physics, the skill action, the joint states,
and the 75-cycle tower scenario, side by side with the same work done without ROS.

1. Physics: steps a second of `Sim` in DIRECT mode with the arsonist world's pieces, for
   the simple model and (when example-robot-data is installed) the full one.
2. The skill action, agent to node in two processes: skill sent -> first feedback, and
   goal -> result for a skill with no motion (`home` before any arm has moved), which is
   the action's own overhead.
3. /robot/joint_states as heard by an rclpy subscriber in a third process: messages a
   second over --listen seconds.
4. The tower scenario (`midca run --robot sim --strategy exogenous`, 75 cycles): the agent
   over rclpy against the node, next to the built-in world's 75 cycles (no fires, so the
   same goals and actions) plus the physics: the skills' own time as the node reports it
   in each result (`seconds`), and, run here without ROS, the same skills on a `Sim` in
   this process.  The ratios are robot / (built-in + physics), for each physics; and each
   skill's goal -> result time at the agent minus its own time is the action's overhead.
   The CPU time of both processes says how much of the machine the run used besides the
   physics.

Medians of --runs runs.

    .venv/bin/python benchmarks/robot.py [--runs 3] [--goals 50] [--listen 3]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

from midca.cycle.agent import Agent
from midca.logic.domain import Domain, Problem, domains_root
from midca.logic.vocabulary import Vocabulary
from midca.robot import ros
from midca.robot.launch import NodeOptions, connect
from midca.robot.node import domain_pieces, lay_out
from midca.robot.sim import HZ, Sim
from midca.robot.skills import Skills
from midca.robot.world import RobotWorld

DOMAIN = "arsonist"
NO_FIRES = {"fire_probability": 0}

LISTENER = r"""
import sys, time
from midca.robot import ros
from midca.robot.protocol import JOINT_STATES
seconds = float(sys.argv[1])
with ros.started() as context:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState
    node = rclpy.create_node("midca_benchmark_listener", context=context)
    stamps = []
    node.create_subscription(JointState, JOINT_STATES, lambda m: stamps.append(time.monotonic()), 100)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    deadline = time.monotonic() + 15
    while not stamps and time.monotonic() < deadline:        # discovery
        executor.spin_once(timeout_sec=0.1)
    stamps.clear()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    print(len(stamps) / seconds)
    node.destroy_node()
"""


def start_state():
    return Problem.load(domains_root() / DOMAIN / "problems" / "start.pl").init


def steps_per_second(model: str, repeats: int = 5, steps: int = 2400) -> float:
    domain, rates = Domain.load(DOMAIN), []
    for seed in range(repeats):
        with Sim(seed=seed, model=model) as sim:
            lay_out(sim, domain_pieces(domain, start_state()))
            started = time.perf_counter()
            sim.step(steps)
            rates.append(steps / (time.perf_counter() - started))
    return statistics.median(rates)


def skill_latency(goals: int, listen: float) -> tuple[list, list, float]:
    """First-feedback and goal-to-result times (s) of `goals` no-motion skills, and the
    joint states' rate another process hears, all against one node."""
    domain = Domain.load(DOMAIN)
    with connect(NodeOptions(max_seconds=120)) as (link, alive):
        world = RobotWorld(domain, start_state(), link)
        world.wait_ready(alive=alive)
        feedback, result = [], []
        for _ in range(goals):
            first = []
            sent = time.perf_counter()
            goal = link.client.send_goal_async(link.Skill.Goal(skill="home", args=[], run=link.run or ""),
                                               feedback_callback=lambda m: first.append(time.perf_counter()))
            world._wait(goal.done, time.monotonic() + 10)
            answer = goal.result().get_result_async()
            world._wait(answer.done, time.monotonic() + 10)
            result.append(time.perf_counter() - sent)
            feedback.append(first[0] - sent if first else float("nan"))
        heard = subprocess.run([sys.executable, "-c", LISTENER, str(listen)], capture_output=True,
                               text=True, env=ros.child_environment(), timeout=60)
        rate = float(heard.stdout.strip() or "nan")
    return feedback, result, rate


def built_in_run(cycles: int) -> tuple[float, dict, list]:
    """Seconds of the built-in world's run, its summary and its actions."""
    with Agent.for_domain(DOMAIN, "exogenous", settings=NO_FIRES) as agent:
        started = time.perf_counter()
        summary = agent.run(cycles)
        return time.perf_counter() - started, summary, list(agent.memory.get("actions"))


def physics_of(actions: list) -> float:
    """Seconds the actions' skills take on a Sim in this process, without ROS."""
    domain = Domain.load(DOMAIN)
    vocabulary, state = Vocabulary(domain), start_state()
    with Sim() as sim:
        lay_out(sim, domain_pieces(domain, state))
        skills, spent = Skills(sim), 0.0
        for action in actions:
            for name, args in vocabulary.skills(state, action):
                started = time.perf_counter()
                done = skills.run(name, list(args))
                spent += time.perf_counter() - started
                if not done.ok:
                    raise SystemExit(f"physics: {action}: {name} {args} failed: {done.reason}")
            state = domain.apply(state, [action]).state
    return spent


def cpu_seconds(who) -> float:
    used = resource.getrusage(who)
    return used.ru_utime + used.ru_stime


def robot_run(cycles: int) -> tuple[float, dict, list, float, float]:
    """Seconds of the agent's cycles over rclpy against a node of its own, the summary, each
    skill's (goal -> result at the agent, the skill's own) seconds, and the CPU seconds of
    the agent's process and of the node's, from start to stop."""
    domain = Domain.load(DOMAIN)
    agent_cpu, node_cpu = cpu_seconds(resource.RUSAGE_SELF), cpu_seconds(resource.RUSAGE_CHILDREN)
    with connect(NodeOptions(max_seconds=60 + 10 * cycles)) as (link, alive):
        world = RobotWorld(domain, start_state(), link)
        world.wait_ready(alive=alive)
        agent = Agent(domain, world, "exogenous")
        started = time.perf_counter()
        summary = agent.run(cycles)
        took = time.perf_counter() - started
    return (took, summary, world.timings, cpu_seconds(resource.RUSAGE_SELF) - agent_cpu,
            cpu_seconds(resource.RUSAGE_CHILDREN) - node_cpu)


def ms(values) -> str:
    return f"{1000 * statistics.median(values):.2f} ms"


def main() -> int:
    from midca.robot.models import find_full
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="tower scenario runs (default 3)")
    parser.add_argument("--goals", type=int, default=50, help="skills timed for latency (default 50)")
    parser.add_argument("--listen", type=float, default=3.0, help="seconds the joint-state listener hears")
    parser.add_argument("--cycles", type=int, default=75)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON too")
    args = parser.parse_args()
    ros.environment()
    out = {"load_average": os.getloadavg()[0]}
    print(f"load average before the run: {out['load_average']:.2f} (the machine's other work)")

    for model in ["simple"] + (["full"] if find_full() else []):
        rate = out[f"steps_per_second_{model}"] = steps_per_second(model)
        print(f"physics, {model} model: {rate:,.0f} steps/s (median of 5), {rate / HZ:.1f}x real time")

    feedback, result, hz = skill_latency(args.goals, args.listen)
    out.update(first_feedback_ms=1000 * statistics.median(feedback),
               goal_to_result_ms=1000 * statistics.median(result), joint_states_hz=hz)
    print(f"skill action, {args.goals} goals with no motion: first feedback {ms(feedback)}, "
          f"goal -> result {ms(result)} (medians)")
    print(f"/robot/joint_states heard by an rclpy subscriber in another process: {hz:.1f} Hz")

    rows, overheads, cpus = [], [], []
    for run in range(args.runs):
        built, summary, actions = built_in_run(args.cycles)
        here = physics_of(actions)
        robot, on_robot, timings, agent_cpu, node_cpu = robot_run(args.cycles)
        node = sum(own for _, own in timings)
        overheads += [total - own for total, own in timings]
        rows.append((built, here, node, robot))
        cpus.append((agent_cpu, node_cpu))
        print(f"  run {run + 1}: built-in {built:.2f} s (score {summary['score']}, towers "
              f"{summary['towers']}); robot {robot:.2f} s (score {on_robot['score']}, towers "
              f"{on_robot['towers']}, {len(timings)} skills); physics in the node {node:.2f} s, "
              f"here {here:.2f} s; ratios {robot / (built + node):.2f}, {robot / (built + here):.2f}; "
              f"CPU of the agent {agent_cpu:.2f} s, of the node {node_cpu:.2f} s", flush=True)
    built, here, node, robot = (statistics.median(column) for column in zip(*rows))
    ratio_node = statistics.median(r / (b + n) for b, _, n, r in rows)
    ratio_here = statistics.median(r / (b + h) for b, h, _, r in rows)
    out.update(built_in_s=built, physics_node_s=node, physics_here_s=here, robot_s=robot,
               ratio_node=ratio_node, ratio_here=ratio_here,
               skill_overhead_ms=1000 * statistics.median(overheads))
    print(f"tower scenario, {args.cycles} cycles (medians of {args.runs}): over rclpy {robot:.2f} s; "
          f"built-in {built:.2f} s + physics in the node {node:.2f} s: ratio {ratio_node:.2f}; "
          f"+ physics here, without ROS, {here:.2f} s: ratio {ratio_here:.2f}")
    agent_cpu, node_cpu = (statistics.median(column) for column in zip(*cpus))
    out.update(agent_cpu_s=agent_cpu, node_cpu_s=node_cpu)
    print(f"CPU over the scenario (start to stop, medians): the agent's process {agent_cpu:.2f} s, "
          f"the node's {node_cpu:.2f} s")
    print(f"skill goal -> result at the agent, minus the skill's own time: {ms(overheads)} "
          f"(median of {len(overheads)} skills)")
    if args.json:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

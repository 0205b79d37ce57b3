"""The simulated Baxter's speed: physics steps per second in DIRECT mode, and one tower's wall time.

1. Steps a second of `Sim` with the arsonist world's pieces on the table, against real
   time (240 steps a simulated second): the ratio says how much faster than real time.
2. The agent driving the robot node (a separate process, over Cyclone DDS on loopback)
   from the first command until its first finished tower is scored.

Both for the simple model and, side by side in the same run, the full one (when
example-robot-data is installed); medians, and the ratio full / simple.

    .venv/bin/python benchmarks/robot.py [--runs 3]
"""
import os
import statistics
import subprocess
import sys
import time

from midca.cycle.agent import Agent
from midca.logic.domain import Domain, Problem, domains_root
from midca.robot import transport
from midca.robot.node import domain_pieces, lay_out
from midca.robot.sim import HZ, Sim
from midca.robot.world import RobotWorld


def steps_per_second(model: str, repeats: int = 5, steps: int = 2400) -> float:
    domain = Domain.load("arsonist")
    start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
    rates = []
    for seed in range(repeats):
        with Sim(seed=seed, model=model) as sim:
            lay_out(sim, domain_pieces(domain, start))
            started = time.perf_counter()
            sim.step(steps)
            rates.append(steps / (time.perf_counter() - started))
    return statistics.median(rates)


def one_tower(model: str, seed: int = 0, max_cycles: int = 40) -> tuple[float, int, bool]:
    """Wall seconds and cycles until the first tower scores (or max_cycles), and whether it did."""
    env = {**os.environ, "ROS_DOMAIN_ID": str(120 + os.getpid() % 50)}
    os.environ.update(env)
    node = subprocess.Popen([sys.executable, "-m", "midca", "robot", "sim", "--seed", str(seed),
                             "--max-seconds", "300", "--model", model], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        domain = Domain.load("arsonist")
        start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
        with transport.Bus() as bus:
            world = RobotWorld(domain, start, bus)
            world.wait_ready()
            agent = Agent(domain, world, strategy="exogenous", meta=True)
            started = time.perf_counter()
            while agent.memory.get("tallies")["towers"] == 0 and agent.cycle < max_cycles:
                agent.run_cycle()
            return time.perf_counter() - started, agent.cycle, agent.memory.get("tallies")["towers"] > 0
    finally:
        node.kill()
        node.wait(timeout=10)


def main() -> int:
    import argparse
    from midca.robot.models import find_full
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="tower runs a model (default 3)")
    runs = parser.parse_args().runs
    chosen = ["simple"] + (["full"] if find_full() else [])
    if len(chosen) == 1:
        print("(example-robot-data is not installed: the simple model only)")
    rates, towers = {}, {}
    for model in chosen:
        rates[model] = steps_per_second(model)
        print(f"{model:>6}: physics, DIRECT mode: {rates[model]:,.0f} steps/s (median of 5), "
              f"{rates[model] / HZ:.1f}x real time ({HZ} steps a simulated second)", flush=True)
        results = [one_tower(model, seed) for seed in range(runs)]
        built = [t for t, _, ok in results if ok]
        towers[model] = statistics.median(built) if built else float("nan")
        print(f"{model:>6}: one tower on the robot, from the first command to its score: "
              f"median {towers[model]:.1f} s of the {len(built)} of {runs} runs that built one ("
              + ", ".join(f"{t:.1f} s/{c} cycles" + ("" if ok else " without a tower")
                          for t, c, ok in results) + ")", flush=True)
    if "full" in rates:
        print(f"full / simple: steps/s {rates['full'] / rates['simple']:.2f}, "
              f"tower time {towers['full'] / towers['simple']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

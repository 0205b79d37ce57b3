"""The simulated Baxter's speed: physics steps per second in DIRECT mode, and one tower's wall time.

1. Steps a second of `Sim` with the arsonist world's pieces on the table, against real
   time (240 steps a simulated second): the ratio says how much faster than real time.
2. The agent driving the robot node (a separate process, over Cyclone DDS on loopback)
   from the first command until its first finished tower is scored.

    .venv/bin/python benchmarks/robot.py
"""
import os
import statistics
import subprocess
import sys
import time

from midca.agent import Agent
from midca.domain import Domain, Problem, domains_root
from midca.robot import transport
from midca.robot.sim import HZ, Sim
from midca.robot.world import RobotWorld


def steps_per_second(repeats: int = 5, steps: int = 2400) -> float:
    rates = []
    for seed in range(repeats):
        with Sim(seed=seed) as sim:
            for name in "abc":
                sim.add_block(name)
            sim.add_pyramid("d")
            started = time.perf_counter()
            sim.step(steps)
            rates.append(steps / (time.perf_counter() - started))
    return statistics.median(rates)


def one_tower(seed: int = 0, max_cycles: int = 40) -> tuple[float, int]:
    env = {**os.environ, "ROS_DOMAIN_ID": str(120 + os.getpid() % 50)}
    os.environ.update(env)
    node = subprocess.Popen([sys.executable, "-m", "midca", "robot", "sim", "--seed", str(seed),
                             "--max-seconds", "300"], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        domain = Domain.load("arsonist")
        start = Problem.load(domains_root() / "arsonist" / "problems" / "start.pl").init
        with transport.Bus() as bus:
            world = RobotWorld(domain, start, bus)
            world.wait_ready()
            agent = Agent(domain, world, strategy="exogenous", meta=True)
            started = time.perf_counter()
            while agent.memory.get("towers") == 0 and agent.cycle < max_cycles:
                agent.run_cycle()
            return time.perf_counter() - started, agent.cycle
    finally:
        node.kill()
        node.wait(timeout=10)


def main() -> int:
    rate = steps_per_second()
    print(f"physics, DIRECT mode: {rate:,.0f} steps/s (median of 5), "
          f"{rate / HZ:.1f}x real time ({HZ} steps a simulated second)")
    seconds, cycles = one_tower()
    print(f"one tower on the robot, from the first command to its score: {seconds:.1f} s "
          f"({cycles} cycles)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

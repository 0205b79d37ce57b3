"""`midca console`: the agent stepped a phase at a time (`midca.ui.console`)."""
from __future__ import annotations

import argparse

from midca.cli.run import add_agent_arguments, check_agent_options, make_agent, robot_node
from midca.errors import MidcaError

HELP = "step the agent a phase at a time and look into its memory, trace and goals"
EXAMPLES = ["midca console", "midca console --domain gridworld --strategy statistical",
            "midca console --robot sim --gui"]
NODE_SECONDS = 3600      # a console on the robot may sit idle; the node still stops


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_agent_arguments(p)


def run(args: argparse.Namespace) -> int:
    check_agent_options(args)
    from midca.robot.world import RobotLost
    from midca.ui.console import Console
    try:
        with robot_node(args, NODE_SECONDS) as robot:
            return Console(make_agent(args, robot=robot)).run()
    except RobotLost as e:
        raise MidcaError(str(e)) from None

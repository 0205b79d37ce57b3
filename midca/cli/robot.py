"""`midca robot sim`: the simulated Baxter as a ROS 2 node, in this process
(`midca.robot.launch`; `midca run --robot sim` starts this verb as a child)."""
from __future__ import annotations

import argparse

HELP = ("run the simulated Baxter as a ROS 2 node of its own (topics in robot/README.md); "
        "it stops by itself after --max-seconds")
DESCRIPTION = HELP + """

ROS 2 interfaces of the node (midca_robot), on ROS_DOMAIN_ID (42 unless set) and, unless
ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise, this machine only:
  /robot/joint_states             sensor_msgs/msg/JointState         published, 66 Hz
  /robot/objects                  midca_msgs/msg/ObjectsSeen         published, 10 Hz
  /robot/limb/left/joint_command  baxter_core_msgs/msg/JointCommand  subscribed (position mode)
  /robot/limb/right/joint_command baxter_core_msgs/msg/JointCommand  subscribed (position mode)
  /robot/skill                    midca_msgs/action/Skill            action server
The options below set the node's declared ROS 2 parameters of the same names.
Definitions: robot/interfaces/; look at them live with `midca ros list|echo|hz`."""
EXAMPLES = ["midca robot sim", "midca robot sim --gui --model full",
            "midca robot sim --fail-skill grasp --pose-noise 0.003 --max-seconds 120"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    from midca.robot import launch
    default = launch.NodeOptions()
    p.add_argument("what", choices=["sim"], help="sim: the simulated Baxter in PyBullet")
    p.add_argument("--domain", default=default.domain,
                   help="whose start state to lay out (default: the one kb/defaults.pl names)")
    p.add_argument("--seed", type=int, default=default.seed,
                   help=f"for the layout and the faults (default {default.seed})")
    p.add_argument("--max-seconds", type=float, default=default.max_seconds,
                   help=f"wall time to run (default {default.max_seconds:g})")
    launch.add_arguments(p)


def run(args: argparse.Namespace) -> int:
    from midca.robot import launch
    options = launch.NodeOptions.from_args(args)
    options.check()
    return launch.run_node(options)

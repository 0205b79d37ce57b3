"""What the robot node and the agent's world agree on: names, the skills, the messages' types.

ROS 2 interfaces (robot/interfaces/, built into .venv/ by scripts/setup.sh):

| name | type | |
|---|---|---|
| /robot/joint_states | sensor_msgs/msg/JointState | the node publishes every movable joint, >= 50 Hz |
| /robot/objects | midca_msgs/msg/ObjectsSeen | the node publishes the objects it sees, 10 Hz |
| /robot/limb/left/joint_command, /robot/limb/right/joint_command | baxter_core_msgs/msg/JointCommand | the node takes Baxter's arm commands (position mode) |
| /robot/skill | midca_msgs/action/Skill | the node's action server: a skill and its arguments in, stages as feedback, success and a reason as the result |
"""
from __future__ import annotations

JOINT_STATES = "/robot/joint_states"
OBJECTS = "/robot/objects"
SKILL = "/robot/skill"
ARMS = ("left", "right")
TABLE = "table"                 # a skill's argument: the table, not an object

# name -> how many object names it takes (or `table`)
SKILLS = {"reach_above": 1, "reach": 1, "grasp": 1, "raise": 0, "release": 0, "home": 0,
          "point": 1}

QUEUED = "queued"               # the first feedback stage: the node has the skill


def limb_command(arm: str) -> str:
    """The topic of Baxter's joint commands for one arm."""
    return f"/robot/limb/{arm}/joint_command"

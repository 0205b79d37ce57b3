"""The robot node's options are declared once: the child's argv and node.main's arguments follow."""
from __future__ import annotations

import inspect

import pytest

from midca.cli import build_parser
from midca.errors import UsageError
from midca.robot import node
from midca.robot.launch import NodeOptions


def test_the_argv_of_the_child_parses_back_to_the_same_options():
    options = NodeOptions(domain="/somewhere/arsonist", seed=7, max_seconds=90.0, model="simple",
                          gui=True, pose_noise=0.003, drop_prob=0.25, fail_skill="grasp")
    argv = options.to_argv()
    assert argv[:2] == ["robot", "sim"]
    assert NodeOptions.from_args(build_parser().parse_args(argv)) == options
    assert NodeOptions.from_args(build_parser().parse_args(NodeOptions().to_argv())) == NodeOptions()


def test_the_options_are_the_arguments_of_main_or_the_nodes_ros2_parameters():
    main = set(inspect.signature(node.main).parameters) - {"pieces", "parameters"}
    given = set(NodeOptions().node_arguments())
    assert main <= given and given - main <= set(node.PARAMETERS)
    assert NodeOptions(fail_skill=None).node_arguments()["fail_skill"] == ""   # a string parameter


def test_options_the_robot_cannot_take_are_refused_before_it_starts():
    for bad, says in ((NodeOptions(drop_prob=1.5), "--drop-prob must be between 0 and 1"),
                      (NodeOptions(pose_noise=0.2), "--pose-noise must be between 0 and 0.05"),
                      (NodeOptions(fail_skill="fly"), "unknown skill 'fly' for --fail-skill; known: reach_above")):
        with pytest.raises(UsageError, match=says):
            bad.check()

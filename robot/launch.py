"""Starting the simulated robot node: its options once, and the child process that runs it.

`midca robot sim` runs the node in its own process (`run_node`); `midca run|console
--robot sim` starts that same command as a child process, from the same options, and
stops it on exit (`connect`):

    options = NodeOptions(domain="gridworld", seed=3, drop_prob=0.2)
    with connect(options) as (link, alive):
        ...                                      # RobotWorld(domain, start, link)

An option is a field of `NodeOptions` and a line of `add_arguments`; the child's argv
(`to_argv`) and the arguments of `midca.robot.node.main` (`node_arguments`) follow from
the fields.

The node started here belongs to this run: it is given a fresh run id (`--run`), which
the link expects in what the node sends, and the read end of a pipe (`--parent-fd`)
whose write end only this process holds, so that the node ends when this process ends,
however it ends (midca.robot.host.watch_parent).
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, fields

from midca.errors import UsageError

RUN = re.compile(r"[A-Za-z0-9_.-]{1,64}")       # a run id given on the command line


@dataclass(frozen=True)
class NodeOptions:
    """What the simulated robot node is started with."""
    domain: str | None = None      # a domain name or folder whose start state is laid out
                                   # (None: the default domain, kb/defaults.pl)
    seed: int = 0                  # for the layout and the faults
    max_seconds: float = 600.0     # the node stops by itself after this wall time
    model: str = "simple"
    gui: bool = False
    pose_noise: float = 0.0        # metres
    drop_prob: float = 0.0
    fail_skill: str | None = None
    pace: float = 0.0              # simulated seconds per wall second (0: as fast as it can)
    run: str | None = None         # the run id the node carries in its messages (None: it draws one)
    parent_fd: int | None = None   # a pipe's read end: the node ends at its end of file

    @classmethod
    def from_args(cls, args: argparse.Namespace, **given) -> "NodeOptions":
        """The options parsed into `args` (those it has), with `given` ones over them."""
        parsed = {f.name: getattr(args, f.name) for f in fields(cls) if hasattr(args, f.name)}
        return cls(**{**parsed, **given})

    def check(self) -> None:
        """Refuse, in one line and before any process starts, what the robot could not do."""
        if not 0 <= self.drop_prob <= 1:
            raise UsageError("--drop-prob must be between 0 and 1")
        if not 0 <= self.pose_noise <= 0.05:
            raise UsageError("--pose-noise must be between 0 and 0.05 (metres)")
        if not 0 <= self.pace <= 100:
            raise UsageError("--pace must be between 0 (as fast as it can) and 100")
        if self.run is not None and not RUN.fullmatch(self.run):
            raise UsageError("--run takes 1 to 64 letters, digits, dots, dashes or underscores")
        from midca.robot.protocol import SKILLS
        if self.fail_skill is not None and self.fail_skill not in SKILLS:
            raise UsageError(f"unknown skill {self.fail_skill!r} for --fail-skill; "
                             f"known: {', '.join(SKILLS)}")
        from midca.robot import host, models
        try:
            if self.model == "full":
                models.full()
            if self.gui:
                host.check_display()
        except (models.ModelUnavailable, host.GuiUnavailable) as e:
            raise UsageError(str(e)) from None

    def to_argv(self) -> list[str]:
        """The arguments of `midca` that start the node with these options."""
        argv = ["robot", "sim"]
        for f in fields(self):
            value, flag = getattr(self, f.name), "--" + f.name.replace("_", "-")
            if isinstance(value, bool):
                argv += [flag] if value else []
            elif value is not None:
                argv += [flag, str(value)]
        return argv

    def node_arguments(self) -> dict:
        """The keyword arguments of `midca.robot.node.main`: all but the domain, which
        gives the node its pieces; the rest are the node's ROS 2 parameters (a string
        parameter has no None: no failing skill is "")."""
        from midca.robot.node import PARAMETERS
        return {f.name: "" if getattr(self, f.name) is None and f.name in PARAMETERS
                else getattr(self, f.name) for f in fields(self) if f.name != "domain"}


def add_arguments(p: argparse.ArgumentParser, when: str = "") -> None:
    """The node's own options, for `midca robot sim` and (`when` says so) for `--robot sim`."""
    from midca.robot.models import NAMES
    default = NodeOptions()
    p.add_argument("--model", choices=NAMES, default=default.model,
                   help=f"{when}the Baxter model: simple (primitive shapes, the default) or full "
                        "(meshes; needs the optional package example-robot-data)")
    p.add_argument("--gui", action="store_true", help=f"{when}show the simulation in a window")
    p.add_argument("--pose-noise", type=float, default=default.pose_noise, metavar="METRES",
                   help=f"{when}standard deviation of the noise on the object poses the robot "
                        "reports (default 0)")
    p.add_argument("--drop-prob", type=float, default=default.drop_prob,
                   help=f"{when}probability that the robot drops a picked block (default 0)")
    p.add_argument("--fail-skill", help=f"{when}a skill the robot always fails (fault injection)")
    p.add_argument("--pace", type=float, default=default.pace, metavar="RATE",
                   help=f"{when}simulated seconds per wall second: 1 moves like the real robot, "
                        "0 (the default) as fast as the machine can")
    if not when:                     # the node's own: the agent gives them to the node it starts
        p.add_argument("--run", metavar="ID",
                       help="the run id the node carries in every message and whose skills it "
                            "takes (default: it draws one; `midca run --robot sim` gives its own)")
        p.add_argument("--parent-fd", type=int, help=argparse.SUPPRESS)


def run_node(options: NodeOptions) -> int:
    """Run the node in this process over the domain's start state, until its time is up."""
    from midca.logic.domain import Domain, Problem, default_domain, resolve_domain, start_problem
    from midca.robot import node
    name = options.domain or default_domain()
    domain = Domain.load(name)
    start = Problem.load(start_problem(resolve_domain(name))).init
    try:
        pieces = node.domain_pieces(domain, start)
    except ValueError as e:                  # the domain cannot say what to lay out
        raise UsageError(str(e)) from None
    try:
        return node.main(pieces, **options.node_arguments())
    except ValueError as e:                  # a piece the simulation cannot lay out
        raise UsageError(f"domain {domain.name}: {e}") from None


@contextlib.contextmanager
def connect(options: NodeOptions | None = None):
    """(link, alive): the agent's ROS 2 link to the robot node, and a NodeProcess: whether the
    node still runs, and its pid.

    With `options`, the node is started here as `midca robot sim` (a child process, with
    midca's ROS 2 environment) and stopped on exit; without, it is one already running on
    the ROS 2 network this process is set up for.  Before it starts a node, the link listens
    HEAR_FIRST seconds: another run's robot node on the domain is a RobotConflict then,
    before a second node could take (or refuse) that run's skills.  When the connection is
    lost because the node exited, the RobotLost error says so, with the last line the node
    wrote on its standard error.
    """
    from midca.robot import ros
    from midca.robot.trust import new_run
    from midca.robot.world import RobotLink, RobotLost
    ros.check()                              # before any process starts
    child, keep = None, None
    run = new_run() if options is not None else None
    with tempfile.TemporaryFile("w+") as log, ros.started() as context:
        link = RobotLink(context, run=run)
        try:
            if options is not None:
                _no_other_node(link)
                give, keep = os.pipe()       # both ends not inherited: only `give` is passed
                try:
                    options = dataclasses.replace(options, run=run, parent_fd=give)
                    child = subprocess.Popen([sys.executable, "-m", "midca", *options.to_argv()],
                                             stdout=subprocess.DEVNULL, stderr=log, pass_fds=(give,),
                                             env=ros.child_environment())
                finally:
                    os.close(give)
            try:
                yield link, NodeProcess(child)
            except RobotLost as e:
                if child is None or child.poll() is None:
                    raise
                log.seek(0)
                said = [line for line in log.read().splitlines() if line.strip()][-1:]
                raise RobotLost(f"{e} (the robot node exited with code {child.returncode}"
                                + (f": {said[0]}" if said else "") + ")") from None
        finally:
            link.close()
            if child is not None:
                _stop(child)
            if keep is not None:
                os.close(keep)


def _no_other_node(link) -> None:
    """Listen HEAR_FIRST seconds; RobotConflict if another run's robot node is heard.  Its
    views say so, not the ROS 2 graph: a node killed a moment ago stays listed there until
    its lease ends (some 20 s), and would keep a new run from starting."""
    from midca.robot.trust import short
    from midca.robot.world import HEAR_FIRST, RobotConflict, domain_id
    until = time.monotonic() + HEAR_FIRST
    others: list[str] = []
    while time.monotonic() < until and not others:       # a node's views name its run
        link.spin(0.1)
        others = sorted({m.run or "(none)" for m in link.arrived if m.run != link.run})
    if others:
        raise RobotConflict(f"another robot node is on ROS_DOMAIN_ID={domain_id()} (run "
                                f"{', '.join(short(o) for o in others)}; this run is {link.run}): two "
                                "runs on one domain would take each other's skills; stop the other run, "
                                "or give this one a ROS_DOMAIN_ID of its own")
    link.arrived.clear()


class NodeProcess:
    """Whether the robot node still runs (call it), and its pid: None for a node started
    elsewhere, which is taken to run."""

    def __init__(self, child: subprocess.Popen | None):
        self._child = child
        self.pid = None if child is None else child.pid

    def __call__(self) -> bool:
        return self._child is None or self._child.poll() is None


def _stop(child: subprocess.Popen, seconds: float = 10) -> None:
    """SIGTERM (the node shuts down cleanly), then SIGKILL if it has not within `seconds`."""
    child.terminate()
    try:
        child.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()
    if child.returncode < 0:                 # killed: its shared memory stays behind
        from midca.robot import ros
        ros.clean_shared_memory()

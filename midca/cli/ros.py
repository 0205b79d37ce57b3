"""`midca ros list|echo|hz`: look at the ROS 2 network the robot node and the agent use,
as `ros2 topic list|echo|hz` would (no `ros2` command line ships as wheels).

Every command is bounded: it waits at most --wait seconds for discovery, and echo and hz
stop after --count messages or --seconds seconds.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from midca.errors import MidcaError, UsageError

HELP = ("look at the ROS 2 network midca uses (by default this machine only, domain "
        "ROS_DOMAIN_ID or 42): list its topics and actions, echo a topic, measure its rate")
EXAMPLES = ["midca ros list", "midca ros echo /robot/objects --count 1",
            "midca ros echo /robot/joint_states --json --count 3", "midca ros hz /robot/joint_states"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("what", choices=["list", "echo", "hz"],
                   help="list: topics (with types, publishers, subscribers) and actions; "
                        "echo TOPIC: print its messages; hz TOPIC: how often it is published")
    p.add_argument("topic", nargs="?", help="the topic, for echo and hz (such as /robot/joint_states)")
    p.add_argument("--wait", type=float, default=3.0, metavar="SECONDS",
                   help="how long to wait for the network to be discovered (default 3)")
    p.add_argument("--count", type=int, metavar="N",
                   help="echo: stop after N messages (default 1); hz: after N+1 (default: --seconds)")
    p.add_argument("--seconds", type=float, default=5.0,
                   help="echo and hz stop this many seconds after a publisher answers (default 5)")
    p.add_argument("--json", action="store_true", help="echo: one JSON object a line; "
                                                       "list and hz: their figures as JSON")


def run(args: argparse.Namespace) -> int:
    if args.what == "list" and args.topic:
        raise UsageError("midca ros list takes no topic")
    if args.what != "list" and not args.topic:
        raise UsageError(f"midca ros {args.what} needs a topic, such as /robot/joint_states")
    if args.wait < 0 or args.seconds <= 0 or (args.count is not None and args.count < 1):
        raise UsageError("--wait must be 0 or more, --seconds and --count above 0")
    from midca.robot import ros
    try:
        with ros.started() as context:
            import rclpy
            from rclpy.executors import SingleThreadedExecutor
            node = rclpy.create_node("midca_ros_cli", context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            try:
                return {"list": list_, "echo": echo, "hz": hz}[args.what](args, node, executor)
            finally:
                executor.remove_node(node)
                node.destroy_node()
    except ImportError as e:
        raise MidcaError(f"rclpy or midca's ROS 2 interfaces are not installed ({e}); "
                         "run scripts/setup.sh in the midca repository") from None


def where() -> str:
    """Which network this is, for messages."""
    import os
    scope = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
    return f"ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID')}" + (", this machine only" if scope == "LOCALHOST" else "")


def topics(node) -> dict[str, list[str]]:
    """Topic -> types, without the node's own housekeeping topics."""
    return {name: types for name, types in node.get_topic_names_and_types()
            if name not in ("/rosout", "/parameter_events") and "/_action/" not in name}


STILL = 2.0          # seconds of a graph without news after which a listing ends


def discover(node, executor, seconds: float, done=None) -> None:
    """Spin for discovery until `done()`, at most `seconds`; without `done` (listing all),
    until the graph has been still for STILL seconds after something was found."""
    deadline, last, still = time.monotonic() + seconds, None, time.monotonic()
    while time.monotonic() < deadline and not (done and done()):
        executor.spin_once(timeout_sec=0.1)
        if done is not None:
            continue                  # a node's topics may be announced seconds apart
        seen = sorted(topics(node).items())
        if seen != last:
            last, still = seen, time.monotonic()
        elif seen and time.monotonic() - still > STILL:
            return


def list_(args, node, executor) -> int:
    from rclpy.action import get_action_names_and_types
    from midca.cli import table
    discover(node, executor, args.wait)
    found = topics(node)
    rows = [[name, ", ".join(types), str(node.count_publishers(name)), str(node.count_subscribers(name))]
            for name, types in sorted(found.items())]
    actions = sorted(get_action_names_and_types(node))
    if args.json:
        print(json.dumps({"topics": [dict(zip(("topic", "type", "publishers", "subscribers"), r)) for r in rows],
                          "actions": [{"action": n, "type": ", ".join(t)} for n, t in actions]}))
        return 0
    if not rows and not actions:
        print(f"no topics on the ROS 2 network ({where()}) within {args.wait:g} s", file=sys.stderr)
        return 1
    table.show(["topic", "type", "publishers", "subscribers"], rows, right=[2, 3])
    if actions:
        print()
        table.show(["action", "type"], [[n, ", ".join(t)] for n, t in actions])
    return 0


def subscribe(args, node, executor, on_message):
    """Subscribe to the topic with the type the network gives it; MidcaError when no one
    publishes it within --wait seconds."""
    from rclpy.qos import qos_profile_sensor_data
    from midca.robot import ros
    deadline = time.monotonic() + args.wait
    discover(node, executor, args.wait, done=lambda: bool(topics(node).get(args.topic)))
    found = topics(node)
    if args.topic not in found:
        known = ", ".join(sorted(found)) or "none"
        raise MidcaError(f"no topic {args.topic} on the ROS 2 network ({where()}) within "
                         f"{args.wait:g} s; known: {known}")
    try:
        kind = ros.message_class(found[args.topic][0])
    except ValueError as e:
        raise MidcaError(str(e)) from None
    # Best effort matches every publisher, reliable or not, as `ros2 topic echo` does.
    heard = node.create_subscription(kind, args.topic, on_message, qos_profile_sensor_data)
    # The topic may be known from the graph before a live publisher is matched (or only from
    # a node gone since, until its lease ends): --seconds counts from the match.
    while heard.get_publisher_count() == 0 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    if heard.get_publisher_count() == 0:
        raise MidcaError(f"{args.topic} is known on the ROS 2 network ({where()}) but no "
                         f"publisher of it answered within {args.wait:g} s")


def receive(args, executor, enough) -> None:
    deadline = time.monotonic() + args.seconds
    while time.monotonic() < deadline and not enough():
        executor.spin_once(timeout_sec=min(0.1, max(0.0, deadline - time.monotonic())))


def echo(args, node, executor) -> int:
    from midca.robot import ros
    count, got = args.count or 1, []

    def show(message):
        if len(got) >= count:
            return
        got.append(message)
        data = ros.to_plain(message)
        print(json.dumps(data) if args.json else "\n".join(yaml_lines(data)) + "\n---", flush=True)

    subscribe(args, node, executor, show)
    receive(args, executor, lambda: len(got) >= count)
    if not got:
        print(f"no message on {args.topic} within {args.seconds:g} s", file=sys.stderr)
        return 1
    return 0


def yaml_lines(data, indent: str = "") -> list[str]:
    """A message's plain data as YAML-like lines, as `ros2 topic echo` prints them."""
    lines = []
    for key, value in data.items():
        if isinstance(value, dict):
            lines += [f"{indent}{key}:"] + yaml_lines(value, indent + "  ")
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            lines.append(f"{indent}{key}:")
            for item in value:
                inner = yaml_lines(item, indent + "  ")
                lines += [f"{indent}- {inner[0].strip()}"] + inner[1:] if inner else [f"{indent}- {{}}"]
        else:
            lines.append(f"{indent}{key}: {json.dumps(value)}")
    return lines


def hz(args, node, executor) -> int:
    arrivals: list[float] = []
    subscribe(args, node, executor, lambda _m: arrivals.append(time.monotonic()))
    receive(args, executor, lambda: args.count is not None and len(arrivals) > args.count)
    if len(arrivals) < 2:
        print(f"{len(arrivals)} message(s) on {args.topic} in {args.seconds:g} s: too few for a rate",
              file=sys.stderr)
        return 1
    gaps = [b - a for a, b in zip(arrivals, arrivals[1:])]
    figures = {"topic": args.topic, "messages": len(arrivals),
               "rate_hz": (len(arrivals) - 1) / (arrivals[-1] - arrivals[0]),
               "min_s": min(gaps), "max_s": max(gaps), "std_dev_s": statistics.pstdev(gaps)}
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"{args.topic}: average rate {figures['rate_hz']:.2f} Hz over {len(arrivals)} messages\n"
              f"  min {figures['min_s'] * 1000:.2f} ms, max {figures['max_s'] * 1000:.2f} ms, "
              f"std dev {figures['std_dev_s'] * 1000:.2f} ms")
    return 0

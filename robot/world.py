"""The world on a robot: the agent's `World` over ROS 2 (rclpy), talking to the robot node.

`RobotLink` is the agent's ROS 2 side: one rclpy node with a subscription to the objects
the robot sees and an action client for its skills, spun by the agent's own thread only
when it waits (nothing runs behind the agent's back).  `RobotWorld` is the `World`:

* `receive` hands Perceive what arrived since (views, and the skills' feedback and
  results), by topic, for memory's inbox; `observe` makes the newest view state atoms with
  the domain's perceived/3, over what the robot cannot see (perceivable/1);
* `operationalise` gives an action's skills by the domain's robot_skills/2 (Plan records
  them); `act` sends them one by one as goals of the skill action, waits for each result
  and answers what the operators predict (γ), so that what went otherwise (a piece dropped
  on the way) is the discrepancy the next Interpret notes.  A failed or timed-out skill
  fails the action and the agent plans again.
* An action may take longer than the agent waits for it a cycle (`act_wait`): `act` then
  answers that it is under way and the next cycle resumes it, unless the agent has changed
  or dropped the goal it serves, in which case Act `cancel`s it: the robot stops its arms
  where they are and the skill's result says cancelled.

A skill's result carries the view of its end, which is what the next Perceive sees
(unless a newer one comes); a view stamped before the one in hand arrived late and is
dropped.  Every view is checked before use (names the domain can take, finite
coordinates, one pose a name); a malformed one is logged in one line on stderr and
ignored, though it still shows that the robot is there.  With nothing from the robot for LOST_AFTER seconds, the
connection is lost (RobotLost).
"""
from __future__ import annotations

import math
import re
import sys
import time
from collections import deque
from dataclasses import dataclass, field

from midca.logic.domain import Domain, Transition
from midca.logic.vocabulary import Vocabulary
from midca.robot.protocol import OBJECTS, SKILL

SKILL_TIMEOUT = 60.0        # seconds a skill may take
LOST_AFTER = 5.0            # seconds without a message from the robot: the robot is gone
INBOX_KEEP = 100            # messages kept per topic between two receive() calls
FEEDBACK, RESULTS = SKILL + "/feedback", SKILL + "/result"
NAME = re.compile(r"[a-z][A-Za-z0-9_]*")    # a plain Prolog atom, as the domain names objects


class RobotLost(RuntimeError):
    """No message from the robot node for LOST_AFTER seconds."""


def parse_view(msg) -> dict | None:
    """{"poses": {name: [x, y, z]}, "held": [name]} from an ObjectsSeen message, or None when
    it is malformed (read_view says why)."""
    return read_view(msg)[0]


def read_view(msg) -> tuple[dict | None, str]:
    """(the view, "") of an ObjectsSeen message, or (None, why it is malformed): a name that
    is no plain atom, a coordinate that is not finite, not one pose for each name, or a
    hand holding what is not seen."""
    names = list(msg.names)
    if len(msg.poses) != len(names):
        return None, f"{len(names)} names and {len(msg.poses)} poses"
    if len(set(names)) != len(names):
        return None, f"a name twice in {names[:10]}"
    poses = {}
    for name, pose in zip(names, msg.poses):
        xyz = [pose.position.x, pose.position.y, pose.position.z]
        if not NAME.fullmatch(name):
            return None, f"{name[:40]!r} is no plain name"
        if not all(math.isfinite(c) for c in xyz):
            return None, f"the pose of {name} is not finite: {xyz}"
        poses[name] = xyz
    held = [h for h in (msg.left_hand, msg.right_hand) if h]
    if not all(h in poses for h in held):
        return None, f"a hand holds what is not seen: {[h[:40] for h in held if h not in poses]}"
    return {"poses": poses, "held": held}, ""


def _ignored(topic: str, what: str) -> None:
    print(f"midca: ignored a malformed message on {topic}: {what[:80]}", file=sys.stderr)


class RobotLink:
    """The agent's ROS 2 node: the robot's objects in, its skill action out."""

    def __init__(self, context):
        import rclpy
        from rclpy.action import ActionClient
        from rclpy.executors import SingleThreadedExecutor
        from midca_msgs.action import Skill
        from midca_msgs.msg import ObjectsSeen
        self.node = rclpy.create_node("midca_agent", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.arrived: deque = deque(maxlen=INBOX_KEEP)       # ObjectsSeen, oldest first
        self.last_heard = time.monotonic()
        self.node.create_subscription(ObjectsSeen, OBJECTS, self._seen, 10)
        self.Skill = Skill
        self.client = ActionClient(self.node, Skill, SKILL)

    def _seen(self, msg) -> None:
        self.arrived.append(msg)
        self.last_heard = time.monotonic()

    def spin(self, timeout: float = 0.0) -> None:
        """Run the callbacks due now, waiting at most `timeout` seconds for a first one."""
        self.executor.spin_once(timeout_sec=timeout)
        for _ in range(INBOX_KEEP):
            before = len(self.arrived)
            self.executor.spin_once(timeout_sec=0.0)
            if len(self.arrived) == before:
                return

    def close(self) -> None:
        self.client.destroy()
        self.executor.remove_node(self.node)
        self.node.destroy_node()


@dataclass
class Flight:
    """An action under way on the robot: its skills, which one is being done, its goal."""
    action: str
    skills: list
    before: frozenset                 # the state the action started from, for γ
    index: int = 0
    goal: object = None               # the goal handle of the skill in progress
    result: object = None             # the future of its result
    asked: float = 0.0                # when its goal was sent
    sent: float = 0.0                 # when the robot took it
    stages: list = field(default_factory=list)


class RobotWorld:
    """The agent's world on a robot node (a `midca.cycle.world.World`): views in, skills out.

    `act_wait` is how long Act waits for an action a cycle (None: until it is done)."""

    def __init__(self, domain: Domain, beliefs, link: RobotLink, act_wait: float | None = None):
        self.domain, self.link, self.act_wait = domain, link, act_wait
        self.vocabulary = Vocabulary(domain)
        self.rest = self.vocabulary.unseen(beliefs)      # what the robot's view cannot tell
        self.inbox = {topic: deque(maxlen=INBOX_KEEP) for topic in (OBJECTS, FEEDBACK, RESULTS)}
        self.events: list = []
        self.last_view = None
        self.last_stamp = (0, 0)                         # of the view in hand: older ones are late
        self._perceived = None                           # (view, rest) the state was made of
        self.timings: list[tuple[float, float]] = []     # (goal -> result here, the skill's own) s
        self.flight: Flight | None = None
        self.state = frozenset(beliefs)

    # -- hearing from the robot ------------------------------------------------------------
    def _drain(self, timeout: float = 0.0) -> None:
        """Take what arrived into the inbox; RobotLost when the robot has been silent too long."""
        self.link.spin(timeout)
        while self.link.arrived:
            self._take_view(self.link.arrived.popleft())
        if time.monotonic() - self.link.last_heard > LOST_AFTER:
            raise RobotLost(f"no message from the robot for {LOST_AFTER:g} s: the connection is lost")

    def _take_view(self, msg) -> None:
        """Keep a view unless it is malformed (logged) or older than the one in hand (a view
        sent before a skill's result may arrive after the result's own)."""
        view, why = read_view(msg)
        if view is None:
            _ignored(OBJECTS, why)
            return
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if stamp < self.last_stamp:
            return
        self.last_view, self.last_stamp = view, stamp
        self.inbox[OBJECTS].append(view)

    def wait_ready(self, timeout: float = 30.0, alive=None) -> None:
        """Wait for a first valid view and the skill action's server (the node may be
        starting); `alive()`, when given, says whether the node's process still runs."""
        deadline = time.monotonic() + timeout
        self.link.last_heard = time.monotonic()
        while time.monotonic() < deadline and not (self.last_view and self.link.client.server_is_ready()):
            if alive is not None and not alive():
                raise RobotLost("the robot node stopped before it was ready")
            self.link.last_heard = time.monotonic()      # silence is expected while it starts
            self._drain(0.1)
        if self.last_view is None or not self.link.client.server_is_ready():
            raise RobotLost(f"no robot node answered within {timeout:g} s")
        self.state = self.observe()

    def receive(self) -> dict[str, list]:
        """The messages taken since the last call, by topic (only topics that had some)."""
        self._drain()
        out = {topic: list(messages) for topic, messages in self.inbox.items() if messages}
        for messages in self.inbox.values():
            messages.clear()
        return out

    def observe(self) -> frozenset:
        """The state from the newest valid view; until there is one, the beliefs it started with."""
        self._drain()
        if self.last_view is not None and self._perceived != (self.last_view, self.rest):
            self.state = self.rest | self.vocabulary.perceived(self.rest, self.last_view["poses"],
                                                              self.last_view["held"])
            self._perceived = (self.last_view, self.rest)    # the same view, the same atoms
        return self.state

    # -- acting ------------------------------------------------------------------------------
    def operationalise(self, action: str) -> list:
        """The robot skills the domain's robot_skills/2 gives for an action ([] if none)."""
        return self.vocabulary.skills(self.state, action)

    def act(self, action: str, skills=None) -> Transition:
        """Carry an action out with its skills, or go on with it if it is under way."""
        if self.flight is not None and self.flight.action != action:
            self.cancel()
        if self.flight is None:
            skills = self.operationalise(action) if skills is None else skills
            if not skills:                              # no robot needed: the operators' γ
                result = self.domain.apply(self.state, [action])
                if result.ok:
                    self.rest = self.vocabulary.unseen(result.state)
                    self.state = result.state
                return result
            self.flight = Flight(action, [list(s) for s in skills], self.state)
        f = self.flight
        until = None if self.act_wait is None else time.monotonic() + self.act_wait
        while f.index < len(f.skills):
            outcome = self._advance(f, until)
            if outcome == "waiting":
                return Transition(True, self.state, pending=True)
            if outcome != "done":                        # a reason: the skill failed
                self.flight = None
                name = f.skills[f.index][0]
                return Transition(False, self.observe(), 1, action, f"the robot's {name} failed: {outcome}")
            f.index += 1
        self.flight = None
        self.observe()
        predicted = self.domain.apply(f.before, [action])
        return predicted if predicted.ok else Transition(True, self.state)

    def _advance(self, f: Flight, until: float | None) -> str:
        """Send the flight's current skill if it is not sent yet and wait for its result:
        'done', 'waiting' (the cycle's wait is up), or why it failed."""
        if f.goal is None:
            name, args = f.skills[f.index]
            f.asked = time.monotonic()
            sending = self.link.client.send_goal_async(
                self.link.Skill.Goal(skill=name, args=list(args)),
                feedback_callback=lambda m, f=f: self._feedback(f, m.feedback.stage))
            if not self._wait(lambda: sending.done(), time.monotonic() + 10.0):
                return "the robot did not take the skill within 10 s"
            f.goal, f.sent = sending.result(), time.monotonic()
            if not f.goal.accepted:
                return "the robot refused the skill"
            f.result = f.goal.get_result_async()
        deadline = f.sent + SKILL_TIMEOUT
        if not self._wait(lambda: f.result.done(), deadline if until is None else min(until, deadline)):
            if time.monotonic() >= deadline:
                self._cancel_goal(f)
                return f"no answer within {SKILL_TIMEOUT:g} s"
            return "waiting"
        result = self._take_result(f)
        f.goal = None
        return "done" if result.success else result.reason

    def _take_result(self, f: Flight):
        """The result of the flight's current skill, into the inbox; the view it carries
        (what the robot saw at the skill's end, when it says) is the newest view."""
        result = f.result.result().result
        self.timings.append((time.monotonic() - f.asked, result.seconds))
        self.inbox[RESULTS].append({"skill": f.skills[f.index][0], "success": result.success,
                                    "reason": result.reason, "seconds": round(result.seconds, 4)})
        if result.seen.header.stamp.sec or result.seen.header.stamp.nanosec:
            self._take_view(result.seen)
        return result

    def _feedback(self, f: Flight, stage: str) -> None:
        f.stages.append(stage)
        self.inbox[FEEDBACK].append({"skill": f.skills[f.index][0], "stage": stage})

    def _wait(self, done, until: float) -> bool:
        while not done():
            left = until - time.monotonic()
            if left <= 0:
                return done()
            self._drain(min(0.05, left))
        return True

    def cancel(self) -> None:
        """Stop the action under way, if any: its skill is cancelled and the arms stay put."""
        f, self.flight = self.flight, None
        if f is not None and f.goal is not None:
            self._cancel_goal(f)

    def _cancel_goal(self, f: Flight) -> None:
        cancelling = f.goal.cancel_goal_async()
        until = time.monotonic() + 10.0
        self._wait(lambda: cancelling.done() and (f.result is None or f.result.done()), until)
        if f.result is not None and f.result.done():
            self._take_result(f)
        f.goal = None

    def in_flight(self) -> str | None:
        """The action under way from an earlier cycle, if any."""
        return self.flight.action if self.flight else None

    # -- the rest of the World ------------------------------------------------------------------
    def happen(self, cycle: int) -> list:
        return []

    def goal_achieved(self, goal) -> frozenset:
        return self.state

    def change(self, add=(), remove=()) -> frozenset:
        self.rest = (self.rest - set(remove)) | set(add)
        return self.observe()

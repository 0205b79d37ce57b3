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

Whom the agent listens to (midca.robot.trust): the link has a run id (the one it gave
the node it started; for a node started elsewhere, the run of the first valid view
heard), and takes views, feedback and results of that run only.  What it ignores is
logged on stderr, a few lines a kind every few seconds at most: views of another run
(the first of each run says that another robot node is on the domain; heard before the
agent starts, it refuses to start: RobotConflict), stale views (numbered, or stamped,
before one already taken on the topic: one node publishes them in order), objects the
domain does not describe (dropped from the view), and feedback and results of another
run or of no goal the node knows (a result is then asked for again).  Every
PEERS_EVERY seconds it also looks at the ROS 2 graph, and says when another agent or
more than one robot node is on the domain.
"""
from __future__ import annotations

import math
import os
import re
import sys
import time
from collections import deque
from dataclasses import dataclass, field

from midca.logic.domain import Domain, Transition
from midca.logic.vocabulary import Vocabulary
from midca.robot.protocol import OBJECTS, SKILL
from midca.robot.trust import Throttled, short

SKILL_TIMEOUT = 60.0        # seconds a skill may take
LOST_AFTER = 5.0            # seconds without a message from the robot: the robot is gone
HEAR_FIRST = 3.0            # seconds the link listens before the agent starts, so that another
                            # run's node on the domain is heard (discovery takes up to about 3 s)
INBOX_KEEP = 100            # messages kept per topic between two receive() calls
FEEDBACK, RESULTS = SKILL + "/feedback", SKILL + "/result"
NAME = re.compile(r"[a-z][A-Za-z0-9_]*")    # a plain Prolog atom, as the domain names objects
AGENT = "midca_agent"       # the agent's ROS 2 node, as the graph lists it
PEERS_EVERY = 1.0           # seconds between two looks at the ROS 2 graph for other agents and nodes
RESULT_TRIES = 10           # answers to a result request that are not the node's, before giving up
FOREIGN_KEPT = 20           # other runs told apart (and announced) at most; the rest are counted
MORE_RUNS = "(more runs)"   # ... together, under this name
ENDED = (4, 5, 6)           # action_msgs/GoalStatus: SUCCEEDED, CANCELED, ABORTED
UNKNOWN_STATUS = 0          # action_msgs/GoalStatus STATUS_UNKNOWN: a server that has no such goal


class RobotLost(RuntimeError):
    """The robot cannot be used: nothing from its node for LOST_AFTER seconds, or (the
    subclass RobotConflict) another run's node is on the domain at the start."""


class RobotConflict(RobotLost):
    """Another run's robot node publishes on this ROS 2 domain: this run does not start."""


def domain_id() -> str:
    return os.environ.get("ROS_DOMAIN_ID", "0")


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


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


class RobotLink:
    """The agent's ROS 2 node: the robot's objects in, its skill action out.

    `run` is the run id the robot node's messages must carry (None: the run of the first
    valid view heard, set by RobotWorld); only messages of that run show that the robot is
    there (`last_heard`)."""

    def __init__(self, context, run: str | None = None):
        import rclpy
        from rclpy.action import ActionClient
        from rclpy.executors import SingleThreadedExecutor
        from midca_msgs.action import Skill
        from midca_msgs.msg import ObjectsSeen
        self.node = rclpy.create_node(AGENT, context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.run = run
        self.opened = time.monotonic()
        self.arrived: deque = deque(maxlen=INBOX_KEEP)       # ObjectsSeen, oldest first
        self.last_heard = time.monotonic()
        self.node.create_subscription(ObjectsSeen, OBJECTS, self._seen, 10)
        self.Skill = Skill
        self.client = ActionClient(self.node, Skill, SKILL)

    def _seen(self, msg) -> None:
        self.arrived.append(msg)
        if self.run is None or msg.run == self.run:
            self.last_heard = time.monotonic()

    def peers(self) -> tuple[int, int]:
        """(other agents, robot nodes) on the domain, as the ROS 2 graph lists them: nodes
        named like this one besides it, and the most publishers of the objects' topic or
        servers of the skill action.  A process killed without a goodbye stays listed until
        its lease ends (about 20 s with Fast DDS)."""
        agents = sum(1 for name, _ in self.node.get_node_names_and_namespaces() if name == AGENT) - 1
        robots = max(self.node.count_publishers(OBJECTS),
                     self.node.count_services(SKILL + "/_action/send_goal"))
        return max(0, agents), robots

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
    tries: int = 0                    # answers to its result request that were not its node's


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
        self.last_seq = 0                                # its number (0: the node numbers none)
        self.topic_seq, self.topic_stamp = 0, (0, 0)     # the newest taken on the topic itself
        self.say = Throttled(_say)                       # what is ignored, a few lines a kind
        self.foreign: dict[str, int] = {}                # other runs heard -> their views ignored
        self.known = self._pieces(beliefs)               # the objects the domain describes
        self._looked, self._told = 0.0, (0, 1)           # the graph: when, and what was said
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
        self._look_around()
        if time.monotonic() - self.link.last_heard > LOST_AFTER:
            raise RobotLost(f"no message from the robot for {LOST_AFTER:g} s: the connection is lost")

    def _take_view(self, msg, from_result: bool = False) -> None:
        """Keep a view unless it is of another run, malformed or stale (each logged), or
        older than the one in hand (a view sent before a skill's result may arrive after
        the result's own: dropped, not logged); objects the domain does not describe are
        dropped from it (logged)."""
        run = msg.run
        if self.link.run is not None and run != self.link.run:
            self._foreign(run)
            return
        view, why = read_view(msg)
        if view is None:
            self.say("malformed messages", f"midca: ignored a malformed message on {OBJECTS}: {why[:80]}")
            return
        if self.link.run is None:                        # a node started elsewhere: its run is
            self.link.run = run                          # the one of the first valid view
        stamp, seq = (msg.header.stamp.sec, msg.header.stamp.nanosec), msg.seq
        if not from_result:                              # one node publishes its views in order
            if seq and seq <= self.topic_seq or not seq and stamp < self.topic_stamp:
                self.say("stale views", f"midca: ignored a stale view on {OBJECTS}: " + (
                    f"number {seq}, after {self.topic_seq}" if seq else
                    f"stamped {stamp[0]}.{stamp[1]:09d} s, after {self.topic_stamp[0]}.{self.topic_stamp[1]:09d} s"))
                return
            self.topic_seq, self.topic_stamp = max(seq, self.topic_seq), max(stamp, self.topic_stamp)
        if seq and seq <= self.last_seq or stamp < self.last_stamp:
            return                                       # late, or the one in hand again
        self.last_view, self.last_stamp, self.last_seq = self._described(view), stamp, max(seq, self.last_seq)
        self.inbox[OBJECTS].append(self.last_view)

    def _pieces(self, state) -> frozenset:
        """The names of the objects the domain's robot_piece/5 describes in a state (none:
        the domain says nothing of its pieces, and any object is taken)."""
        return frozenset(p[0] for p in self.vocabulary.pieces(state))

    def _described(self, view: dict) -> dict:
        """The view without the objects the domain does not describe (logged)."""
        unknown = [name for name in view["poses"] if self.known and name not in self.known]
        if not unknown:
            return view
        known = sorted(self.known)
        self.say("unknown objects", f"midca: ignored objects the domain does not describe in a view on "
                 f"{OBJECTS}: {', '.join(short(n) for n in unknown[:5])}{', ...' if len(unknown) > 5 else ''}"
                 f" (known: {', '.join(known[:10])}{', ...' if len(known) > 10 else ''})")
        return {"poses": {n: xyz for n, xyz in view["poses"].items() if n not in unknown},
                "held": [h for h in view["held"] if h not in unknown]}

    def _foreign(self, run: str) -> None:
        """A view of another run: the first of each run says that another robot node is on
        the domain; the rest are counted, and logged as ignored."""
        if run not in self.foreign and len(self.foreign) >= FOREIGN_KEPT:
            run = MORE_RUNS                              # counted together, not told apart
        if run not in self.foreign:
            self.foreign[run] = 0
            _say(f"midca: another robot node is on ROS_DOMAIN_ID={domain_id()}: views of run "
                 f"{short(run) or '(none)'} arrive on {OBJECTS}, and this run is {self.link.run}; "
                 "ignoring them (give each run a ROS_DOMAIN_ID of its own)")
            return
        self.foreign[run] = self.foreign.get(run, 0) + 1
        self.say("views of another run", f"midca: ignored a view of another run "
                 f"({short(run) or 'none'}) on {OBJECTS}")

    def _look_around(self) -> None:
        """Every PEERS_EVERY seconds: say when the graph lists more agents or robot nodes
        than it did (the ROS 2 domain is one run's, and another agent's skills reach every
        node; the node of another run refuses them)."""
        now = time.monotonic()
        if now - self._looked < PEERS_EVERY:
            return
        self._looked = now
        try:
            agents, robots = self.link.peers()
        except Exception:                                # the graph cannot be read just now
            return
        if agents > self._told[0]:
            _say(f"midca: {'another midca agent is' if agents == 1 else f'{agents} other midca agents are'}"
                 f" on ROS_DOMAIN_ID={domain_id()} (or was: a killed one stays listed for about 20 s); "
                 "two agents on one domain send their skills to the same robot nodes")
        if robots > self._told[1]:
            _say(f"midca: {robots} robot nodes publish {OBJECTS} or serve {SKILL} on ROS_DOMAIN_ID="
                 f"{domain_id()}; this agent takes only the messages of run {self.link.run or '(any)'}")
        self._told = (max(agents, self._told[0]), max(robots, self._told[1]))

    def wait_ready(self, timeout: float = 30.0, alive=None) -> None:
        """Wait for a first valid view and the skill action's server (the node may be
        starting), and at least HEAR_FIRST seconds since the link opened; `alive()`, when
        given, says whether the node's process still runs.  RobotConflict when views of
        another run were heard meanwhile."""
        deadline = time.monotonic() + timeout
        self.link.last_heard = time.monotonic()
        heard_enough = lambda: time.monotonic() >= self.link.opened + HEAR_FIRST      # noqa: E731
        while time.monotonic() < deadline and not (self.last_view and self.link.client.server_is_ready()
                                                   and heard_enough()):
            if alive is not None and not alive():
                raise RobotLost("the robot node stopped before it was ready")
            self.link.last_heard = time.monotonic()      # silence is expected while it starts
            self._drain(0.1)
        if self.last_view is None or not self.link.client.server_is_ready():
            raise RobotLost(f"no robot node answered within {timeout:g} s")
        if self.foreign:
            others = ", ".join(short(r) or "(none)" for r in self.foreign)
            raise RobotConflict(f"another robot node is on ROS_DOMAIN_ID={domain_id()} (run {others}; this "
                                f"run is {self.link.run}): two runs on one domain would take each other's "
                                "skills; stop the other run, or give this one a ROS_DOMAIN_ID of its own")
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
            f.asked, f.tries = time.monotonic(), 0
            sending = self.link.client.send_goal_async(
                self.link.Skill.Goal(skill=name, args=list(args), run=self.link.run or ""),
                feedback_callback=lambda m, f=f: self._feedback(f, m.feedback))
            if not self._wait(lambda: sending.done(), time.monotonic() + 10.0):
                return "the robot did not take the skill within 10 s"
            f.goal, f.sent = sending.result(), time.monotonic()
            if not f.goal.accepted:
                f.goal = None
                return "the robot refused the skill"
            f.result = f.goal.get_result_async()
        deadline = f.sent + SKILL_TIMEOUT
        limit = deadline if until is None else min(until, deadline)
        while True:
            if f.result is None:                   # asked again once the goal has ended
                ready = lambda: f.goal.status in ENDED                  # noqa: E731
            else:
                ready = lambda: f.result.done()                         # noqa: E731
            if not self._wait(ready, limit):
                if time.monotonic() >= deadline:
                    self._cancel_goal(f)
                    return f"no answer within {SKILL_TIMEOUT:g} s"
                return "waiting"
            if f.result is None:
                f.result = f.goal.get_result_async()
                continue
            result = self._take_result(f)
            if result is not None:
                break
            f.result, f.tries = None, f.tries + 1
            if f.tries >= RESULT_TRIES:
                f.goal = None
                return (f"no result from the robot node of this run in {RESULT_TRIES} answers "
                        "(another node answers on the domain)")
        f.goal = None
        return "done" if result.success else result.reason

    def _ours(self, answer) -> bool:
        """Whether a result request's answer is the node's of this run: a server that does
        not know the goal (another node on the domain) answers STATUS_UNKNOWN at once, and
        a result names its run."""
        if answer.status == UNKNOWN_STATUS:
            why = "its server does not know the goal"
        elif self.link.run is not None and answer.result.run != self.link.run:
            why = f"it is of another run ({short(answer.result.run) or 'none'})"
        else:
            return True
        self.say("results of another node", f"midca: ignored an answer to a skill's result request: {why}")
        return False

    def _take_result(self, f: Flight):
        """The result of the flight's current skill, into the inbox, or None when the answer
        is not the node's of this run (logged); the view it carries (what the robot saw at
        the skill's end, when it says) is the newest view."""
        answer = f.result.result()
        if not self._ours(answer):
            return None
        result = answer.result
        self.timings.append((time.monotonic() - f.asked, result.seconds))
        self.inbox[RESULTS].append({"skill": f.skills[f.index][0], "success": result.success,
                                    "reason": result.reason, "seconds": round(result.seconds, 4)})
        if result.seen.header.stamp.sec or result.seen.header.stamp.nanosec:
            self._take_view(result.seen, from_result=True)
        return result

    def _feedback(self, f: Flight, feedback) -> None:
        """A stage of the skill in flight (rclpy passes only feedback of its goal id), unless
        it names another run (logged)."""
        if self.link.run is not None and feedback.run != self.link.run:
            self.say("feedback of another run", "midca: ignored feedback of another run "
                     f"({short(feedback.run) or 'none'}) for the skill in flight")
            return
        f.stages.append(feedback.stage)
        self.inbox[FEEDBACK].append({"skill": f.skills[f.index][0], "stage": feedback.stage})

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
        if f.result is None:                     # its result is to be asked for again
            self._wait(lambda: cancelling.done() and f.goal.status in ENDED, until)
            f.result = f.goal.get_result_async()
        self._wait(lambda: cancelling.done() and f.result.done(), until)
        if f.result.done():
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
        self.known = self._pieces(self.rest | self.state)     # an object added is described now
        return self.observe()

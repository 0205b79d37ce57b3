"""The world on a robot: the agent's world interface (as midca.cycle.world.SimWorld) over ROS 2.

Messages arrive on subscriptions; `receive` hands them to Perceive (memory's inbox),
and `observe` turns the latest object poses into state atoms with the domain's
perceived/3.  `operationalise` gives an action's robot skills by the domain's
robot_skills/2 (Plan records them); `act` sends them one by one and waits for each
one's feedback.  A failed or timed-out skill fails the action, which the agent sees as
a discrepancy: it perceives again and re-plans.  Actions with no robot skills
(searching, apprehending) are applied with the domain's operators, as the built-in
world does.

Incoming messages.  Every message is checked (`parse_view`, `parse_feedback`) before
anything uses it: a view's names go into a Prolog query text, so they must be plain
atoms, and its coordinates finite numbers.  A malformed message is logged with one
line on stderr and ignored: it neither changes the view nor ends a skill's wait.  It
does count as heard, though: it shows that the node is there and the link works, and
what is wrong with it is on stderr, so calling the connection lost would mislead.

Whoever takes messages from DDS (`observe`, a skill's wait, `receive`), the valid ones
go into one buffer per topic, which `receive` hands out and empties; so a view drained
by `observe` inside `act` is still handed out by the next `receive`, and nothing is
handed out twice.  `observe` always uses the newest valid view taken so far, which may
be newer than the last one `receive` handed out (it is then in the next `receive`).
A buffer keeps the newest INBOX_KEEP messages of its topic: a minute-long skill at
10 Hz would otherwise pile up 600 views for one Perceive.
"""
import json
import math
import re
import sys
import time
from collections import deque

from midca.logic.domain import Domain, Transition
from midca.logic.vocabulary import Vocabulary
from midca.robot import transport as t

SKILL_TIMEOUT = 60.0        # seconds a skill may take
LOST_AFTER = 5.0            # seconds without a message from the robot: the robot is gone
INBOX_KEEP = 100            # messages kept per topic between two receive() calls

OBJECTS, FEEDBACK, SKILL = "/robot/objects", "/robot/feedback", "/robot/skill"
NAME = re.compile(r"[a-z][A-Za-z0-9_]*")    # a plain Prolog atom, as the domain names objects


class RobotLost(RuntimeError):
    """No message from the robot node for LOST_AFTER seconds."""


# --- checking what arrives ----------------------------------------------------------

def _json_object(text):
    try:
        value = json.loads(text)
    except (TypeError, ValueError, RecursionError):
        return None
    return value if isinstance(value, dict) else None


def _is_name(x) -> bool:
    return isinstance(x, str) and NAME.fullmatch(x) is not None


def _is_int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)        # JSON true is no number


def _is_finite(x) -> bool:
    try:
        return (_is_int(x) or isinstance(x, float)) and math.isfinite(x)
    except OverflowError:                                        # an int beyond any float
        return False


def _is_xyz(p) -> bool:
    return isinstance(p, list) and len(p) == 3 and all(map(_is_finite, p))


def parse_view(text) -> dict | None:
    """{"poses": {name: [x, y, z]}, "held": [name]} from a /robot/objects message, or None."""
    view = _json_object(text)
    if view is None:
        return None
    poses, held = view.get("poses"), view.get("held")
    if not (isinstance(poses, dict) and isinstance(held, list)):
        return None
    if not (all(_is_name(n) and _is_xyz(p) for n, p in poses.items()) and all(map(_is_name, held))):
        return None
    return {"poses": {n: [float(c) for c in p] for n, p in poses.items()}, "held": list(held)}


def parse_feedback(text) -> dict | None:
    """{"id", "code", "reason"} from a /robot/feedback message (code 0..3), or None."""
    f = _json_object(text)
    if f is None or not _is_int(f.get("id")) or not _is_int(f.get("code")):
        return None
    reason = f.get("reason", "")
    if not (0 <= f["code"] <= 3 and isinstance(reason, str)):
        return None
    return {"id": f["id"], "code": f["code"], "reason": reason}


def _ignored(topic: str, text) -> None:
    print(f"midca: ignored a malformed message on {topic}: {str(text)[:80]!r}", file=sys.stderr)


# --- the world ------------------------------------------------------------------------

class RobotWorld:
    """The agent's world on a robot node (a `midca.cycle.world.World`): views in, skills out."""
    def __init__(self, domain: Domain, beliefs, bus):
        self.domain = domain
        self.vocabulary = Vocabulary(domain)
        self.bus = bus
        self.rest = self.vocabulary.unseen(beliefs)      # what the robot's view cannot tell
        self.objects = bus.subscription(OBJECTS, t.String_)
        self.feedback = bus.subscription(FEEDBACK, t.String_)
        self.commands = bus.publisher(SKILL, t.String_)
        self.inbox = {OBJECTS: deque(maxlen=INBOX_KEEP), FEEDBACK: deque(maxlen=INBOX_KEEP)}
        self.events: list = []
        self.last_view, self.last_heard = None, time.monotonic()
        self.next_id = 0
        self.state = frozenset(beliefs)

    def wait_ready(self, timeout: float = 30.0, alive=None) -> None:
        """Wait for a first valid view and a listener of commands (the node may be starting).

        `alive()`, when given, says whether the node's process still runs: one that has
        exited will never answer, so there is no point waiting out the timeout.
        """
        deadline = time.monotonic() + timeout
        while self.last_view is None and time.monotonic() < deadline:
            if alive is not None and not alive():
                raise RobotLost("the robot node stopped before it was ready")
            self.objects.wait(0.5)
            self._take_views()
        if self.last_view is None or not self.commands.wait_for_subscribers(1, timeout=10):
            raise RobotLost(f"no robot node answered within {timeout:g} s")
        self.state = self.observe()

    def _take(self, subscription, parse) -> list[dict]:
        """The valid messages that arrived on a subscription; they go into its inbox too."""
        valid = []
        for msg in subscription.take():
            self.last_heard = time.monotonic()          # malformed or not, the node is there
            parsed = parse(msg.data)
            if parsed is None:
                _ignored(subscription.topic, msg.data)
            else:
                valid.append(parsed)
        self.inbox[subscription.topic].extend(valid)
        return valid

    def _take_views(self) -> None:
        views = self._take(self.objects, parse_view)
        if views:
            self.last_view = views[-1]

    def _drain(self) -> None:
        self._take_views()
        if time.monotonic() - self.last_heard > LOST_AFTER:
            raise RobotLost(f"no message from the robot for {LOST_AFTER:g} s: the connection is lost")

    def receive(self) -> dict[str, list]:
        """The valid messages taken since the last call, by topic (only topics that had some)."""
        self._take(self.feedback, parse_feedback)
        self._drain()
        out = {topic: list(messages) for topic, messages in self.inbox.items() if messages}
        for messages in self.inbox.values():
            messages.clear()
        return out

    def observe(self) -> frozenset:
        """The state from the newest valid view; until there is one, the beliefs it started with."""
        self._drain()
        if self.last_view is None:
            return self.state
        self.state = self.rest | self.vocabulary.perceived(self.rest, self.last_view["poses"],
                                                          self.last_view["held"])
        return self.state

    def operationalise(self, action: str) -> list:
        """The robot skills the domain's robot_skills/2 gives for an action ([] if none)."""
        return self.vocabulary.skills(self.state, action)

    def act(self, action: str, skills=None) -> Transition:
        """Carry an action out with its skills (operationalised now when not given)."""
        skills = self.operationalise(action) if skills is None else skills
        if not skills:                              # no robot needed: the operators' γ
            result = self.domain.apply(self.state, [action])
            if result.ok:
                self.rest = self.vocabulary.unseen(result.state)
                self.state = result.state
            return result
        before = self.state
        for name, args in skills:
            ok, reason = self.run(name, args)
            if not ok:
                return Transition(False, self.observe(), 1, action, f"the robot's {name} failed: {reason}")
        self.observe()
        # What the action should have done, by the operators (γ), as the built-in world
        # answers: what it did is perceived, and a difference (a block dropped on the way)
        # is the discrepancy the next Perceive notes.
        predicted = self.domain.apply(before, [action])
        return predicted if predicted.ok else Transition(True, self.state)

    def run(self, skill: str, args: list) -> tuple[bool, str]:
        """Send one skill command and wait for its end (complete or failed); (ok, reason)."""
        self.next_id += 1
        command_id = self.next_id
        self.commands.publish(t.String_(json.dumps({"id": command_id, "skill": skill, "args": args})))
        deadline = time.monotonic() + SKILL_TIMEOUT
        while time.monotonic() < deadline:
            if self.feedback.wait(0.5):
                for f in self._take(self.feedback, parse_feedback):
                    if f["id"] == command_id and f["code"] in (2, 3):
                        return f["code"] == 2, f["reason"]
            self._drain()                            # raises RobotLost when the robot is gone
        return False, f"no answer within {SKILL_TIMEOUT:g} s"

    def happen(self, cycle: int) -> list:
        return []

    def goal_achieved(self, goal) -> frozenset:
        return self.state

    def change(self, add=(), remove=()) -> frozenset:
        self.rest = (self.rest - set(remove)) | set(add)
        return self.observe()

"""The world on a robot: the agent's world interface (as midca.world.SimWorld) over ROS 2.

Messages arrive on subscriptions (the buffers); `observe` drains them and turns the
latest object poses into state atoms with the domain's perceived/3; `act` turns an
action into robot skills with the domain's robot_skills/2, sends each and waits for
its feedback.  A failed or timed-out skill fails the action, which the agent sees as
a discrepancy: it perceives again and re-plans.  Actions with no robot skills
(searching, apprehending) are applied with the domain's operators, as the built-in
world does.
"""
import json
import time

from midca.domain import Domain, Transition
from midca.robot import transport as t

SKILL_TIMEOUT = 60.0        # seconds a skill may take
LOST_AFTER = 5.0            # seconds without object poses: the robot is gone


GEOMETRIC = ("on(", "ontable(", "clear(", "holding(", "handempty")   # what the robot's view says


class RobotLost(RuntimeError):
    """No message from the robot node for LOST_AFTER seconds."""


class RobotWorld:
    def __init__(self, domain: Domain, beliefs, bus):
        self.domain = domain
        self.bus = bus
        self.rest = frozenset(a for a in beliefs if not a.startswith(GEOMETRIC))
        self.objects = bus.subscription("/robot/objects", t.String_)
        self.feedback = bus.subscription("/robot/feedback", t.String_)
        self.commands = bus.publisher("/robot/skill", t.String_)
        self.events: list = []
        self.last_view, self.last_heard = None, time.monotonic()
        self.next_id = 0
        self.state = frozenset(beliefs)

    def wait_ready(self, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while self.last_view is None and time.monotonic() < deadline:
            self.objects.wait(0.5)
            self._drain()
        if self.last_view is None or not self.commands.wait_for_subscribers(1, timeout=10):
            raise RobotLost(f"no robot node answered within {timeout:g} s")
        self.state = self.observe()

    def _drain(self) -> None:
        for msg in self.objects.take():
            try:
                self.last_view = json.loads(msg.data)
                self.last_heard = time.monotonic()
            except ValueError:
                print(f"midca: ignored a malformed object message: {msg.data[:80]!r}")
        if time.monotonic() - self.last_heard > LOST_AFTER:
            raise RobotLost(f"no message from the robot for {LOST_AFTER:g} s: the connection is lost")

    def observe(self) -> frozenset:
        self._drain()
        poses = ",".join(f"pose({n},{x:.4f},{y:.4f},{z:.4f})"
                         for n, (x, y, z) in sorted(self.last_view["poses"].items()))
        held = ",".join(self.last_view["held"])
        atoms = self.domain.ask(self.rest, f"perceived([{poses}], [{held}], Atoms)", 1)[0]["Atoms"]
        self.state = self.rest | frozenset(atoms)
        return self.state

    def act(self, action: str) -> Transition:
        skills = self.domain.ask(self.state, f"robot_skills({action}, Skills)", 1)
        if not skills:                              # no robot needed: the operators' γ
            result = self.domain.apply(self.state, [action])
            if result.ok:
                self.rest = frozenset(a for a in result.state if not a.startswith(GEOMETRIC))
                self.state = result.state
            return result
        for name, args in skills[0]["Skills"]:
            ok, reason = self.run(name, args)
            if not ok:
                return Transition(False, self.observe(), 1, action, f"the robot's {name} failed: {reason}")
        self.observe()
        return Transition(True, self.state)

    def run(self, skill: str, args: list) -> tuple[bool, str]:
        self.next_id += 1
        command_id = self.next_id
        self.commands.publish(t.String_(json.dumps({"id": command_id, "skill": skill, "args": args})))
        deadline = time.monotonic() + SKILL_TIMEOUT
        while time.monotonic() < deadline:
            if self.feedback.wait(0.5):
                for msg in self.feedback.take():
                    f = json.loads(msg.data)
                    if f.get("id") == command_id and f.get("code") in (2, 3):
                        self.last_heard = time.monotonic()
                        return f["code"] == 2, f.get("reason", "")
            self._drain()                            # raises RobotLost when the robot is gone
        return False, f"no answer within {SKILL_TIMEOUT:g} s"

    def happen(self, cycle: int) -> list:
        return []

    def goal_achieved(self, goal) -> frozenset:
        return self.state

    def change(self, add=(), remove=()) -> frozenset:
        self.rest = (self.rest - set(remove)) | set(add)
        return self.observe()

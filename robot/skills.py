"""The robot's skills over a `Sim`, as the domain's robot_skills/2 names them: objects, or `table`.

`Skills.run(name, args)` carries one skill out and returns a `SkillResult`; what the arm
is doing is `stage`, for whoever reports progress.  The node chooses the arm (the one on
the object's side, or the one holding a piece) and, for the table, a free spot; a piece
is put down in three skills (reach_above, reach, release), so the place it is to rest at
is kept between them.  Faults are injected here, seeded: a skill that always fails, a
piece dropped after it is raised.  No ROS here: the node (robot/node.py) serves these.
"""
from __future__ import annotations

import random

from midca.robot.protocol import SKILLS, TABLE
from midca.robot.sim import APPROACH, LIFT, Sim, SkillResult


class Skills:
    """The skills of one simulated robot, and the little they remember between skills."""

    def __init__(self, sim: Sim, seed: int = 0, drop_prob: float = 0.0, fail_skill: str = ""):
        self.sim = sim
        self.rng = random.Random(seed)
        self.drop_prob, self.fail_skill = drop_prob, fail_skill
        self.arm: str | None = None               # the hand the current action uses
        self.placing: tuple | None = None         # where the piece being put down is to rest
        self.stage = ""

    def run(self, name: str, args: list[str]) -> SkillResult:
        """Carry a skill out; what it did, or why not (an unknown skill or object included)."""
        if fault := self.refusal(name, args):
            return SkillResult(False, fault)
        self.stage = f"{name} {' '.join(args)}".strip()
        try:
            return getattr(self, {"raise": "raise_"}.get(name, name))(*args)
        except ValueError as e:               # e.g. no free place left on the table
            return SkillResult(False, str(e))

    def refusal(self, name: str, args: list[str]) -> str:
        """Why the skill is not even tried, or ''."""
        if name == self.fail_skill:
            return f"{name} failed (fault injected)"
        if name not in SKILLS:
            return f"unknown skill {name!r}; known: {', '.join(SKILLS)}"
        if len(args) != SKILLS[name]:
            return f"{name} takes {SKILLS[name]} object name(s), not {list(args)!r}"
        if args and args[0] != TABLE and args[0] not in self.sim.objects:
            return f"unknown object {args[0]!r}; known: {', '.join(sorted(self.sim.objects))}, {TABLE}"
        return ""

    def holding_arm(self) -> str | None:
        return next((arm for arm, held in self.sim.held.items() if held), None)

    # -- the skills -----------------------------------------------------------------------
    def reach_above(self, target: str) -> SkillResult:
        """Empty-handed: above the object, hand open and turned to close on it.  Holding a
        piece: with the piece above where it is to rest, on the object or on the table."""
        arm = self.holding_arm()
        if arm is None:
            if target == TABLE:
                return SkillResult(False, "the hands hold nothing to put on the table")
            self.arm = self.sim.arm_for(target)
            return self.sim.approach(self.arm, target)
        self.arm, piece = arm, self.sim.held[arm]
        if target == TABLE:
            width = self.sim.objects[piece].width
            try:
                spot = self.sim.free_spot(width, side=arm)
            except ValueError:                      # this side is full: anywhere will do
                spot = self.sim.free_spot(width)
            self.placing = self.sim.rest_on(piece, None, spot)
        else:
            self.placing = self.sim.rest_on(piece, target)
        return self.sim.carry_over(arm, self.placing)

    def reach(self, target: str) -> SkillResult:
        """Down from reach_above: around the object, or the piece just above its place."""
        if self.arm is None or (self.sim.held[self.arm] and self.placing is None):
            return SkillResult(False, f"reach {target}: reach_above {target} comes first")
        if self.sim.held[self.arm] is None:
            return self.sim.descend(self.arm, target)
        return self.sim.lower_to(self.arm, self.placing)

    def grasp(self, target: str) -> SkillResult:
        if self.arm is None:
            return SkillResult(False, f"grasp {target}: reach_above {target} comes first")
        return self.sim.take(self.arm, target)

    def raise_(self) -> SkillResult:
        """Lift what is held (which may then drop: drop_prob), or the empty hand clear."""
        if self.arm is None:
            return SkillResult(False, "raise: no hand has been used yet")
        held = self.sim.held[self.arm]
        result = self.sim.raise_(self.arm, LIFT if held else APPROACH)
        if result and held and self.rng.random() < self.drop_prob:
            self.sim.release(self.arm)                    # a piece dropped in transit
        return result

    def release(self) -> SkillResult:
        """Let go of the piece; it must come to rest where reach_above meant it to."""
        if self.arm is None or self.placing is None or self.sim.held[self.arm] is None:
            return SkillResult(False, "release: no piece is being put down")
        place, self.placing = self.placing, None
        return self.sim.let_go(self.arm, place)

    def home(self) -> SkillResult:
        """Back to the ready pose: a hand left over a stack is in the other hand's way."""
        if self.arm is None:
            return SkillResult(True, "")
        return self.sim.home(self.arm)

    def point(self, target: str) -> SkillResult:
        if target == TABLE:
            return SkillResult(False, "point: name an object")
        self.arm = self.sim.arm_for(target)
        return self.sim.point(self.arm, self.sim.pose(target))

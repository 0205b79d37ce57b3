"""Act (γ): carry out the plan's next action; expect the state γ predicts."""
from __future__ import annotations

from midca.cycle.goals import split
from midca.cycle.memory import RECENT
from midca.cycle.phase import Phase


class Act(Phase):
    """Send the next action (with its skills, on a robot) to the world.  What γ(s, α) predicts
    is expected; the next Interpret compares it with what is perceived.  An action the world
    refuses empties the plan, so that Plan plans again.

    A robot may still be carrying an action out when the cycle's wait is up: it stays
    `acting`, nothing is expected of it yet, and the next cycle goes on with it, unless the
    plan no longer starts with it (the goal it served was changed or dropped): then it is
    cancelled, and the robot stops where it is."""
    name = "act"
    reads = ("plan", "plan_for", "state", "actions", "actions_sent", "skills", "acting", "performed")
    writes = ("plan", "expected", "actions", "actions_sent", "skills", "acting", "performed")
    after = ("plan",)

    def run(self, mem, ctx):
        steps = mem.get("plan") or []
        out = {}
        acting = mem.get("acting")
        if acting is not None and (not steps or steps[0] != acting):
            ctx.world.cancel()
            mem.set("acting", None)
            out["cancelled"] = acting
        if not steps:
            mem.set("expected", mem.get("state"))
            return {"action": None, **out}
        action, rest = steps[0], steps[1:]
        skills = mem.get("skills") or []
        aligned = len(skills) == len(steps)          # else the world operationalises it now
        if mem.get("acting") is None:
            mem.set("actions", [*(mem.get("actions") or [])[1 - RECENT:], action])
            mem.set("actions_sent", (mem.get("actions_sent") or 0) + 1)
        t = ctx.world.act(action, skills[0] if aligned else None)
        if t.pending:
            mem.set("acting", action)
            mem.set("expected", None)                # nothing to expect of it halfway
            return {"action": action, "under_way": True, **out}
        mem.set("acting", None)
        mem.set("skills", skills[1:] if aligned else [])
        if not t.ok:
            mem.set("plan", [])
            mem.set("expected", mem.get("state"))
            return {"action": action, "failed": t.reason, **out}
        mem.set("plan", rest)
        mem.set("expected", t.state)
        goal = mem.get("plan_for")
        if not rest and goal is not None and split(goal)[0]:   # the goal's tasks are done
            mem.set("performed", (mem.get("performed") or ()) + (goal,))
            out["performed"] = list(goal)
        return {"action": action, **out}

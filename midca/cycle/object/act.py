"""Act (γ): carry out the plan's next action; expect the state γ predicts."""
from __future__ import annotations

from midca.cycle.phase import Phase


class Act(Phase):
    """Send the next action (with its skills, on a robot) to the world.  What γ(s, α) predicts
    is expected; the next Interpret compares it with what is perceived.  An action the world
    refuses empties the plan, so that Plan plans again."""
    name = "act"
    reads = ("plan", "state", "actions", "skills")
    writes = ("plan", "expected", "actions", "skills")
    after = ("plan",)

    def run(self, mem, ctx):
        steps = mem.get("plan") or []
        if not steps:
            mem.set("expected", mem.get("state"))
            return {"action": None}
        action, rest = steps[0], steps[1:]
        skills = mem.get("skills") or []
        aligned = len(skills) == len(steps)          # else the world operationalises it now
        t = ctx.world.act(action, skills[0] if aligned else None)
        mem.set("skills", skills[1:] if aligned else [])
        mem.set("actions", (mem.get("actions") or []) + [action])
        if not t.ok:
            mem.set("plan", [])
            mem.set("expected", mem.get("state"))
            return {"action": action, "failed": t.reason}
        mem.set("plan", rest)
        mem.set("expected", t.state)
        return {"action": action}

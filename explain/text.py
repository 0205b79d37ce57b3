"""Explanations as text for people: ranked, each with its derivation trees and its goals."""
from __future__ import annotations

from midca.explain import Explanations


def render(result: Explanations, most: int | None = None) -> list[str]:
    """Lines that show the observations, their symptoms, and the explanations best first.

    Cycles are shown only when the history holds more than one."""
    cycles = {c for c, _ in result.symptoms}
    at = (lambda c: f" at cycle {c}") if len(cycles) > 1 else (lambda c: "")
    lines = [f"observed {o}{at(c)}: {symptom}" for (c, o), symptom in result.symptoms.items()]
    if result.unexplained:
        lines.append("no explanation for " + ", ".join(f"{o}{at(c)}" for c, o in result.unexplained)
                     + (": nothing in the patterns or the events accounts for it" if len(result.unexplained) == 1
                        else ": nothing in the patterns or the events accounts for them"))
    if not result:
        return lines
    shown = list(result)[:most] if most else list(result)
    for i, e in enumerate(shown, 1):
        lines.append("")
        lines.append(f"{i}. cost {e.cost}: {', '.join(e.assumptions(len(cycles) > 1)) or 'nothing assumed'}")
        for c, o in e.observations:
            tree = e.tree(o, c)
            tree[0] = tree[0].replace(o, o + at(c), 1) if at(c) else tree[0]
            lines += ["   " + line for line in tree]
        for g in e.goals:
            lines.append(f"   goal {g.goal}   priority {g.priority}, counters {g.counters}")
    if most and len(result) > most:
        lines.append("")
        lines.append(f"({len(result) - most} more explanations; --all shows them)")
    return lines

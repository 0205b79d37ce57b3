"""Explanations as text for people: ranked, each with its derivation tree and its goals."""
from __future__ import annotations

from midca.explain import Explanations


def render(result: Explanations, expected=(), most: int | None = None) -> list[str]:
    """Lines that show the observations, their symptoms, and the explanations best first."""
    lines = []
    for o, symptom in result.symptoms.items():
        lines.append(f"observed {o}: {symptom}")
    if not result:
        lines.append("no explanation: nothing in the patterns accounts for "
                     + ", ".join(result.unexplained))
        return lines
    shown = list(result)[:most] if most else list(result)
    for i, e in enumerate(shown, 1):
        hyps = ", ".join(h for h, _ in e.hypotheses) or "nothing assumed"
        lines.append("")
        lines.append(f"{i}. cost {e.cost}: {hyps}")
        for o in e.observations:
            lines += ["   " + line for line in e.tree(o)]
        for g in e.goals:
            lines.append(f"   goal {g.goal}   priority {g.priority}, counters {g.counters}")
    if most and len(result) > most:
        lines.append("")
        lines.append(f"({len(result) - most} more explanations; --all shows them)")
    return lines

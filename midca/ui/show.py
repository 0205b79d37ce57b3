"""Pictures in text: states drawn as stacks on a table, side by side."""
from __future__ import annotations


def draw_stacks(stacks: list[list[str]]) -> list[str]:
    """Lines that draw stacks (lists bottom first) standing on a table, ordered by bottom piece."""
    if not stacks:
        return ["(nothing on the table)"]
    stacks = sorted(stacks, key=lambda t: t[0])
    width = max(len(b) for t in stacks for b in t) + 2
    height = max(map(len, stacks))
    rows = []
    for level in range(height - 1, -1, -1):
        cells = [f"[{t[level]}]".center(width + 1) if level < len(t) else " " * (width + 1)
                 for t in stacks]
        rows.append(" ".join(cells).rstrip())
    rows.append("=" * ((width + 2) * len(stacks)))
    return rows


def side_by_side(left: list[str], right: list[str], gap: str = "   ->   ") -> list[str]:
    """Two pictures next to each other, bottoms aligned."""
    height = max(len(left), len(right))
    left = [""] * (height - len(left)) + left
    right = [""] * (height - len(right)) + right
    width = max(map(len, left))
    middle = height - 1
    return [f"{l:<{width}}{gap if i == middle else ' ' * len(gap)}{r}".rstrip()
            for i, (l, r) in enumerate(zip(left, right))]

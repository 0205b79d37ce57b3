"""What is wrong in a user's file or input, as `file:line: message` findings."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Iterable


@dataclass(frozen=True, order=True)
class Finding:
    """One problem in a user's file."""
    file: str
    line: int
    message: str
    severity: str = "error"

    def __str__(self) -> str:
        where = shown_path(self.file) + (f":{self.line}" if self.line else "")
        tag = "" if self.severity == "error" else f"{self.severity}: "
        return f"{where}: {tag}{self.message}"


class KbError(Exception):
    """A knowledge base or problem cannot be used; `findings` say where and why."""

    def __init__(self, findings: Iterable[Finding] | str):
        self.findings = [Finding("", 0, findings)] if isinstance(findings, str) else list(findings)
        super().__init__("\n".join(str(f).lstrip(": ") for f in self.findings))


def shown_path(path: str) -> str:
    try:
        rel = os.path.relpath(path)
        return rel if not rel.startswith("..") else path
    except ValueError:
        return path

"""What is wrong in a user's file or input: `file:line: message` findings, and the
exit code of the `midca` command carried by the error's type (0 success, 1 the job
failed, 2 bad usage), so that no caller reads a message to decide."""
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


class MidcaError(Exception):
    """An error the user can act on: `midca` says it, with no traceback, and exits with `exit_code`."""
    exit_code = 1


class UsageError(MidcaError):
    """Bad usage: an option out of range, a file that is not there, a file not to overwrite."""
    exit_code = 2


class KbError(MidcaError):
    """A knowledge base or problem cannot be used; `findings` say where and why."""

    def __init__(self, findings: Iterable[Finding] | str):
        self.findings = [Finding("", 0, findings)] if isinstance(findings, str) else list(findings)
        super().__init__("\n".join(str(f).lstrip(": ") for f in self.findings))


class UnknownName(KbError):
    """A name that is none of the known ones (the message lists them): bad usage."""
    exit_code = 2


class UnknownDomain(UnknownName):
    """A domain name that is neither a folder nor one that ships with midca."""


class UnknownPlanner(UnknownName):
    """A planner name that is not in `midca.planners.PLANNERS`."""


def shown_path(path: str) -> str:
    try:
        rel = os.path.relpath(path)
        return rel if not rel.startswith("..") else path
    except ValueError:
        return path

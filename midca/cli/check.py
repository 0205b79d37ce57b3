"""`midca check DOMAIN`: lint a domain, one finding a line as `file:line: message`."""
from __future__ import annotations

import argparse
import sys

HELP = ("lint a domain: syntax, undefined predicates, unknown tasks, "
        "unbound effect variables, unsafe ASP rules")
EXAMPLES = ["midca check kb/domains/blocksworld", "midca check my_domain/"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain folder (or a name under kb/domains/)")


def run(args: argparse.Namespace) -> int:
    from midca.domain import Domain
    from midca.errors import shown_path
    domain = Domain.load(args.domain, strict=False)
    for f in domain.findings:
        print(f)
    errors, warnings = len(domain.errors), len(domain.findings) - len(domain.errors)
    where = shown_path(str(domain.folder))
    summary = f"{where}: {errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}"
    print(summary if domain.findings else f"{where}: clean", file=sys.stderr)
    return 1 if errors else 0

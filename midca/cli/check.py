"""`midca check DOMAIN`: lint a domain, one finding a line as `file:line: message`."""
from __future__ import annotations

import argparse
import sys

HELP = ("lint a domain: syntax, undefined predicates, unknown tasks, unbound effect "
        "variables, unsafe ASP rules, explanation patterns against the domain's events, and "
        "what the agent needs to run it")
EXAMPLES = ["midca check kb/domains/blocksworld", "midca check my_domain/"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain folder (or a name under kb/domains/)")


def run(args: argparse.Namespace) -> int:
    from midca.logic.domain import Domain
    from midca.errors import shown_path
    from midca.explain.lint import lint_patterns
    from midca.logic.vocabulary import agent_findings
    domain = Domain.load(args.domain, strict=False)
    domain.findings = sorted(domain.findings + lint_patterns(domain) + agent_findings(domain))
    for f in domain.findings:
        print(f)
    errors, warnings = len(domain.errors), len(domain.findings) - len(domain.errors)
    where = shown_path(str(domain.folder))
    summary = f"{where}: {errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}"
    print(summary if domain.findings else f"{where}: clean", file=sys.stderr)
    return 1 if errors else 0

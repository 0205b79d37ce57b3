"""`midca learn DOMAIN`: goal rules learned from the domain's examples, into its learned.pl."""
from __future__ import annotations

import argparse
import sys

HELP = ("learn goal-formulation rules from a domain's labelled examples "
        "(examples/*.pl) and write them to its learned.pl")
EXAMPLES = ["midca learn gridworld", "midca learn my_domain/"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("domain", help="a domain name or folder")


def run(args: argparse.Namespace) -> int:
    from midca.logic.domain import resolve_domain
    from midca.errors import shown_path
    from midca.learn import write_rules
    out, rules, reasons = write_rules(resolve_domain(args.domain))
    for r in rules:
        print(r)
    for why in reasons:
        print(f"midca learn: {why}", file=sys.stderr)
    print(f"wrote {shown_path(str(out))}: {len(rules)} rule{'s' * (len(rules) != 1)}", file=sys.stderr)
    return 0 if rules else 1

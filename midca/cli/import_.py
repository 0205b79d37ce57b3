"""`midca import hddl|pddl DOMAIN [PROBLEM ...] -o DIR`: a midca domain folder from HDDL or PDDL.

The translation (`midca.lang`) writes DIR/domain.pl, DIR/names.pl and DIR/problems/<stem>.pl
for each problem; what it cannot translate is an error at its file and line, and a file
of DIR that midca import did not write is never overwritten without --force."""
from __future__ import annotations

import argparse

HELP = "translate an HDDL or PDDL domain and its problems into a midca domain folder"
DESCRIPTION = (HELP + ":\nDIR/domain.pl (types, predicates, operators, methods), DIR/names.pl (the "
               "source's\nspelling of the names midca spells otherwise) and DIR/problems/STEM.pl for "
               "each problem.\nWhat cannot be translated (conditional effects, numeric fluents, durative "
               "actions,\n...) is an error at its file and line; a file of DIR that midca import did "
               "not write\nis overwritten only with --force.")
EXAMPLES = ["midca import hddl Transport/domain.hddl Transport/pfile01.hddl -o transport",
            "midca import pddl blocks/domain.pddl blocks/p*.pddl -o blocks --force",
            "midca check transport && midca plan transport transport/problems/pfile01.pl"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("language", choices=["hddl", "pddl"],
                   help="the source's language (pddl refuses HDDL's tasks and methods)")
    p.add_argument("domain", metavar="DOMAIN", help="the domain file")
    p.add_argument("problems", nargs="*", metavar="PROBLEM", help="problem files of the domain")
    p.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="the domain folder to write (created if need be)")
    p.add_argument("--force", action="store_true",
                   help="overwrite files of DIR that midca import did not write")


def run(args: argparse.Namespace) -> int:
    from midca.lang import translation
    done = translation(args.domain, args.problems, args.output, force=args.force,
                       language=args.language)
    print(f"wrote {done.summary()}")
    return 0

"""Learning goal-formulation rules from a domain's labelled examples, into its learned.pl.

The learner itself is FOIL in Prolog (`learn_goal_rules/2`, loaded by midca.logic.prolog);
this module keeps the policy for the file it writes: `learned.pl` is midca's own, marked
by its first line, and a file that does not carry the mark was written by a person and
is never overwritten.
"""
from __future__ import annotations

from pathlib import Path

from midca.logic import prolog
from midca.errors import UsageError

HEADER = "% Written by `midca learn`"


def write_rules(folder: Path) -> tuple[Path, list[str], list[str]]:
    """Learn from `folder`/examples/*.pl and write the rules to `folder`/learned.pl:
    (that file, the rules as clause texts, why a goal got no rule).  UsageError when there
    are no example files, or when learned.pl is not midca's to overwrite."""
    examples = sorted((folder / "examples").glob("*.pl"))
    if not examples:
        raise UsageError(f"{folder}/examples/ holds no example files (*.pl)")
    out = folder / "learned.pl"
    if out.exists() and not out.read_text().startswith(HEADER):
        raise UsageError(f"{out} was not written by midca learn; not overwriting it")
    r = prolog.once("learn_goal_rules(Fs, R, W)", Fs=[str(e) for e in examples])
    rules, reasons = list(r["R"]), list(r["W"])
    names = ", ".join(e.name for e in examples)
    out.write_text(f"{HEADER} from {names}; edits are lost when it runs again.\n"
                   "% learned_goal(Goal): in this state, formulate Goal (the statistical strategy).\n\n"
                   + "".join(f"{r}\n" for r in rules))
    return out, rules, reasons

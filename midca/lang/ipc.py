"""Plans in the IPC 2020 HTN track's output format, and plans written any way people write them.

The IPC format lists the actions, then the decomposition, between `==>` and `<==`:

    ==>
    0 pick-up a
    1 stack a b
    root 2
    2 put-on a b -> m-put-on 0 1
    <==

An action line is `id name args`; `root` names the ids of the initial tasks in order; a
method line is `id task args -> method child-ids`, the children in their order.  Names are
the source's (HDDL's), told from midca's by a names table: anything with `to_source(name)`
and `to_midca(name)`, such as the translator's (`SAME` when the domain is midca's own).

`read_plan` takes midca's JSON (`{"plan": [...]}` or a list), the IPC format, or one step a
line, written `name(arg,...)` or `(name arg ...)`, with VAL's `0:` and `[1]` allowed.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass

from midca.errors import Finding, KbError
from midca.lang.to_midca import atom_text
from midca.logic import prolog


class Same:
    """The names table of a domain written in midca's own files: every name is itself."""

    def to_source(self, name: str) -> str:
        return name

    def to_midca(self, name: str) -> str:
        return name


SAME = Same()


@dataclass
class ReadPlan:
    """A plan read from a file: its actions (midca's texts) and, from the IPC format, its
    decomposition (`roots`, `steps` as `midca.planners.htn.plan` gives them), else None."""
    actions: list[str]
    decomposition: dict | None = None
    format: str = "steps"


def split(texts: list[str]) -> list[tuple[str, list[str]]]:
    """Each term's name and arguments, unquoted (`f(x,y)` -> ("f", ["x", "y"]))."""
    if not texts:
        return []
    r = prolog.once("findall(_Ys, (member(_S, Ss), term_string(_T, _S), _T =.. _L, "
                    "findall(_Y, (member(_X, _L), format(string(_Y), '~w', [_X])), _Ys)), Ps)",
                    Ss=list(texts))
    return [(p[0], list(p[1:])) for p in r["Ps"]]


def join(name: str, args: list[str]) -> str:
    """midca's text of the term `name(args...)`."""
    return atom_text(name) + (f"({','.join(map(atom_text, args))})" if args else "")


def source_text(action: str, names=SAME) -> str:
    """An action (midca's text) in the source's names: `pick-up(a,b)`, unquoted."""
    return source_texts([action], names)[0]


def source_texts(actions, names=SAME, chunk: int = 10_000) -> list[str]:
    """source_text/2 of each action, read in a call to Prolog a chunk (one call an action cost
    more than planning them).  In midca's own names, an action without quotes is its own
    source text: nothing to read."""
    actions = list(actions)
    if names is SAME and not any("'" in a or '"' in a for a in actions):
        return actions
    out = []
    for i in range(0, len(actions), chunk):
        out += [names.to_source(name) + (f"({','.join(map(names.to_source, args))})" if args else "")
                for name, args in split(actions[i:i + chunk])]
    return out


def write(actions, decomposition: dict | None, names=SAME) -> str:
    """The IPC 2020 text of a plan; without a decomposition, the actions numbered from 0."""
    lines = ["==>"]
    if decomposition is None:
        for i, (name, args) in enumerate(split(list(actions))):
            lines.append(" ".join([str(i), names.to_source(name), *map(names.to_source, args)]))
        lines.append("<==")
        return "\n".join(lines) + "\n"
    steps = decomposition["steps"]
    acted = [s for s in steps if "action" in s]
    methods = [s for s in steps if "method" in s]
    for s, (name, args) in zip(acted, split([s["action"] for s in acted])):
        lines.append(" ".join([str(s["id"]), names.to_source(name), *map(names.to_source, args)]))
    lines.append(" ".join(["root", *map(str, decomposition["roots"])]))
    for s, (name, args), (method, _) in zip(methods, split([s["task"] for s in methods]),
                                            split([s["method"] for s in methods])):
        lines.append(" ".join([str(s["id"]), names.to_source(name), *map(names.to_source, args), "->",
                               names.to_source(method), *map(str, s["children"])]))
    lines.append("<==")
    return "\n".join(lines) + "\n"


STEP_NUMBER = re.compile(r"^\s*\d+(\.\d+)?\s*:\s*")        # VAL's "0: (pick-up a) [1]"
STEP_COST = re.compile(r"\s*\[[^\]]*\]\s*$")
TERM = re.compile(r"^([^\s(),]+)\s*(?:\((.*)\))?$")


def read_plan(text: str, names=SAME, file: str = "") -> ReadPlan:
    """The plan in `text`, in whichever of the formats it is written (KbError naming the line
    of what cannot be read)."""
    stripped = text.lstrip()
    if stripped.startswith(("{", "[")):
        return _read_json(text, names, file)
    if any(line.strip() == "==>" for line in text.splitlines()):
        return _read_ipc(text, names, file)
    actions = []
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split(";", 1)[0].strip()
        if line:
            actions.append(_step(STEP_COST.sub("", STEP_NUMBER.sub("", line)), names, file, n))
    return ReadPlan(actions)


def _step(written: str, names, file: str, line: int) -> str:
    """One step, `(name arg ...)` or `name(arg,...)` in the source's names, as midca's text."""
    written = written.strip()
    if written.startswith("(") and written.endswith(")"):
        words = written[1:-1].split()
    else:
        m = TERM.match(written)
        if m is None:
            raise KbError([Finding(file, line, f"cannot read the step {written!r}: write it "
                                               "name(arg,...) or (name arg ...)")])
        words = [m.group(1)] + [a.strip().strip("'") for a in (m.group(2) or "").split(",") if a.strip()]
    if not words:
        raise KbError([Finding(file, line, "an empty step ()")])
    return join(names.to_midca(words[0]), [names.to_midca(w) for w in words[1:]])


def _read_json(text: str, names, file: str) -> ReadPlan:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise KbError([Finding(file, e.lineno, f"not valid JSON: {e.msg}")]) from None
    steps = data.get("plan") if isinstance(data, dict) else data
    if not isinstance(steps, list) or not all(isinstance(s, str) for s in steps):
        raise KbError([Finding(file, 1, 'JSON plans are a list of steps or {"plan": [steps]}')])
    return ReadPlan([_step(s, names, file, 1) for s in steps], format="json")


def _read_ipc(text: str, names, file: str) -> ReadPlan:
    actions, steps, roots, inside = [], [], None, False
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0].strip()
        if line == "==>":
            inside = True
            continue
        if line == "<==":
            break
        if not inside or not line:
            continue
        words = line.split()
        bad = lambda why: KbError([Finding(file, n, f"IPC plan format: {why}: {line!r}")])  # noqa: E731
        if words[0] == "root":
            if not all(w.isdigit() for w in words[1:]):
                raise bad("root takes the ids of the initial tasks")
            roots = [int(w) for w in words[1:]]
            continue
        if not words[0].isdigit() or len(words) < 2:
            raise bad("a line starts with a step id and a name")
        ident = int(words[0])
        if "->" in words:
            arrow = words.index("->")
            task, method = words[1:arrow], words[arrow + 1:]
            if not task or not method or not all(w.isdigit() for w in method[1:]):
                raise bad("a method line is `id task args -> method child-ids`")
            steps.append({"id": ident, "task": join(names.to_midca(task[0]), [names.to_midca(a) for a in task[1:]]),
                          "method": names.to_midca(method[0]), "children": [int(w) for w in method[1:]]})
        else:
            action = join(names.to_midca(words[1]), [names.to_midca(a) for a in words[2:]])
            actions.append(action)
            steps.append({"id": ident, "action": action})
    if not inside:
        raise KbError([Finding(file, 1, "IPC plan format: no ==> line")])
    tree = {"roots": roots, "steps": steps} if roots is not None else None
    return ReadPlan(actions, tree, format="ipc")

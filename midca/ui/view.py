"""The run viewer: a saved trace as one self-contained HTML page (`midca view`).

The page holds everything it shows: its CSS and script inline, the data embedded as
JSON in a `<script type="application/json">`, drawn as inline SVG when it is opened
(no server, no network).  It shows a timeline of cycles by phases of both levels, the
goals as they come and go, the state as the domain draws itself (its stacks/1, or its
picture/1's lines as a grid of characters) or as a list of atoms, the discrepancies with
their explanations and derivation trees, the world's events and the meta level's
anomalies and actions; clicking a record shows its JSON.

The trace does not hold the states, nor the domain's name: the states are rebuilt here
by replaying the run in the domain (its start problem, the world's events as the trace
records them, each action through γ, each achieved goal's effects), and checked against
the number of atoms each Perceive saw.  Without `domain`, the shipped domains are tried,
the default one first, and the first whose replay agrees with the trace is taken; when
none does the page lists no state and says why.  Derivation trees are the domain's
explainer's, asked again the history the run's Interpret asked; they are shown only
when its best explanation is the one the run found.
"""
from __future__ import annotations

import json
import os
from dataclasses import asdict
from pathlib import Path
from typing import Iterable

from midca.cycle.trace import Record, Trace
from midca.errors import MidcaError, UsageError

OBJECT_PHASES = ("simulate", "perceive", "interpret", "evaluate", "intend", "plan", "act")
META_PHASES = ("monitor", "interpret", "evaluate", "intend", "plan", "control")
MOST_CYCLES = 200          # cycles embedded in a page unless told otherwise
CHECKED_CYCLES = 5         # cycles replayed to tell whether a guessed domain is the run's
HISTORY = 10               # episodes the explainer is asked (the meta level's default `history`)


# --- reading ------------------------------------------------------------------------------

def read_trace(path: str | Path) -> Trace:
    """The whole trace at `path`; a folder, a file that is no trace or an empty one is a
    UsageError of one line."""
    path = Path(path)
    if path.is_dir():
        raise UsageError(f"{path} is a folder; give a trace file (midca run --trace FILE)")
    try:
        trace = Trace.read(path)
    except UnicodeDecodeError:
        raise UsageError(f"{path}: not a trace (not text; JSON lines written by midca run --trace)") from None
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror}") from None
    if not trace.records:
        raise UsageError(f"{path}: no records (an empty trace)")
    return trace


# --- the states, rebuilt ------------------------------------------------------------------

class Replay:
    """The states of a run rebuilt in `domain` from `start`: `seen[c]` the state Perceive saw
    in cycle c, `before[c]` the state expected before cycle c's events (the world's at the
    end of cycle c - 1); `broken` says at which cycle and why the replay left the trace."""

    def __init__(self, domain, vocabulary, start: Iterable[str], records: list[Record],
                 until: int | None = None):
        self.seen: dict[int, frozenset] = {}
        self.before: dict[int, frozenset] = {}
        self.broken: str | None = None
        state = frozenset(start)
        for r in records:
            if until is not None and r.cycle > until:
                break
            if r.level != "object":
                continue
            out = r.outputs
            if r.phase == "simulate":
                self.before[r.cycle] = state
                for e in out.get("events") or []:
                    if not set(e.get("del", ())) <= state:
                        return self._stop(r, f"the event {e.get('event')} deletes what does not hold")
                deletes = {a for e in out.get("events") or [] for a in e.get("del", ())}
                adds = {a for e in out.get("events") or [] for a in e.get("add", ())}
                state = (state - deletes) | adds
            elif r.phase == "perceive":
                if "messages" in out:
                    return self._stop(r, "the run's world sent messages (a robot's): its states are not in the trace")
                if out.get("atoms") != len(state):
                    return self._stop(r, f"Perceive saw {out.get('atoms')} atoms, the replay has {len(state)}")
                self.seen[r.cycle] = state
            elif r.phase == "evaluate":
                for a in out.get("achieved") or []:
                    deletes, adds = vocabulary.achieved_effects(state, tuple(a["goal"]))
                    state = (state - set(deletes)) | set(adds)
            elif r.phase == "act":
                action = out.get("action")
                if action is None or out.get("under_way"):
                    continue
                t = domain.apply(state, [action])
                if t.ok == ("failed" in out):
                    return self._stop(r, f"{action} {'failed' if t.ok else 'succeeded'} in the run "
                                         f"but not in the replay")
                if t.ok:
                    state = frozenset(t.state)

    def _stop(self, r: Record, why: str) -> None:
        self.broken = f"cycle {r.cycle}: {why}"

    @property
    def agrees(self) -> bool:
        return self.broken is None and bool(self.seen)


def _candidates(spec: str | None) -> list[str]:
    from midca.logic.domain import META, default_domain, shipped_domains
    if spec is not None:
        return [spec]
    first = default_domain()
    return [first] + sorted(n for n in shipped_domains() if n not in (first, META))


def rebuild(records: list[Record], domain: str | None = None, problem: str | None = None):
    """(Domain, Replay, note): the domain the run was in, with its states rebuilt; (None, None,
    why) when no domain's replay agrees with the trace.  The caller unloads the domain."""
    from midca.logic.domain import Domain, Problem, resolve_domain, start_problem
    from midca.logic.vocabulary import Vocabulary
    if records[0].index != 0:
        return None, None, ("the trace does not begin with the run's first record (its older files "
                            "are gone), so its states cannot be rebuilt")
    tried = []
    for name in _candidates(domain):
        d = Domain.load(name)
        try:
            start = Problem.load(start_problem(resolve_domain(name), problem))
            vocabulary = Vocabulary(d)
            if domain is None:         # a guess: a few cycles tell
                if not Replay(d, vocabulary, start.init, records, CHECKED_CYCLES).agrees:
                    tried.append(name)
                    d.unload()
                    continue
            replay = Replay(d, vocabulary, start.init, records)
            how = "named with --domain" if domain is not None else \
                "the first shipped domain whose replay agrees with the trace; name another with --domain"
            note = f"states rebuilt in {d.name} ({how})"
            if replay.broken:
                note += f"; the replay leaves the trace at {replay.broken}, and no state is drawn from there"
            return d, replay, note
        except MidcaError:
            d.unload()
            if domain is not None:
                raise
            tried.append(name)
    return None, None, (f"no state drawn: the replay of none of {', '.join(tried)} agrees with the "
                        "trace (name the run's domain with --domain, its problem with --problem)")


def drawing(domain, state: Iterable[str]) -> dict:
    """The state as the domain draws it: its stacks (bottom first), or its picture's lines, with
    the atoms the drawing does not show; else the atoms."""
    state = sorted(state)
    lines, rest = domain.picture(state)
    if lines:
        return {"kind": "picture", "lines": lines, "rest": rest}
    stacks = domain.stacks(state)
    if stacks is not None:
        return {"kind": "stacks", "stacks": stacks, "rest": rest}
    return {"kind": "atoms", "atoms": state}


def derivations(domain, replay: Replay, records: list[Record], cycles: range) -> dict[int, dict]:
    """For each discrepancy of `cycles`, the derivation trees of what was observed, by the
    explainer asked the run's history again: {cycle: {"trees": [...], "same": bool}}."""
    from midca.explain import Episode, Explainer
    explainer, history, found = Explainer(domain, HISTORY, max_seconds=20), [], {}
    for r in records:
        if r.level != "object" or r.phase != "interpret" or not r.outputs.get("discrepancy"):
            continue
        if r.cycle not in replay.before:
            break
        missing, observed = r.outputs["discrepancy"]
        history = [*history, Episode(r.cycle, replay.before[r.cycle], tuple(observed), tuple(missing))][-HISTORY:]
        if r.cycle not in cycles or "explanation" not in r.outputs:
            continue
        try:
            best = next(iter(explainer.explain(history, limit=1)), None)
        except MidcaError as e:
            found[r.cycle] = {"trees": [], "same": False, "note": str(e)}
            continue
        if best is None:
            continue
        same = [[c, e] for c, e, _ in best.events] == r.outputs["explanation"].get("events") and \
            [h for h, _ in best.hypotheses] == r.outputs["explanation"].get("hypotheses")
        trees = [{"literal": o, "lines": best.tree(o, r.cycle)} for o in observed] if same else []
        found[r.cycle] = {"trees": trees, "same": same}
    return found


# --- what the page shows ------------------------------------------------------------------

def goal_lives(records: list[Record]) -> list[dict]:
    """Each goal's life in the run: when formulated (why, from where), the cycles it was the
    current one, when achieved or dropped; one entry each time a goal is formulated."""
    lives: list[dict] = []
    open_: dict[tuple, dict] = {}

    def born(level, goal, cycle, source="", reason=""):
        key = (level, goal)
        if key in open_:
            return
        life = {"goal": goal, "level": level, "from": cycle, "to": None, "end": None,
                "source": source, "reason": reason, "current": []}
        lives.append(life)
        open_[key] = life

    def ended(level, goal, cycle, how):
        life = open_.pop((level, goal), None)
        if life is not None:
            life["to"], life["end"] = cycle, how

    for r in records:
        out = r.outputs
        if r.level == "object":
            if r.phase == "interpret":
                for f in out.get("formulated") or []:
                    born("object", ", ".join(f["goal"]), r.cycle, f.get("source", ""), f.get("reason", ""))
            elif r.phase == "evaluate":
                for a in out.get("achieved") or []:
                    ended("object", ", ".join(a["goal"]), r.cycle, "achieved")
                if out.get("dropped"):
                    ended("object", ", ".join(out["dropped"]), r.cycle, "dropped")
            elif r.phase == "intend" and out.get("selected"):
                life = open_.get(("object", ", ".join(out["selected"])))
                if life is not None and r.cycle not in life["current"]:
                    life["current"].append(r.cycle)
        else:
            if r.phase == "interpret":
                for g in out.get("goals") or []:
                    born("meta", g, r.cycle, "meta interpret", "explains " + ", ".join(out.get("anomalies") or []))
            elif r.phase == "evaluate":
                for a in out.get("achieved") or []:
                    ended("meta", ", ".join(a) if isinstance(a, list) else str(a), r.cycle, "achieved")
    return lives


def page_data(trace: Trace, source: str, domain: str | None = None, problem: str | None = None,
              first: int | None = None, most: int = MOST_CYCLES) -> dict:
    """Everything the page shows, as plain data."""
    records = list(trace.records)
    cycles_all = sorted({r.cycle for r in records})
    first = cycles_all[0] if first is None else first
    window = [c for c in cycles_all if c >= first][:most]
    if not window:
        raise UsageError(f"--first-cycle {first}: the trace's cycles are {cycles_all[0]}-{cycles_all[-1]}")
    shown = range(window[0], window[-1] + 1)
    kept = [r for r in records if r.cycle in shown]
    d, replay, note = rebuild(records, domain, problem)
    states, trees = {}, {}
    try:
        if d is not None:
            states = {c: drawing(d, s) for c, s in replay.seen.items() if c in shown}
            trees = derivations(d, replay, records, shown)
    finally:
        if d is not None:
            d.unload()
    lives = [g for g in goal_lives(records)
             if g["from"] <= shown.stop - 1 and (g["to"] is None or g["to"] >= shown.start)]
    return {"source": source, "files": [str(f) for f in trace.files],
            "records": [asdict(r) for r in kept],
            "total": {"records": len(records), "cycles": len(cycles_all),
                      "first": cycles_all[0], "last": cycles_all[-1]},
            "window": {"first": shown.start, "last": shown.stop - 1,
                       "clipped": len(window) < len(cycles_all)},
            "phases": {"object": list(OBJECT_PHASES), "meta": list(META_PHASES)},
            "domain": None if d is None else d.name, "note": note,
            "states": {str(c): s for c, s in states.items()},
            "trees": {str(c): t for c, t in trees.items()}, "goals": lives}


def embedded(data) -> str:
    """JSON that can sit inside a <script> element: no `<`, `>` or `&` to end it or open a
    comment, and no line separators that old parsers take for line ends."""
    text = json.dumps(data, separators=(",", ":"))
    for ch, esc in (("<", "\\u003c"), (">", "\\u003e"), ("&", "\\u0026"),
                    ("\u2028", "\\u2028"), ("\u2029", "\\u2029")):
        text = text.replace(ch, esc)
    return text


def html_page(data: dict) -> str:
    from midca.ui.view_page import CSS, SCRIPT
    from html import escape
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>midca run: {escape(Path(data['source']).name)}</title>"
            f"<style>{CSS}</style></head>\n<body>\n"
            "<noscript>This page draws the run with its inline script; allow scripts to see it.</noscript>\n"
            f"<script type=\"application/json\" id=\"run-data\">{embedded(data)}</script>\n"
            f"<script>{SCRIPT}</script>\n</body></html>\n")


def writable(out: str | Path, force: bool, keep: Iterable[Path] = ()) -> Path:
    """Where to write a page: not a folder, in a folder that is there, and not a file that is
    there unless `force` (never one of `keep`, the files read)."""
    out = Path(out)
    if out.is_dir():
        raise UsageError(f"-o {out}: is a folder; give the HTML file to write")
    if not out.parent.is_dir():
        raise UsageError(f"-o {out}: no folder {out.parent} to write it in")
    if any(out.resolve() == Path(k).resolve() for k in keep):
        raise UsageError(f"-o {out}: is the trace itself; give another file")
    if (out.exists() or out.is_symlink()) and not force:
        raise UsageError(f"{out} exists; not overwriting it (use --force)")
    return out


def write_page(trace_path: str | Path, out: str | Path, domain: str | None = None,
               problem: str | None = None, first: int | None = None, most: int = MOST_CYCLES,
               force: bool = False) -> dict:
    """Write the page of the trace at `trace_path` to `out`; what it holds, in short."""
    if most < 1:
        raise UsageError("--max-cycles must be at least 1")
    trace = read_trace(trace_path)
    target = writable(out, force, trace.files)
    data = page_data(trace, str(trace_path), domain, problem, first, most)
    text = html_page(data)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise UsageError(f"-o {target}: {e.strerror}") from None
    return {"out": str(target), "records": len(data["records"]), "cycles": data["window"],
            "domain": data["domain"], "note": data["note"], "bytes": len(text.encode())}

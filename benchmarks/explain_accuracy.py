"""How well the agent explains what happens in worlds with hidden events, against what did.

The agent (gda, 75 cycles) runs in two worlds whose events it cannot see: the arsonist's
fires, and the windy grid's gusts and quicksand (kb/domains/gridworld).  The world records
every event with its cycle; each cycle in which the agent saw something other than it
expected is a discrepancy.  Per seed, this prints

  explained   the share of discrepancies the agent's explanation accounts for;
  correct     the share whose explanation names exactly the events that happened in that
              cycle, judged by the agent's latest explanation of it (the agent re-explains
              its whole history each time something new surprises it, so a first fire taken
              for an accident is seen as arson once a second one follows);
  at first    the same, judged by the explanation made in the cycle itself.

Side by side in the same run, the same agent explaining each discrepancy on its own
(`--set history=1`), and the ratio of the two `correct` medians.

    .venv/bin/python benchmarks/explain_accuracy.py
    .venv/bin/python benchmarks/explain_accuracy.py --seeds 3 --probability 0.5 --json
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys

from midca.cycle.agent import Agent

WORLDS = {"arsonist": ("fire_probability",),
          "gridworld": ("wind_probability", "quicksand_probability")}


def score_run(domain: str, probability: float, seed: int, cycles: int, history: int | None) -> dict:
    settings = {name: probability for name in WORLDS[domain]}
    if history is not None:
        settings["history"] = history
    agent = Agent.for_domain(domain, "gda", seed, settings=settings)
    summary = agent.run(cycles)
    happened: dict[int, set] = {}
    for e in summary["events"]:
        happened.setdefault(e["cycle"], set()).add(e["event"])
    records = [r.outputs for r in agent.trace.records if r.level == "object" and r.phase == "interpret"]
    surprises = [r for r in records if r.get("discrepancy")]
    explained = correct = first = 0
    for cycle, r in ((r_cycle(r, records), r) for r in surprises):
        if all(c != cycle for c, _ in r.get("unexplained", [])) and "explanation" in r:
            explained += 1
        if believed(r, cycle) == happened.get(cycle, set()):
            first += 1
        latest = next((x for x in reversed(records) if cycle in x.get("explanation", {}).get("cycles", [])), r)
        if believed(latest, cycle) == happened.get(cycle, set()):
            correct += 1
    n = len(surprises)
    return {"seed": seed, "discrepancies": n, "events": len(summary["events"]),
            "explained": explained / n if n else 1.0, "correct": correct / n if n else 1.0,
            "at_first": first / n if n else 1.0}


def r_cycle(record: dict, records: list) -> int:
    return record["explanation"]["cycles"][-1] if "explanation" in record else record["cycle"]


def believed(record: dict, cycle: int) -> set:
    return {e for c, e in record.get("explanation", {}).get("events", []) if c == cycle}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--cycles", type=int, default=75)
    p.add_argument("--probability", type=float, default=0.3, help="of each hidden event (default 0.3)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    results = {}
    for domain in WORLDS:
        for label, history in (("history", None), ("alone", 1)):
            results[(domain, label)] = [score_run(domain, args.probability, s, args.cycles, history)
                                        for s in range(args.seeds)]
    if args.json:
        print(json.dumps({f"{d}/{h}": rows for (d, h), rows in results.items()}, indent=1))
        return 0
    for domain in WORLDS:
        rows = results[(domain, "history")]
        alone = results[(domain, "alone")]
        print(f"{domain}: p = {args.probability:g} for each hidden event, {args.cycles} cycles, gda")
        print(f"  {'seed':>4} {'events':>6} {'discr.':>6} {'explained':>9} {'correct':>8} {'at first':>8}"
              f"   {'alone: correct':>14}")
        for r, a in zip(rows, alone):
            print(f"  {r['seed']:>4} {r['events']:>6} {r['discrepancies']:>6} {r['explained']:>9.0%} "
                  f"{r['correct']:>8.0%} {r['at_first']:>8.0%}   {a['correct']:>14.0%}")
        med = {k: statistics.median(r[k] for r in rows) for k in ("explained", "correct", "at_first")}
        total = {k: sum(r[k] * r["discrepancies"] for r in rows) / max(1, sum(r["discrepancies"] for r in rows))
                 for k in ("explained", "correct")}
        alone_med = statistics.median(a["correct"] for a in alone)
        print(f"  median: explained {med['explained']:.0%}, correct {med['correct']:.0%}, "
              f"at first {med['at_first']:.0%}; over all discrepancies: explained "
              f"{total['explained']:.1%}, correct {total['correct']:.1%}")
        ratio = f"{med['correct'] / alone_med:.2f}x that" if alone_med else "none was correct alone"
        print(f"  explaining each discrepancy alone (--set history=1): correct {alone_med:.0%} "
              f"(median); with the history: {ratio}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

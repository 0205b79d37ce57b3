"""The IPC 2020 HTN total-order track: midca against HyperTensioN, side by side in one run.

For every problem of every domain found under the roots (default: ../shared/ipc2020-sample,
the eight domains kept beside the project; give the competition's `total-order/` folder for
all 24), each planner gets --seconds of wall time and --memory GB, one problem at a time:

* midca: `midca plan DOMAIN PROBLEM --format ipc` (translation included in its time); each
  plan is checked by `midca validate`, and by the competition's verifier (pandaPIparser's
  `-verify`) when --verifier names it;
* HyperTensioN (the track's winner), when --hype names its Hype.rb: `ruby Hype.rb -IPC
  DOMAIN PROBLEM typredicate pullup dejavu run` as in its IPC entry, with its large stack;
  a plan counts when it prints one that the verifier (lenient: it writes `-` as `_`) does
  not reject; "not verified" when there is no verifier or it ran out of time.

A table per domain gives problems solved, how many of those plans the competition's verifier
confirmed, median time and median plan length for each, and
the median of midca's time over HyperTensioN's on the problems both solved.  How to set up
the peers outside this tree: benchmarks/ipc_peers.md.

    .venv/bin/python benchmarks/ipc.py [--root DIR]... [--domains Blocksworld-GTOHP,...]
        [--seconds 60] [--memory 8] [--hype PATH/Hype.rb] [--verifier PATH/pandaPIparser]
        [--verify-seconds 300] [--first N] [--json FILE]
    .venv/bin/python benchmarks/ipc.py --report FILE.json... [--markdown]   # saved runs' tables
    .venv/bin/python benchmarks/ipc.py --again FILE.json... --root DIR     # midca's plans again
    .venv/bin/python benchmarks/ipc.py --translate --root DIR              # translate them all
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import signal
import statistics
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
SAMPLE = HERE.parents[1] / "shared" / "ipc2020-sample"


@dataclass
class Outcome:
    planner: str
    domain: str
    problem: str
    solved: bool
    seconds: float
    length: int = 0
    valid: bool | None = None          # by midca validate (midca's plans)
    verified: bool | None = None       # by the competition's verifier, when there is one
    note: str = ""


def problems_of(folder: Path) -> list[tuple[Path, Path]]:
    """(domain file, problem file) pairs of a domain folder: one domain.hddl, or a domain
    file per problem (`p01-domain.hddl`, `domain-p01.hddl`, `p01.domain.hddl`)."""
    pairs = []
    for problem in sorted(folder.glob("*.hddl")):
        if "domain" in problem.name.lower():
            continue
        stem = problem.stem
        for candidate in (f"{stem}-domain.hddl", f"domain-{stem}.hddl", f"{stem}.domain.hddl",
                          f"domain_{stem}.hddl", "domain.hddl"):
            if (folder / candidate).is_file():
                pairs.append((folder / candidate, problem))
                break
    return pairs


def limited(memory_gb: float):
    def apply():
        cap = int(memory_gb * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    return apply


def timed(cmd: list[str], seconds: float, memory_gb: float, cwd: Path | None = None, env=None):
    """(seconds, CompletedProcess or None when the wall limit stopped it).  The command runs
    in a process group of its own, killed whole at the limit (Ruby ignores a plain SIGTERM
    while it plans)."""
    started = time.perf_counter()
    child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
                             env=env, preexec_fn=limited(memory_gb), start_new_session=True)
    try:
        out, err = child.communicate(timeout=seconds)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.communicate()
        return time.perf_counter() - started, None
    return time.perf_counter() - started, subprocess.CompletedProcess(cmd, child.returncode, out, err)


def ipc_block(text: str) -> str | None:
    """The `==> ... <==` plan in a planner's output, or None."""
    m = re.search(r"^==>\s*$.*?^<==\s*$", text, re.M | re.S)
    return m.group(0) + "\n" if m else None


def actions_in(block: str) -> int:
    inside = block.split("==>", 1)[1].split("root", 1)[0]
    return sum(1 for line in inside.splitlines() if line.strip() and line.split()[0].isdigit())


def verify(verifier: str | None, domain: Path, problem: Path, plan: Path, seconds: float,
           lenient: bool = False) -> bool | None:
    """The competition's verdict on a plan: True, False, or None (no verifier, or it ran out
    of time).  Its exit code is 0 for a file with no plan too, so its words decide."""
    if not verifier:
        return None
    cmd = [verifier, "-C", "--verify", *(["--lenient"] if lenient else []), str(domain), str(problem), str(plan)]
    _, done = timed(cmd, seconds, 8)
    if done is None:
        return None
    return "Plan verification result: true" in done.stdout + done.stderr


def run_midca(domain: Path, problem: Path, name: str, args, scratch: Path) -> Outcome:
    cmd = [sys.executable, "-m", "midca", "plan", str(domain), str(problem), "--format", "ipc",
           "--max-seconds", str(args.seconds), "--max-nodes", str(10**12),     # time and memory bound it
           "--max-stack", str(max(1.0, args.memory - 1))]
    seconds, done = timed(cmd, args.seconds + 30, args.memory)
    block = ipc_block(done.stdout) if done is not None else None
    if block is None:
        why = "time" if done is None else (done.stdout + done.stderr).strip().splitlines()[-1:] or ["no plan"]
        return Outcome("midca", name, problem.name, False, seconds, note=str(why if isinstance(why, str) else why[0])[:120])
    plan = scratch / f"midca-{name}-{problem.stem}.plan"
    plan.write_text(block)
    check = subprocess.run([sys.executable, "-m", "midca", "validate", str(domain), str(problem), str(plan),
                            "--max-stack", str(max(1.0, args.memory - 1)), "--json"], capture_output=True, text=True)
    valid = check.returncode == 0
    if valid and seconds > args.seconds:         # its search stops in time, the rest may not
        return Outcome("midca", name, problem.name, False, seconds, actions_in(block), valid,
                       note=f"a plan, but after {seconds:.1f} s")
    return Outcome("midca", name, problem.name, valid, seconds, actions_in(block), valid,
                   verify(args.verifier, domain, problem, plan, args.verify_seconds),
                   "" if valid else check.stdout.strip()[:160])


def run_hype(domain: Path, problem: Path, name: str, args, scratch: Path) -> Outcome | None:
    if not args.hype:
        return None
    hype = Path(args.hype)
    # Its IPC 2020 entry's configuration (HyperTensioN's docs/IPC.md); -IPC prints the plan
    # with its decomposition; deep recursions need a large Ruby VM stack and `ulimit -s`.
    cmd = ["bash", "-c", 'ulimit -s unlimited 2>/dev/null || ulimit -s 1048576; exec "$@"', "hype",
           "ruby", "--disable=all", "-s", hype.name, "-IPC", str(domain), str(problem),
           "typredicate", "pullup", "dejavu", "run"]
    seconds, done = timed(cmd, args.seconds, args.memory, cwd=hype.parent,
                          env={**os.environ, "RUBY_THREAD_VM_STACK_SIZE": str(4 * 2**30)})
    block = ipc_block(done.stdout) if done is not None else None
    if block is None:
        return Outcome("HyperTensioN", name, problem.name, False, seconds, note="time" if done is None else "no plan")
    plan = scratch / f"hype-{name}-{problem.stem}.plan"
    plan.write_text(block)
    # It writes every "-" of a name as "_": only the verifier's lenient mode takes its plans.
    verified = verify(args.verifier, domain, problem, plan, args.verify_seconds, lenient=True)
    return Outcome("HyperTensioN", name, problem.name, verified is not False, seconds, actions_in(block),
                   None, verified, "" if verified is not None else "not verified")


def median(values) -> str:
    values = list(values)
    return f"{statistics.median(values):.2f}" if values else "-"


def table(name: str, rows: list[Outcome], total: int) -> None:
    by = {p: [r for r in rows if r.planner == p] for p in ("midca", "HyperTensioN")}
    print(f"\n{name} ({total} problems)")
    print(f"  {'planner':<13} {'solved':>7} {'verified':>9} {'median s':>9} {'median length':>14}")
    for planner, got in by.items():
        if not got:
            continue
        solved = [r for r in got if r.solved]
        verified = sum(r.verified is True for r in solved)
        print(f"  {planner:<13} {len(solved):>7} {verified:>9} {median(r.seconds for r in solved):>9} "
              f"{median(r.length for r in solved):>14}")
    both = {r.problem: r for r in by["midca"] if r.solved}
    ratios = [both[r.problem].seconds / r.seconds for r in by["HyperTensioN"] if r.solved and r.problem in both]
    if ratios:
        print(f"  midca / HyperTensioN time, median over {len(ratios)} problems both solved: "
              f"{statistics.median(ratios):.2f}")


def report(files: list[Path], markdown: bool = False, seconds: float | None = None) -> int:
    """The tables of saved outcomes, a domain at a time (or one Markdown table), and the
    totals; with `seconds`, a plan found later than that counts as none."""
    outcomes = [Outcome(**o) for f in files for o in json.loads(f.read_text())]
    for o in outcomes:
        if seconds is not None and o.solved and o.seconds > seconds:
            o.solved = False
    grand = {"midca": 0, "HyperTensioN": 0}
    domains = sorted({o.domain for o in outcomes})
    if markdown:
        print("| domain | problems | solved by midca (verified) | by HyperTensioN (verified) "
              "| median s, midca | median s, HyperTensioN | midca / HyperTensioN, median |")
        print("|---|---|---|---|---|---|---|")
    for name in domains:
        rows = [o for o in outcomes if o.domain == name]
        if markdown:
            print(markdown_row(name, rows))
        else:
            table(name, rows, len({o.problem for o in rows}))
        for r in rows:
            grand[r.planner] += r.solved
    problems = len({(o.domain, o.problem) for o in outcomes})
    print(f"\nall: {len(domains)} domains, {problems} problems; solved by midca {grand['midca']}, "
          f"by HyperTensioN {grand['HyperTensioN']}")
    return 0


def translate_all(roots: list[Path]) -> int:
    """Read and translate each problem of every domain found (into a scratch folder)."""
    import shutil
    import tempfile
    from midca import lang
    started, done, failed = time.perf_counter(), 0, 0
    for root in roots:
        for folder in sorted(p for p in root.iterdir() if p.is_dir()):
            for domain, problem in problems_of(folder):
                out = Path(tempfile.mkdtemp())
                try:
                    lang.translate(domain, [problem], out / "domain")
                    done += 1
                except Exception as e:                      # noqa: BLE001 -- reported, and on
                    failed += 1
                    print(f"  {folder.name} {problem.name}: {str(e)[:300]}", flush=True)
                finally:
                    shutil.rmtree(out)
    print(f"translated {done} problems, {failed} failed, in {time.perf_counter() - started:.0f} s")
    return 0


def again(args) -> int:
    """midca again on each problem it solved in saved runs; prints those no longer solved."""
    solved = [Outcome(**o) for f in args.again for o in json.loads(f.read_text())]
    solved = [o for o in solved if o.planner == "midca" and o.solved]
    folders = {f.name: f for root in args.root or [SAMPLE] for f in root.iterdir() if f.is_dir()}
    scratch = Path("/tmp/midca-ipc-bench")
    scratch.mkdir(exist_ok=True)
    args.verifier = None
    lost = 0
    for o in solved:
        pair = next(pr for pr in problems_of(folders[o.domain]) if pr[1].name == o.problem)
        got = run_midca(*pair, o.domain, args, scratch)
        if not got.solved:
            lost += 1
            print(f"  {o.domain} {o.problem}: no longer solved ({got.note})", flush=True)
    print(f"again: {len(solved) - lost} of the {len(solved)} problems still solved")
    return 0


def markdown_row(name: str, rows: list[Outcome]) -> str:
    cells = [name, str(len({r.problem for r in rows}))]
    solved = {p: [r for r in rows if r.planner == p and r.solved] for p in ("midca", "HyperTensioN")}
    for planner in solved:
        cells.append(f"{len(solved[planner])} ({sum(r.verified is True for r in solved[planner])})")
    for planner in solved:
        cells.append(median(r.seconds for r in solved[planner]))
    mine = {r.problem: r.seconds for r in solved["midca"]}
    ratios = [mine[r.problem] / r.seconds for r in solved["HyperTensioN"] if r.problem in mine]
    cells.append(f"{statistics.median(ratios):.1f}" if ratios else "-")
    return "| " + " | ".join(cells) + " |"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", action="append", type=Path, help=f"folder of domains (default {SAMPLE})")
    parser.add_argument("--domains", help="comma-separated domain folder names (default: all)")
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--memory", type=float, default=8.0, help="GB a problem")
    parser.add_argument("--hype", help="HyperTensioN's Hype.rb")
    parser.add_argument("--verifier", help="pandaPIparser, for --verify")
    parser.add_argument("--verify-seconds", type=float, default=300.0,
                        help="the verifier's own limit a plan (default 300: long plans take minutes)")
    parser.add_argument("--first", type=int, help="only the first N problems of each domain")
    parser.add_argument("--json", type=Path, help="write every outcome here")
    parser.add_argument("--report", type=Path, nargs="+", metavar="JSON",
                        help="run nothing: print the tables of outcomes saved by --json (several "
                             "files, as from runs over parts of the track, make one report)")
    parser.add_argument("--translate", action="store_true",
                        help="plan nothing: read and translate every problem of the roots, in this "
                             "process, and say which fail and how long it took")
    parser.add_argument("--again", type=Path, nargs="+", metavar="JSON",
                        help="run midca alone on the problems it solved in these saved runs, "
                             "with --root and --seconds: after a change, are they still solved?")
    parser.add_argument("--markdown", action="store_true", help="with --report: one Markdown table "
                        "(and with --seconds, a plan found after that counts as none)")
    args = parser.parse_args()
    if args.again:
        return again(args)
    if args.translate:
        return translate_all(args.root or [SAMPLE])
    if args.report:
        return report(args.report, args.markdown,
                      args.seconds if "--seconds" in sys.argv else None)
    roots = args.root or [SAMPLE]
    if not any(r.is_dir() for r in roots):
        print(f"no domains: {', '.join(map(str, roots))} not found", file=sys.stderr)
        return 1
    wanted = set(args.domains.split(",")) if args.domains else None
    scratch = Path("/tmp/midca-ipc-bench")
    scratch.mkdir(exist_ok=True)
    outcomes: list[Outcome] = []
    grand = {"midca": 0, "HyperTensioN": 0, "problems": 0}
    for root in roots:
        for folder in sorted(p for p in root.iterdir() if p.is_dir()):
            if wanted and folder.name not in wanted:
                continue
            pairs = problems_of(folder)[: args.first]
            if not pairs:
                continue
            rows = []
            for i, (domain, problem) in enumerate(pairs, 1):
                for run in (run_midca, run_hype):
                    got = run(domain, problem, folder.name, args, scratch)
                    if got is not None:
                        rows.append(got)
                        print(f"  {folder.name} {problem.name} [{i}/{len(pairs)}] {got.planner}: "
                              f"{'solved' if got.solved else 'not solved'} {got.seconds:.2f} s"
                              + (f", {got.length} actions" if got.solved else f" ({got.note})"), flush=True)
            table(folder.name, rows, len(pairs))
            outcomes += rows
            grand["problems"] += len(pairs)
            for r in rows:
                grand[r.planner] += r.solved
            if args.json:                        # after every domain: a long run stopped keeps its figures
                args.json.write_text(json.dumps([asdict(o) for o in outcomes], indent=1))
    print(f"\nall: {grand['problems']} problems; solved by midca {grand['midca']}"
          + (f", by HyperTensioN {grand['HyperTensioN']}" if args.hype else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())

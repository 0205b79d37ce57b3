"""The ASP planner: the domain's operators, grounded in Prolog, planned by clingo multi-shot.

The operators are grounded by midca/logic/pl/ground.pl; planners/asp_analysis.py then
finds what they imply (mutexes and invariants, and whether every action goes through
one resource that is taken and given back, which makes a step of two actions);
planners/asp.lp is the encoding.  With such a resource, the actions that take it, or give
it back, through the same token are a class: what they all need and change is given to
clingo once, of the class, which leaves a step fewer rules to ground (measured: 45% fewer
on the benchmark's problems of ten objects); and step t holds only the actions that may
be done by then, by delete-relaxed reachability from the state.  The horizon grows one
step at a time (`step(t)` and `check(t)` are grounded for each new t and the goal is asked
for with the external `query(t)`), from the fewest steps any plan can take (the horizons
below it are not asked), so the first plan found has the fewest steps.  Plans
are cheapest by cost/2 (1 an action if it says nothing):
where steps may cost differently, each horizon's plans are optimized and the horizon
grows on while a plan of more steps could still cost less than the best so far.

`Limits.max_horizon` bounds a plan's length in actions.  The deadline covers every part:
reading the state and grounding the operators in Prolog (an alarm, which also stops an
axiom that never ends and names it), the analysis (checked as it goes; h² is left out
where its tables would not fit in half the memory limit), and clingo, whose grounding is
done a horizon at a time with the deadline checked between calls (a horizon is not begun
when the last one took longer to ground than the time left) and whose solving is
cancelled at the deadline.  A plan's stats: `horizon`, its
length; `steps`, the steps it took (fewer than its actions with two-phase steps);
`optimal`, False when a limit stopped the search after a plan was found but before it
was shown that none costs less; `two_phase`, whether steps were of two phases; `satelite`,
the step after which SatELite preprocessing was switched on (None if it never was).
"""
from __future__ import annotations

import math
import time
from fractions import Fraction
from importlib.resources import files
from typing import Iterable

import clingo

from midca import limits as guard
from midca.logic import prolog
from midca.logic.literals import Literal
from midca.logic.domain import Domain
from midca.planners import Impasse, Limits, Plan
from midca.planners import asp_analysis as analysis
from midca.planners.asp_analysis import Action, Task

ENCODING = files("midca.planners") / "asp.lp"
SATELITE = "2,iter=20,occ=25,time=240,size=4000"     # trendy's SatELite preprocessing
# SatELite there but idle: it runs only on a program of under a thousand clauses.  A search
# begins with it so, not with it off: clasp crashed the process (a segmentation fault) when
# SatELite was turned on in the middle of a multi-shot search begun without it; begun with
# it idle, its limits can be raised between solve calls (tests/test_planners.py has the
# problem that crashed)
IDLE_SATELITE = "2,iter=20,occ=25,time=240,size=1"
# Conflicts in one horizon's search from which SatELite pays: counted, not timed, so that
# the same problem is always solved the same way (at 10 blocks a horizon meets at most 27;
# the hard 20-block problems thousands).
SATELITE_CONFLICTS = 50


class _Numbering:
    """Atoms as integers in ASP; texts on the Python side."""

    def __init__(self) -> None:
        self.ids: dict[str, int] = {}

    def __call__(self, text: str) -> int:
        return self.ids.setdefault(text, len(self.ids))

    def all(self, texts: Iterable[str]) -> frozenset[int]:
        ids = self.ids
        return frozenset([ids.setdefault(t, len(ids)) for t in texts])


def plan(domain: Domain, state: Iterable[str], goal: tuple[str, ...], limits: Limits,
         deadline: float | None = None) -> Plan | Impasse:
    """A cheapest plan for `goal` from `state` (a shortest one where actions cost alike),
    within the limits; `deadline` is a time.monotonic() value (default: max_seconds from now)."""
    if deadline is None:
        deadline = time.monotonic() + limits.max_seconds
    state = frozenset(state)
    try:
        with guard.prolog_time_limit(deadline - time.monotonic(), limits.max_seconds, domain.module):
            domain.set_state(state, goal)          # checks the goal's atoms against the domain
    except (prolog.QueryError, guard.LimitReached) as e:
        if guard.limit_message(e) is None:
            raise
        return _out_of_time(limits, "reading the state", guard.limit_message(e))
    left = deadline - time.monotonic()
    if left <= 0:
        return _out_of_time(limits, "reading the state")
    # in the worker thread, whose stacks are bounded by the memory limit (a failed allocation
    # in Prolog's main thread may end the process)
    stack = int((limits.max_memory_gb if limits.max_memory_gb is not None else 1024) * 2**30)
    r = prolog.once("catch(midca_util:in_worker(midca_limits:with_time_limit(T, W, M, ground_actions(M, _R)), B), _X, true), "
                    "(   nonvar(_X) -> ( midca_limits:limit_text(_X, L) -> E = [], As = [] "
                    "                  ; _X = error(resource_error(_), _) -> L = '', E = memory, As = [] "
                    "                  ; throw(_X) ) "
                    ";   L = '', (_R = actions(As) -> E = [] ; _R = error(E), As = []) )",
                    T=left, W=limits.max_seconds, M=domain.module, B=stack)
    if r["E"] == "memory":
        return _out_of_memory(limits, "grounding the operators")
    if r["L"]:
        return _out_of_time(limits, "grounding the operators", r["L"])
    if r["E"]:
        return Impasse(str(r["E"]))
    ground = r["As"]
    bad = [a for a in ground if not 0 <= a["cost"] < math.inf]
    if bad:
        return Impasse(f"action {bad[0]['name']} costs {bad[0]['cost']}: the ASP planner takes "
                       "costs of 0 or more")
    exact = {c: _exact(c) for c in {a["cost"] for a in ground}}
    scale = math.lcm(1, *(c.denominator for c in exact.values()))   # the least that makes every cost whole
    atom = _Numbering()
    # Each ground instance is an action of its own, even where two share a name (an action
    # split by its conditional effects; a precondition binding a variable the head lacks).
    actions = [Action(a["name"], atom.all(a["pre"]), atom.all(a["pre_not"]),
                      atom.all(a["del"]) - atom.all(a["add"]), atom.all(a["add"]),
                      int(exact[a["cost"]] * scale)) for a in ground]
    changing = set(atom.ids)               # atoms some action reads or writes
    goal_in, goal_out = set(), set()
    for g in goal:
        literal = Literal(g)
        negated, body = not literal.positive, literal.atom
        if body in changing:
            (goal_out if negated else goal_in).add(atom(body))
        elif (body in state) == negated:   # a fact no action changes decides it
            return Impasse(f"goal {g} can never hold: no action changes {body}")
    texts = list(atom.ids)
    task = Task(texts, actions, frozenset(atom(f) for f in state if f in changing),
                frozenset(goal_in), frozenset(goal_out))
    if time.monotonic() > deadline:
        return _out_of_time(limits, "reading the ground operators")
    doing = "analysing the ground operators"
    try:                                   # no Prolog from here on: the process's memory limit
        with guard.memory_limit(limits.max_memory_gb):
            search = _Search(task, {a["name"]: a["cost"] for a in ground}, limits, deadline)
            if time.monotonic() > deadline:
                return _out_of_time(limits, doing)
            doing = "planning in clingo"
            return search.run(deadline)
    except Exception as e:                 # noqa: BLE001 -- only an allocation that failed is ours
        if not guard.out_of_memory(e):
            raise
        return _out_of_memory(limits, doing)


def conflicts(ctl: clingo.Control) -> float:
    """The conflicts of the last solve call: `ctl.statistics["solving"]["solvers"]["conflicts"]`,
    read alone.  `Control.statistics` makes a dict of every statistic clingo keeps (some 900
    C calls, 3 ms): at ten blocks that was a sixth of planning.  clingo has no public way to
    read one statistic, so this walks its C API as `clingo.statistics` does, and falls back
    to the dict if that API is not there."""
    try:
        from clingo._internal import _c_call, _lib
        stats = _c_call("clingo_statistics_t*", _lib.clingo_control_statistics, ctl._rep)
        key = _c_call("uint64_t", _lib.clingo_statistics_root, stats)
        for name in (b"solving", b"solvers", b"conflicts"):
            key = _c_call("uint64_t", _lib.clingo_statistics_map_at, stats, key, name)
        return _c_call("double", _lib.clingo_statistics_value_get, stats, key)
    except (ImportError, AttributeError, TypeError):
        return ctl.statistics["solving"]["solvers"]["conflicts"]


def _out_of_memory(limits: Limits, doing: str) -> Impasse:
    return Impasse(f"search limit reached: memory ({guard.gb_text(limits.max_memory_gb)}), while {doing}",
                   timed_out=True)


def _out_of_time(limits: Limits, doing: str, what: str | None = None) -> Impasse:
    """The impasse of the deadline reached while `doing` something; `what` is Prolog's text of
    the limit when an alarm stopped it (it names the domain's rule that was running)."""
    what = what or f"wall time ({limits.max_seconds:g} s)"
    return Impasse(f"search limit reached: {what}, while {doing}", timed_out=True)


def _h2_bytes(task: Task) -> int:
    """About what h² takes (reachable_pairs): a row of bits an atom, three masks an action."""
    n = len(task.atoms)
    return (n + 3 * len(task.actions)) * (n // 8 + 40)


def _exact(cost: float) -> Fraction:
    """A cost as the fraction it was written as (0.1, not the float nearest to it)."""
    return Fraction(cost).limit_denominator(10**6)


class _Search:
    """The facts of a task for asp.lp, and the search over horizons."""

    def __init__(self, task: Task, costs: dict[str, float], limits: Limits, deadline: float) -> None:
        self.costs, self.limits, self.deadline = costs, limits, deadline
        # h² may take a quarter of the time left and half the memory limit; past them, no
        # mutex is known (its cost grows with the pairs of atoms: 0.02 s for 460 atoms, 3 s
        # for 3,700; 6 GB for the 90,000 atoms of 300 blocks)
        now = time.monotonic()
        room = (limits.max_memory_gb if limits.max_memory_gb is not None else 8.0) * 2**30 / 2
        self.reach = (analysis.reachable_pairs(task, now + (deadline - now) / 4)
                      if _h2_bytes(task) <= room else None)
        if self.reach is None:
            everything = (1 << len(task.atoms)) - 1
            self.reach = [everything] * len(task.atoms)
        # an action whose preconditions are mutex can never be done: it goes
        self.task = Task(task.atoms, [a for a in task.actions if analysis.possible(a, self.reach)],
                         task.init, task.goal, task.goal_not)
        self.tunnel = analysis.tunnel(self.task, deadline)
        # the step from which each action may be done (one never reached is left out); a step
        # grounds only the actions it may hold
        self.earliest = analysis.earliest_steps(self.task, [self.phase(i) for i in range(len(self.task.actions))])
        self.step_costs()

    # --- what a step may cost, and how few actions it may hold --------------------------

    def step_costs(self) -> None:
        acts, tunnel = self.task.actions, self.tunnel
        if tunnel is None:
            costs = {a.cost for a in acts}
            self.middle = self.first = self.last = min(costs, default=0)
            self.uniform = len(costs) <= 1
            self.fewest = (1, 1, 1)                        # actions: first, middle, last step
            self.unfinished_end = False
            return
        neutral = [i for i in range(len(acts)) if i not in tunnel.opens and i not in tunnel.closes]
        by_token: dict[int, tuple[set[int], set[int]]] = {}
        for i in tunnel.opens | tunnel.closes:
            by_token.setdefault(tunnel.token_of[i], (set(), set()))[i in tunnel.closes].add(acts[i].cost)
        pairs = {o + c for opens, closes in by_token.values() for o in opens for c in closes}
        middle = pairs | {acts[i].cost for i in neutral}
        starts_held = tunnel.hub not in self.task.init
        # the plan may end with the resource taken: some token the goal allows
        self.unfinished_end = any(self.allowed_at_end(v) for v in tunnel.tokens)
        lone_open = {acts[i].cost for i in tunnel.opens} if self.unfinished_end else set()
        lone_close = {acts[i].cost for i in tunnel.closes} if starts_held else set()
        self.middle = min(middle, default=0)
        self.first = min(lone_close, default=0) if starts_held else min(middle | lone_open, default=0)
        self.last = min(middle | lone_open, default=0)
        self.uniform = len(middle | lone_open | lone_close) <= 1
        full = 1 if neutral else 2
        self.fewest = (1 if starts_held else (1 if self.unfinished_end else full), full,
                       1 if self.unfinished_end else full)

    def allowed_at_end(self, token: int) -> bool:
        goal = analysis.mask_of(self.task.goal)
        return token not in self.task.goal_not and self.reach[token] & goal == goal

    def lower_bound(self, steps: int) -> int:
        """The least a plan of `steps` steps can cost (scaled)."""
        if steps == 0:
            return 0
        if steps == 1:
            return self.first
        return self.first + (steps - 2) * self.middle + self.last

    def fewest_steps(self) -> int:
        """No plan has fewer steps than this: each goal literal that does not hold initially is
        made to hold by some step, and a step makes at most as many hold as its phases' actions
        can at best (an atom the goal asks for added, or one it forbids deleted)."""
        task = self.task
        unmet = len(task.goal - task.init) + len(task.goal_not & task.init)
        best = [0, 0]                                  # the most an action of phase 1, 2 makes hold
        for i, a in enumerate(task.actions):
            phase = self.phase(i)
            best[phase - 1] = max(best[phase - 1], len(a.adds & task.goal) + len(a.dels & task.goal_not))
        most = best[0] + best[1]
        return -(-unmet // most) if most else 0       # none: the horizon limit ends the search

    def fewest_actions(self, steps: int) -> int:
        if steps == 0:
            return 0
        first, middle, last = self.fewest
        return first if steps == 1 else first + (steps - 2) * middle + last

    # --- the facts ---------------------------------------------------------------------

    def classes(self) -> dict[tuple[int, int], list[int]]:
        """The actions that open, and those that close, through each token: (phase, token) ->
        their indices (none without a tunnel)."""
        tunnel, found = self.tunnel, {}
        if tunnel is not None:
            for i in sorted((tunnel.opens | tunnel.closes) & self.earliest.keys()):
                found.setdefault((self.phase(i), tunnel.token_of[i]), []).append(i)
        return found

    def facts(self) -> str:
        task, out = self.task, []
        keys = ("pre", "pre_not", "dels", "adds")
        shared: dict[int, list[frozenset[int]]] = {}       # action -> what its class says for it
        for c, ((phase, _), members) in enumerate(self.classes().items(), start=len(task.actions)):
            common = [frozenset.intersection(*(getattr(task.actions[i], k) for i in members)) for k in keys]
            out.append(f"class({c}). phase({c},{phase}).")
            if phase == 1:
                out.append(f"opens({c}).")
            out += [f"in({i},{c})." for i in members]
            out += self.relations(c, common)
            shared.update((i, common) for i in members)
        for i, a in enumerate(task.actions):
            if i not in self.earliest:
                continue
            out.append(f"action({i},{self.earliest[i]}). phase({i},{self.phase(i)}).")
            if not self.uniform:
                out.append(f"cost({i},{a.cost}).")
            common = shared.get(i, [frozenset()] * len(keys))
            out += self.relations(i, [getattr(a, k) - done for k, done in zip(keys, common)])
        out += [f"init({f})." for f in sorted(task.init)]
        out += [f"goal({f})." for f in sorted(task.goal)]
        out += [f"goal_not({f})." for f in sorted(task.goal_not)]
        used = frozenset(f for a in task.actions for f in a.pre | a.pre_not | a.dels | a.adds)
        kept, pairs = analysis.few_pairs_apart(analysis.groups(self.reach, used, self.deadline))
        for g, members in enumerate(kept):
            out.append(f"group({g}).")
            out += [f"member({g},{f})." for f in members]
        out += [f"mutex({p},{q})." for p, q in pairs]
        if self.tunnel is not None and self.unfinished_end:
            out.append("unfinished_end.")
        if not self.uniform:
            out.append("optimize.")
        return "\n".join(out)

    # --- the search over horizons --------------------------------------------------------

    def run(self, deadline: float) -> Plan | Impasse:
        limits = self.limits
        goal = sorted(self.task.goal)
        apart = [(p, q) for p in goal for q in goal if not self.reach[p] >> q & 1]
        if apart:
            a, b = apart[0]
            names = self.task.atoms
            what = (f"goal {names[a]} can never hold" if a == b
                    else f"goals {names[a]} and {names[b]} can never hold together")
            return Impasse(what)
        if self.fewest_actions(self.fewest_steps()) > limits.max_horizon:
            return Impasse(f"no plan of at most {limits.max_horizon} steps (the horizon limit)",
                           stats={"horizon": limits.max_horizon})
        facts = self.facts()
        if time.monotonic() > deadline:
            return self.out_of_time("writing the facts for clingo", 0)
        # trendy's SatELite preprocessing is run again on every horizon's new part: while a
        # horizon's search is easy, it costs more than it saves (a third of the solving time
        # at 10 to 15 blocks); it is turned on once a horizon meets SATELITE_CONFLICTS (it
        # then halves the time of the hard 20-block problems)
        ctl = clingo.Control(["--warn=none", "--configuration=trendy", f"--sat-prepro={IDLE_SATELITE}"])
        ctl.load(str(ENCODING))
        ctl.add("base", [], facts)
        started = time.monotonic()
        with guard.doing("while grounding the ASP planner's base program in clingo"):
            ctl.ground([("base", [])])
        base = grounding = time.monotonic() - started   # what a call took: the next is alike
        best: tuple[int, list[clingo.Symbol]] | None = None
        # no plan has fewer steps than fewest_steps(): the horizons below it are not asked,
        # their steps grounded in one call with the first that is
        steps, grounded = self.fewest_steps(), 0
        self.satelite = None
        while True:
            if best is not None and self.lower_bound(steps) >= best[0]:
                return self.found(best, optimal=True)
            if self.fewest_actions(steps) > limits.max_horizon:
                if best is not None:               # cheapest of the plans within the limit
                    return self.found(best, optimal=False)
                return Impasse(f"no plan of at most {limits.max_horizon} steps (the horizon limit)",
                               stats={"horizon": limits.max_horizon})
            parts = [("step", [clingo.Number(t)]) for t in range(grounded + 1, steps + 1)]
            parts.append(("check", [clingo.Number(steps)]))
            if best is not None:
                parts.append(("bound", [clingo.Number(steps), clingo.Number(best[0])]))
            if self.tunnel is not None and 2 * steps > limits.max_horizon:
                parts.append(("length", [clingo.Number(steps), clingo.Number(limits.max_horizon)]))
            # clingo's grounding cannot be interrupted: steps are not begun that would not end
            # in time, judged by the base program's (a step grounds about as much) or the last
            left = deadline - time.monotonic()
            if left <= 0 or (steps - grounded) * (base if grounded == 0 else grounding) > left:
                if best is not None:
                    return self.found(best, optimal=False)
                return self.out_of_time(f"grounding horizon {self.fewest_actions(steps)} in clingo",
                                        self.fewest_actions(steps))
            started = time.monotonic()
            with guard.doing(f"while grounding horizon {self.fewest_actions(steps)} in clingo"):
                ctl.ground(parts)
            grounding = (time.monotonic() - started) / max(1, steps - grounded)   # a step's
            grounded = steps
            query = clingo.Function("query", [clingo.Number(steps)])
            ctl.assign_external(query, True)
            models: list[tuple[int, list[clingo.Symbol]]] = []

            def on_model(m: clingo.Model) -> None:
                shown = list(m.symbols(shown=True))
                models.append((self.cost_of(shown), shown))

            with ctl.solve(on_model=on_model, async_=True) as handle:
                if not handle.wait(max(0.0, deadline - time.monotonic())):
                    handle.cancel()
                    if models and (best is None or models[-1][0] < best[0]):
                        best = models[-1]
                    if best is not None:
                        return self.found(best, optimal=False)
                    return Impasse(f"search limit reached: wall time ({limits.max_seconds:g} s) "
                                   f"at horizon {self.fewest_actions(steps)}",
                                   stats={"horizon": self.fewest_actions(steps)}, timed_out=True)
                handle.get()
            if self.satelite is None and conflicts(ctl) >= SATELITE_CONFLICTS:
                ctl.configuration.sat_prepro = SATELITE
                self.satelite = steps
            if models and (best is None or models[-1][0] < best[0]):
                best = models[-1]
            ctl.release_external(query)
            steps += 1

    def out_of_time(self, doing: str, horizon: int) -> Impasse:
        return Impasse(f"search limit reached: wall time ({self.limits.max_seconds:g} s), while {doing}",
                       stats={"horizon": horizon}, timed_out=True)

    def cost_of(self, shown: list[clingo.Symbol]) -> int:
        return sum(self.task.actions[s.arguments[0].number].cost for s in shown)

    def found(self, best: tuple[int, list[clingo.Symbol]], optimal: bool) -> Plan:
        acts = self.task.actions
        order = sorted(((s.arguments[1].number, self.phase(s.arguments[0].number)), s.arguments[0].number)
                       for s in best[1])
        names = tuple(acts[i].name for _, i in order)
        cost = sum(self.costs[n] for n in names)
        last = max((t for (t, _), _ in order), default=0)
        return Plan(names, cost, stats={"horizon": len(names), "steps": last, "optimal": optimal,
                                        "two_phase": self.tunnel is not None,
                                        "satelite": self.satelite})

    @staticmethod
    def relations(x: int, atoms: list[frozenset[int]]) -> list[str]:
        """The facts of what action or class `x` needs true, false, deletes and adds."""
        return [f"{key}({x},{f})." for key, fs in zip(("pre", "pre_not", "del", "add"), atoms) for f in sorted(fs)]

    def phase(self, i: int) -> int:
        return 2 if self.tunnel is not None and i in self.tunnel.closes else 1

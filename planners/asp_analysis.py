"""What a domain's ground operators imply before clingo searches: mutexes, invariants, tunnels.

The ASP planner (planners/asp.py) grounds the operators in Prolog and then, before
it hands them to clingo, reads off them facts that hold in every reachable state and
that the solver would otherwise have to rediscover at every step and horizon:

* `mutexes`: pairs of atoms that never hold together (h², Haslum and Geffner 2000:
  the pairs reachable from the initial state, with delete effects kept for pairs);
  an action whose preconditions include such a pair can never be done.
* `groups`: sets of atoms of which at most one holds in any state, cliques of the
  mutex graph; the encoding states them as redundant constraints.
* `tunnel`: an atom `hub` that every action needs, alone or with one of the atoms
  `tokens`, such that an action that takes the hub away gives one token and must be
  followed at once by an action that takes that token and gives the hub back (one
  resource, taken and given back: a single arm, one key).  Each such pair is then one
  step of two phases, which halves the horizon and takes away the states in between.

Everything here is found from the ground actions alone; nothing knows a domain.
Atoms and actions are numbered, and a set of atoms is often held as the bits of an
integer (`mask_of`, `bits`); an action's `dels` are the atoms it deletes and does not
add (an add wins, as in the encoding).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Action:
    """A ground action: its name (the operator's head; instances may share one), what it
    needs true and false, deletes and adds, and its cost (an integer)."""
    name: str
    pre: frozenset[int]
    pre_not: frozenset[int]
    dels: frozenset[int]
    adds: frozenset[int]
    cost: int


@dataclass
class Task:
    """A ground planning task: numbered atoms, actions, the initial state and the goal."""
    atoms: list[str]
    actions: list[Action]
    init: frozenset[int]
    goal: frozenset[int]
    goal_not: frozenset[int]


@dataclass
class Tunnel:
    """One resource taken and given back, as `tunnel` finds it: `opens` take the hub and give a token, `closes`
    take a token and give the hub; the others keep the hub and touch no token."""
    hub: int
    tokens: frozenset[int]
    opens: frozenset[int] = field(default_factory=frozenset)      # action indices
    closes: frozenset[int] = field(default_factory=frozenset)
    token_of: dict[int, int] = field(default_factory=dict)         # open or close -> its token


# --- mutexes -----------------------------------------------------------------------------

def bits(mask: int):
    """The members of a set of atoms held as the bits of an integer, lowest first."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def mask_of(atoms) -> int:
    m = 0
    for f in atoms:
        m |= 1 << f
    return m


def reachable_pairs(task: Task, deadline: float = math.inf) -> list[int] | None:
    """pairs[p]: the atoms that may hold together with p in a reachable state, as bits (bit p
    itself: p may hold at all); None if the fixpoint is not reached by `deadline` (a
    time.monotonic() value).

    The fixpoint of h²: a pair is reachable if it holds initially, or if some action whose
    preconditions are pairwise reachable adds both, or adds one while the other, pairwise
    reachable with all the preconditions, is neither deleted nor required false.  Semi-naive:
    an action is looked at again only when the row of one of its preconditions has grown (or,
    for an action without any, when anything has)."""
    pairs = [0] * len(task.atoms)
    start = mask_of(task.init)
    for f in task.init:
        pairs[f] = start
    reached = start                                   # the atoms that may hold at all
    acts = [(sorted(a.pre), mask_of(a.pre), sorted(a.adds), mask_of(a.adds),
             mask_of(a.dels | a.adds | a.pre_not)) for a in task.actions if a.adds]
    readers: dict[int, list[int]] = {}
    for k, (pre, _, _, _, _) in enumerate(acts):
        for p in pre or [-1]:
            readers.setdefault(p, []).append(k)
    todo: list[int] = list(range(len(acts)))
    while todo:
        grown = 0                                     # the atoms whose rows grew
        for n, k in enumerate(todo):
            if n % 512 == 511 and time.monotonic() > deadline:
                return None
            pre, pre_mask, adds, add_mask, gone = acts[k]
            kept = reached
            for p in pre:
                row = pairs[p]
                if row & pre_mask != pre_mask:
                    break
                kept &= row
            else:
                # every atom added is now reachable with every atom of `kept`, and back
                kept = (kept & ~gone) | add_mask
                others = 0
                for p in adds:
                    new = kept & ~pairs[p]
                    if new:
                        pairs[p] |= new
                        grown |= 1 << p
                        others |= new & ~add_mask
                for q in bits(others):
                    pairs[q] |= add_mask
                grown |= others
                reached |= add_mask
        woken = {k for p in bits(grown) for k in readers.get(p, ())}
        if grown:
            woken.update(readers.get(-1, ()))
        todo = sorted(woken)
    return pairs


def possible(action: Action, pairs: list[int]) -> bool:
    """The action's preconditions may all hold at once (and none is also required false)."""
    need = mask_of(action.pre)
    return not (action.pre & action.pre_not) and all(pairs[p] & need == need for p in action.pre)


def groups(pairs: list[int], atoms: frozenset[int], deadline: float = math.inf) -> list[list[int]]:
    """Cliques of the mutex graph among `atoms` (at most one of each holds), found greedily:
    from each atom whose mutexes no clique so far covers, add the lowest-numbered atom mutex
    with all chosen so far, preferring one with an uncovered mutex to the first.  Those found
    by `deadline` (a time.monotonic() value), if it passes: each is a redundant constraint."""
    among = mask_of(atoms)
    mutex = {p: among & ~pairs[p] & ~(1 << p) for p in sorted(atoms)}
    uncovered = dict(mutex)
    found: list[list[int]] = []
    for n, start in enumerate(sorted(atoms)):
        if n % 256 == 255 and time.monotonic() > deadline:
            break
        if not uncovered[start]:
            continue
        clique = 1 << start
        candidates = mutex[start]
        while candidates:
            fresh = candidates & uncovered[start]
            pick = next(bits(fresh or candidates))
            clique |= 1 << pick
            candidates &= mutex[pick]
        members = list(bits(clique))
        for m in members:
            uncovered[m] &= ~clique
        found.append(members)
    return found


def few_pairs_apart(cliques: list[list[int]]) -> tuple[list[list[int]], list[tuple[int, int]]]:
    """The cliques worth a constraint of their own, and the pairs of atoms that the others
    alone say exclude each other.  Largest first, a clique that adds fewer pairs than it has
    members to those the cliques before it cover gives those pairs instead (a clique is an
    aggregate to ground at every step, a pair a plain rule)."""
    covered: dict[int, int] = {}                      # atom -> the atoms said to exclude it, as bits
    kept, pairs = [], []
    for members in sorted(cliques, key=len, reverse=True):
        mask = mask_of(members)
        fresh = {p: mask & ~covered.get(p, 0) & ~(1 << p) for p in members}
        if sum(m.bit_count() for m in fresh.values()) < 2 * len(members):   # each pair twice
            pairs += [(p, q) for p, m in fresh.items() for q in bits(m) if q > p]
        else:
            kept.append(members)
        for p in members:
            covered[p] = covered.get(p, 0) | mask & ~(1 << p)
    return kept, pairs


# --- when an action may first be done ---------------------------------------------------

def earliest_steps(task: Task, phases: list[int]) -> dict[int, int]:
    """action index -> the first step (1, 2, ...) at which it may be done, for each action that
    ever may; `phases[i]` is action i's phase in a step (1, or 2 after phase 1 of the same step).

    Delete-relaxed reachability, layer by layer: the actions of phase 1 of step t whose
    preconditions all may hold after step t-1, then those of phase 2 whose preconditions may
    hold after phase 1 of t.  What may hold only grows, so no action is done before its step
    in any plan.  Half-steps are numbered k = 2t-1 (phase 1) and 2t (phase 2); each action is
    reached once, when the last of its preconditions is (a count a precondition)."""
    acts = task.actions
    missing = [len(a.pre) for a in acts]
    needed_by: dict[int, list[int]] = {}
    for i, a in enumerate(acts):
        for f in a.pre:
            needed_by.setdefault(f, []).append(i)
    buckets: dict[int, list[int]] = {}

    def ready(i: int, since: int) -> None:
        # the first half-step after `since` of the action's phase (odd: 1, even: 2)
        k = since + 1
        if k % 2 != phases[i] % 2:
            k += 1
        buckets.setdefault(k, []).append(i)

    reached = set(task.init)
    for f in reached:
        for i in needed_by.get(f, ()):
            missing[i] -= 1
    for i in range(len(acts)):
        if missing[i] == 0:
            ready(i, 0)
    earliest: dict[int, int] = {}
    while buckets:
        k = min(buckets)
        for i in buckets.pop(k):
            earliest[i] = (k + 1) // 2
            for f in acts[i].adds - reached:
                reached.add(f)
                for j in needed_by.get(f, ()):
                    missing[j] -= 1
                    if missing[j] == 0:
                        ready(j, k)
    return earliest


# --- the tunnel through one resource -----------------------------------------------------

def tunnel(task: Task, deadline: float = math.inf) -> Tunnel | None:
    """The first hub (in atom order) that every action goes through; None if none does, or
    if none is found by `deadline` (a time.monotonic() value).

    With `hub` h and `tokens` V: an action that needs h either keeps h and touches no token
    or deletes h and adds exactly one token; every other action needs exactly one token v,
    deletes it and adds h; exactly one of h and V holds initially.  Then exactly one holds in
    every reachable state, so after an action that gives a token the next action must be one
    that takes that token."""
    acts = task.actions
    candidates = sorted({f for a in acts for f in a.pre & a.dels})
    for hub in candidates:
        if time.monotonic() > deadline:
            return None
        opening = [a for a in acts if hub in a.dels]
        if not opening:
            continue
        added = {f for a in opening for f in a.adds}
        tokens = frozenset(
            v for v in added
            if all(hub in a.dels and hub in a.pre for a in acts if v in a.adds and v not in a.pre)
            and all(hub in a.adds and hub not in a.pre for a in acts if v in a.dels))
        found = _roles(task, hub, tokens)
        if found is not None:
            return found
    return None


def _roles(task: Task, hub: int, tokens: frozenset[int]) -> Tunnel | None:
    if not tokens or len(({hub} | tokens) & task.init) != 1:
        return None
    opens, closes, token_of = set(), set(), {}
    for i, a in enumerate(task.actions):
        held = a.pre & tokens
        if hub in a.pre:
            given = a.adds & tokens
            if held:
                return None                      # needs the hub and a token: never possible
            if hub in a.dels:
                if len(given) != 1:
                    return None
                opens.add(i)
                token_of[i] = next(iter(given))
            elif given:
                return None
        elif len(held) == 1 and held <= a.dels and hub in a.adds and not a.adds & tokens:
            closes.add(i)
            token_of[i] = next(iter(held))
        else:
            return None                          # an action that needs neither
    if not opens:
        return None
    return Tunnel(hub, tokens, frozenset(opens), frozenset(closes), token_of)

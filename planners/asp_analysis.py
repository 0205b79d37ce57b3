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
  hand that picks things up and puts them down).  Each such pair is then one step
  of two phases, which halves the horizon and takes away the states in between.
* `idle`: pairs of actions that, done one right after the other, change nothing.

Everything here is found from the ground actions alone; nothing knows a domain.
Atoms and actions are numbered; an action's `dels` are the atoms it deletes and does
not add (an add wins, as in the encoding).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Action:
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
    """One hand, as `tunnel` finds it: `opens` take the hub and give a token, `closes`
    take a token and give the hub; the others keep the hub and touch no token."""
    hub: int
    tokens: frozenset[int]
    opens: frozenset[int] = field(default_factory=frozenset)      # action indices
    closes: frozenset[int] = field(default_factory=frozenset)
    token_of: dict[int, int] = field(default_factory=dict)         # open or close -> its token


# --- mutexes -----------------------------------------------------------------------------

def reachable_pairs(task: Task) -> np.ndarray:
    """R[p, q]: atoms p and q may hold together in a reachable state (R[p, p]: p may hold).

    The fixpoint of h²: a pair is reachable if it holds initially, or if some action whose
    preconditions are pairwise reachable adds both, or adds one while the other, pairwise
    reachable with all the preconditions, is neither deleted nor required false."""
    n = len(task.atoms)
    reach = np.zeros((n, n), dtype=bool)
    init = np.fromiter(task.init, dtype=np.intp)
    reach[np.ix_(init, init)] = True
    acts = [(np.fromiter(a.pre, dtype=np.intp, count=len(a.pre)),
             np.fromiter(a.adds, dtype=np.intp, count=len(a.adds)),
             np.fromiter(a.dels | a.adds | a.pre_not, dtype=np.intp)) for a in task.actions if a.adds]
    # semi-naive: an action is looked at again only when a row of one of its preconditions
    # (or, for one without any, the reachable atoms) has grown since it was last looked at
    readers: dict[int, list[int]] = {}
    for k, (pre, _, _) in enumerate(acts):
        for p in pre.tolist() or [-1]:
            readers.setdefault(p, []).append(k)
    todo = set(range(len(acts)))
    while todo:
        grown: set[int] = set()
        for k in sorted(todo):
            pre, adds, gone = acts[k]
            if len(pre):
                rows = reach[pre]
                if not rows[:, pre].all():
                    continue
                kept = rows.all(axis=0)
            else:
                kept = reach.diagonal().copy()
            kept[gone] = False
            others = np.flatnonzero(kept)
            together = reach[adds][:, adds]
            if not together.all():
                reach[np.ix_(adds, adds)] = True
                grown.update(adds.tolist())
            if len(others):
                known = reach[adds][:, others]
                if not known.all():
                    reach[np.ix_(adds, others)] = True
                    reach[np.ix_(others, adds)] = True
                    grown.update(adds.tolist())
                    grown.update(others[~known.all(axis=0)].tolist())
        todo = {k for p in grown for k in readers.get(p, ())} | (set(readers.get(-1, ())) if grown else set())
    return reach


def possible(action: Action, reach: np.ndarray) -> bool:
    """The action's preconditions may all hold at once (and none is also required false)."""
    pre = np.fromiter(action.pre, dtype=np.intp, count=len(action.pre))
    return not (action.pre & action.pre_not) and bool(reach[np.ix_(pre, pre)].all())


def groups(reach: np.ndarray, atoms: frozenset[int]) -> list[list[int]]:
    """Cliques of the mutex graph among `atoms` (at most one of each holds), found greedily:
    from each atom whose mutexes no clique so far covers, add the lowest-numbered atom mutex
    with all chosen so far, preferring one with an uncovered mutex to the first."""
    idx = np.array(sorted(atoms), dtype=np.intp)
    if len(idx) < 2:
        return []
    mutex = ~reach[np.ix_(idx, idx)]
    np.fill_diagonal(mutex, False)
    uncovered = mutex.copy()
    found: list[list[int]] = []
    for start in range(len(idx)):
        if not uncovered[start].any():
            continue
        clique = [start]
        candidates = mutex[start].copy()
        while candidates.any():
            fresh = candidates & uncovered[start]
            pick = int(np.flatnonzero(fresh if fresh.any() else candidates)[0])
            clique.append(pick)
            candidates &= mutex[pick]
        members = np.array(clique, dtype=np.intp)
        uncovered[np.ix_(members, members)] = False
        found.append(sorted(int(idx[m]) for m in clique))
    return found


# --- the tunnel through one hand --------------------------------------------------------

def tunnel(task: Task) -> Tunnel | None:
    """The first hub (in atom order) that every action goes through, as the module says;
    None if there is none.

    With `hub` h and `tokens` V: an action that needs h either keeps h and touches no token
    or deletes h and adds exactly one token; every other action needs exactly one token v,
    deletes it and adds h; exactly one of h and V holds initially.  Then exactly one holds in
    every reachable state, so after an action that gives a token the next action must be one
    that takes that token."""
    acts = task.actions
    candidates = sorted({f for a in acts for f in a.pre & a.dels})
    for hub in candidates:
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


# --- actions that undo each other -------------------------------------------------------

def idle(first: Action, then: Action, reach: np.ndarray) -> bool:
    """Doing `first` and then `then` leaves every state where both can be done as it was:
    what they add held before, and what they delete was false before (required false, or
    mutex with something required)."""
    if then.pre & first.dels or then.pre_not & first.adds:
        return False                              # `then` can never follow `first`
    pre = first.pre | (then.pre - first.adds)
    pre_not = first.pre_not | (then.pre_not - first.dels)
    adds = then.adds | (first.adds - then.dels)
    dels = (first.dels | then.dels) - adds
    if not adds <= pre:
        return False
    required = np.fromiter(pre, dtype=np.intp, count=len(pre))
    return all(d in pre_not or (len(required) and not reach[d, required].all()) for d in dels)


def idle_pairs_in_steps(task: Task, hand: Tunnel, reach: np.ndarray) -> list[tuple[int, int]]:
    """The (open, close) pairs of one token that together change nothing."""
    by_token: dict[int, tuple[list[int], list[int]]] = {}
    for i in sorted(hand.opens | hand.closes):
        by_token.setdefault(hand.token_of[i], ([], []))[i in hand.closes].append(i)
    return [(o, c) for opens, closes in by_token.values() for o in opens for c in closes
            if idle(task.actions[o], task.actions[c], reach)]


def idle_pairs_in_sequence(task: Task, reach: np.ndarray) -> list[tuple[int, int]]:
    """The pairs (a, b) of actions such that b right after a changes nothing: b gives back
    what a took of its preconditions, found through the actions that add those atoms."""
    adders: dict[int, set[int]] = {}
    for j, b in enumerate(task.actions):
        for f in b.adds:
            adders.setdefault(f, set()).add(j)
    pairs = []
    for i, a in enumerate(task.actions):
        taken = a.pre & a.dels
        if not taken:
            continue
        candidates = set.intersection(*(adders.get(f, set()) for f in taken))
        pairs += [(i, j) for j in sorted(candidates) if idle(a, task.actions[j], reach)]
    return pairs

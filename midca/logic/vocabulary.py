"""The agent's vocabulary of a domain: goals, evaluation, parameters (midca/logic/pl/agent.pl).

One method per question the cycle asks a domain, each answered by the
domain's optional clauses or their documented defaults (kb/README.md,
"Running your own domain as an agent").  Values cross into Prolog as bound
arguments; goals are tuples of literal texts.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from midca.errors import KbError
from midca.logic import prolog
from midca.logic.domain import joined

Goal = tuple  # of literal texts

OPTIONAL = ("exogenous_goal/2", "learned_goal/1", "goal_priority/2", "goal_value/2",
            "achieved_effects/3", "tally/2", "chance/3", "weaker_goal/2")


@dataclass(frozen=True)
class Parameter:
    """A run parameter a domain declares with parameter(Name, Type, Default, Doc)."""
    name: str
    type: str            # a type of SWI-Prolog's library(error), e.g. between(0.0,1.0)
    default: object
    doc: str
    value: object        # what it is now


class Vocabulary:
    """What the cycle asks of one loaded domain."""

    def __init__(self, domain):
        self.domain = domain
        self.module = domain.module
        # Which optional clauses the domain has: a question about one it lacks is answered
        # with the default here, without asking Prolog (the cycle asks some every cycle).
        self.defined = frozenset(prolog.once(
            "findall(_T, (member(_T, Ts), term_string(_PI, _T), current_predicate(M:_PI)), Ds)",
            M=self.module, Ts=list(OPTIONAL))["Ds"])

    def _once(self, query: str, **inputs) -> dict:
        """One answer; an error raised in the domain's own rules is a KbError naming the rule."""
        return self.domain.ask_rules(query, **inputs)

    # -- goals -------------------------------------------------------------------------
    def schedule(self) -> tuple[list[Goal], bool]:
        """The exogenous goals given in turn (scheduled_goal/2), and whether they repeat."""
        r = self._once("agent_schedule(M, Gs, R)")
        return [tuple(g) for g in r["Gs"]], r["R"] == "true"

    def exogenous(self, state: Iterable[str], cycle: int) -> list[Goal]:
        """The goals exogenous_goal/2 gives in this state at this cycle."""
        if "exogenous_goal/2" not in self.defined:
            return []
        return [tuple(g) for g in self._once("agent_exogenous(M, S, C, Gs)", S=joined(state), C=cycle)["Gs"]]

    def learned(self, state: Iterable[str]) -> list[Goal]:
        """The goals the learned rules (learned_goal/1) give in this state."""
        if "learned_goal/1" not in self.defined:
            return []
        return [tuple(g) for g in self._once("agent_learned(M, S, Gs)", S=joined(state))["Gs"]]

    def priority(self, state: Iterable[str], goal: Goal) -> int:
        """goal_priority/2 of a goal in a state (default 1)."""
        if "goal_priority/2" not in self.defined:
            return 1
        return self._once("agent_priority(M, S, G, P)", S=joined(state), G=list(goal))["P"]

    def weaker(self, state: Iterable[str], goal: Goal) -> Goal | None:
        """The weaker goal weaker_goal/2 offers for a goal out of reach, if any."""
        if "weaker_goal/2" not in self.defined:
            return None
        r = self.domain.ask_rules("agent_weaker(M, S, G, W)", S=joined(state), G=list(goal),
                                  must=False)
        return tuple(r["W"]) if r is not None else None

    def strategies(self) -> tuple[dict[str, tuple[str, ...]], str]:
        """Each strategy's goal sources, and the domain's default strategy."""
        r = self._once("agent_strategies(M, Ss, D)")
        return {name: tuple(sources) for name, sources in r["Ss"]}, r["D"]

    # -- evaluation -----------------------------------------------------------------------
    def value(self, state: Iterable[str], goal: Goal):
        """What achieving `goal` is worth in `state`, the state it was achieved in."""
        if "goal_value/2" not in self.defined:
            return 0
        return self._once("agent_value(M, S, G, V)", S=joined(state), G=list(goal))["V"]

    def achieved_effects(self, state: Iterable[str], goal: Goal) -> tuple[list[str], list[str]]:
        """(deletes, adds): what the world does when the agent achieves `goal`."""
        if "achieved_effects/3" not in self.defined:
            return [], []
        r = self._once("agent_achieved_effects(M, S, G, D, A)", S=joined(state), G=list(goal))
        return list(r["D"]), list(r["A"])

    def tallies(self) -> list[str]:
        """The counters a run reports besides the score, in declaration order."""
        return list(self._once("agent_tallies(M, Ns)")["Ns"])

    def counted(self, state: Iterable[str], kind: str, subject) -> list[str]:
        """The tallies that count a goal just achieved (kind `achieved`, a goal) or an event of
        the world (kind `event`, its text)."""
        if "tally/2" not in self.defined:
            return []
        return list(self._once("agent_counted(M, S, K, X, Ns)", S=joined(state), K=kind,
                               X=list(subject) if kind == "achieved" else subject)["Ns"])

    # -- parameters -----------------------------------------------------------------------
    def parameters(self) -> list[Parameter]:
        return [Parameter(p["name"], p["type"], p["default"], p["doc"], p["value"])
                for p in self._once("agent_parameters(M, Ps)")["Ps"]]

    def set_parameter(self, name: str, value) -> None:
        """Set a parameter; KbError (from Prolog's error) names what is wrong with the value."""
        try:
            prolog.once("agent_set_parameter(M, N, V)", M=self.module, N=name, V=value)
        except prolog.QueryError as e:
            raise KbError(str(e)) from None
        self.domain.settings[name] = value         # remembered answers depend on it

    # -- the world ------------------------------------------------------------------------
    def chances(self, state: Iterable[str], cycle: int) -> list[tuple[float, list[str]]]:
        """(probability, events): this cycle one of the events happens with that probability."""
        if "chance/3" not in self.defined:
            return []
        state = frozenset(state)
        return [(p, list(events)) for p, events in self.domain.recall(
            ("chances", state, cycle), lambda: tuple(
                (pair[0], tuple(pair[1])) for pair in
                self._once("agent_chances(M, S, C, Cs)", S=joined(state), C=cycle)["Cs"]))]

    # -- on a robot -------------------------------------------------------------------------
    def unseen(self, state: Iterable[str]) -> frozenset:
        """The atoms of a state that the robot's view cannot tell (not perceivable/1)."""
        return frozenset(self._once("robot_unseen(M, S, K)", S=list(state))["K"])

    def perceived(self, unseen: Iterable[str], poses: dict[str, list[float]],
                  held: Iterable[str]) -> frozenset:
        """The atoms the domain's perceived/3 makes of a view (poses by name, names held), in
        the state of what the robot does not see (`unseen`: the types, say)."""
        view = [[name, *xyz] for name, xyz in sorted(poses.items())]
        return frozenset(self._once("robot_perceived(M, S, P, H, A)", S=joined(unseen), P=view,
                                    H=list(held))["A"])

    def skills(self, state: Iterable[str], action: str) -> list:
        """The robot skills ([name, args]) that carry an action out ([]: none needed)."""
        return self._once("robot_skills_of(M, S, A, Sk)", S=joined(state), A=action)["Sk"]

    def pieces(self, state: Iterable[str]) -> list[list]:
        """[name, shape, width, height, colour] of each piece robot_piece/5 describes."""
        return self._once("robot_pieces(M, S, P)", S=joined(state))["P"]


AGENT_CLAUSES = ("scheduled_goal/2", "exogenous_goal/2", "strategy/2", "goal_value/2", "tally/2",
                 "chance/3", "learned_goal/1")      # a domain that has one is meant to run


def agent_findings(domain) -> list:
    """What `midca check` says about running a domain as an agent: the checks of agent.pl at
    their lines, and, for a domain meant to run (it has problems/start.pl or an agent's
    clause), what is missing for that, at the domain's folder."""
    from midca.errors import Finding
    from midca.logic.domain import START, Problem, _findings
    from midca.errors import KbError
    found = _findings(prolog.once("agent_lint(M, F)", M=domain.module)["F"])
    start = domain.folder / START
    defined = set(prolog.once("findall(_T, (member(_T, Ts), term_string(_PI, _T), "
                              "current_predicate(M:_PI)), Ds)", M=domain.module, Ts=list(AGENT_CLAUSES))["Ds"])
    if not start.is_file() and not defined:
        return found                               # a domain for planning, not for the agent
    where = str(domain.folder)
    goal = ()
    if start.is_file():
        try:
            goal = Problem.load(start).goal
        except KbError as e:
            return found + e.findings
    else:
        found.append(Finding(where, 0, f"no {START}: `midca run` needs a start problem "
                                       "(or --problem FILE)", "warning"))
    schedule, _ = Vocabulary(domain).schedule()
    if not schedule and "exogenous_goal/2" not in defined and not goal:
        found.append(Finding(where, 0, "nothing gives the agent a goal: declare scheduled_goal/2 "
                                       f"or exogenous_goal/2, or give {START} a goal/1"))
    tasks = domain.describe()["tasks"]
    if "achieve/1" not in tasks:
        found.append(Finding(where, 0, "no method for achieve/1: the htn planner cannot plan for "
                                       "the agent's goals (the asp planner can)", "warning"))
    return found

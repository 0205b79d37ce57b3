% Abduction over a history of observations, in the manner of DiscoverHistory
% (Molineaux and Aha): an explanation is a set of hidden causes and of events
% that happened at given episodes, consistent with every observation at its
% time and accounting for as many of them as can be accounted for.
%
% An episode is one cycle in which the agent saw something other than it
% expected.  Its events happen after the agent's action and before the
% observation: their preconditions hold in the state the agent expected, and
% their effects are what it saw.  Grounded once per domain, set of static
% facts and number of slots; each question only switches the externals.
%
% Input, from the engine:
%   the static facts of the state (types, static relations) as plain facts
%   event(E)      E is a ground instance of the domain's event/4, with
%   pre(E,F), pre_not(E,F), add(E,F), del(E,F)  its fluent preconditions and effects
%   slot(T)       T = 0..S-1: the episodes a question may hold, oldest first
%   used(T)       episode T is part of this question             (external)
%   before(F,T)   atom F held before episode T's events           (external)
%   obs(L,T)      literal L was observed at T against expectation  (external)
% Input, from a domain's patterns (kb/README.md, "Explanation patterns"):
%   abducible(H,C)  H may be assumed at cost C (abducible(H): at cost 1): an
%                   event may happen at any episode, C each time; any other
%                   literal is a hidden cause, assumed once for the history
%   requires(H,L)   H may be assumed only where literal L holds
%   cause(R,E), if(R,A)  a causal rule R: where every antecedent A holds, E does
%   observable(L)   a literal the patterns test but no rule or event names
%   incompatible(L1,L2)  L1 and L2 never hold at one episode (an integrity
%                   constraint of the world, such as "the walker is in one cell")
%   counter(G,L,P), symptom(N,L)  read by the engine, not used here
% Literals are atoms, or neg(Atom) for a negated atom.
% Output:
%   hap(E,T)          event E happened at episode T
%   hyp(H)            hidden cause H is assumed
%   applies(R,T)      causal rule R applies at T
%   relevant(L,T)     L lies on the derivation of an observation
%   unexplained(L,T)  an observation nothing accounts for
%
% Part blocker(j), grounded by the engine for j = 1, 2, ... as it needs them: while
% blocker_on(j) holds, a model with every assumption that the externals blocker_hyp(j,_)
% and blocker_hap(j,_,_) name is ruled out.  The engine finds its next best explanation
% under blockers for those it has found (a model with all of an explanation's
% assumptions is that explanation, or a worse one).

#program base.

% --- input: the literals the patterns and events speak of -------------------------
abducible(H,1) :- abducible(H).
hidden(H) :- abducible(H,_), not event(H).
mention(F) :- pre(_,F).        mention(F) :- pre_not(_,F).
mention(F) :- add(_,F).        mention(F) :- del(_,F).
mention(E) :- cause(_,E).      mention(A) :- if(_,A).
mention(L) :- requires(_,L).   mention(L) :- observable(L).
mention(L) :- incompatible(L,_).  mention(L) :- incompatible(_,L).
mention(H) :- hidden(H).
negative(neg(F)) :- mention(neg(F)).
fluent(F) :- mention(neg(F)).
fluent(F) :- mention(F), not negative(F).
literal(F;neg(F)) :- fluent(F).
% The atoms events read or change are the world's: the agent sees all of them,
% so one it did not see is false.  Other literals hold only when derived.
world(F) :- pre(_,F).  world(F) :- pre_not(_,F).  world(F) :- add(_,F).  world(F) :- del(_,F).
#external used(T) : slot(T).
#external before(F,T) : fluent(F), slot(T).
#external obs(L,T) : literal(L), slot(T).

% --- generate: hidden causes, and events at the episodes in use ------------------
{ hyp(H) : hidden(H) }.
{ hap(E,T) : abducible(E,_), event(E) } :- used(T).

% --- define: what holds at an episode after its events ---------------------------
added(F,T) :- hap(E,T), add(E,F).
removed(F,T) :- hap(E,T), del(E,F), not add(E,F).
% An observed literal holds only where something accounts for it: observations
% are what an explanation must explain, not premises it may lean on.
holds(F,T) :- before(F,T), used(T), not removed(F,T), not obs(neg(F),T).
holds(neg(F),T) :- world(F), used(T), not before(F,T), not added(F,T), not obs(F,T).
holds(F,T) :- added(F,T).
holds(neg(F),T) :- removed(F,T).
holds(H,T) :- hyp(H), used(T).
applies(R,T) :- cause(R,_), used(T), holds(A,T) : if(R,A).
holds(E,T) :- cause(R,E), applies(R,T).

explained(F,T) :- added(F,T).
explained(neg(F),T) :- removed(F,T).
explained(E,T) :- cause(R,E), applies(R,T).
unexplained(L,T) :- obs(L,T), not explained(L,T).

% An assumption must serve an observation that it helps explain.
relevant(L,T) :- obs(L,T), explained(L,T).
relevant(A,T) :- relevant(E,T), cause(R,E), applies(R,T), if(R,A).
useful(E,T) :- hap(E,T), add(E,F), relevant(F,T).
useful(E,T) :- hap(E,T), del(E,F), relevant(neg(F),T).
relevant(L,T) :- useful(E,T), requires(E,L).
needed(H) :- hyp(H), relevant(H,T).

% --- test ---------------------------------------------------------------------------
% An event happens only where its preconditions held.
:- hap(E,T), pre(E,F), not before(F,T).
:- hap(E,T), pre_not(E,F), before(F,T).
% Its effects are what was seen: no change that nobody saw.
:- added(F,T), not before(F,T), not obs(F,T).
:- added(F,T), obs(neg(F),T).
:- removed(F,T), before(F,T), not obs(neg(F),T).
:- removed(F,T), obs(F,T).
% No idle assumption, none where what it requires does not hold.
:- hap(E,T), not useful(E,T).
:- hyp(H), not needed(H).
:- hap(E,T), requires(E,L), not holds(L,T).
:- hyp(H), requires(H,L), relevant(H,T), not holds(L,T).
% No contradiction, and one derivation a literal (no redundant cause).
:- holds(F,T), holds(neg(F),T).
:- incompatible(L1,L2), holds(L1,T), holds(L2,T).
:- relevant(L,T), #count { rule,R : cause(R,L), applies(R,T) ;
                           event,E : hap(E,T), add(E,L) ;
                           event,E : hap(E,T), del(E,F), L = neg(F) } > 1.

% --- optimise: explain the most, then the lowest cost, then the fewest assumptions -
#minimize { 1@3,L,T : unexplained(L,T) }.
#minimize { C@2,hyp,H : hyp(H), abducible(H,C) ; C@2,hap,E,T : hap(E,T), abducible(E,C) }.
#minimize { 1@1,hyp,H : hyp(H) ; 1@1,hap,E,T : hap(E,T) }.

% --- display ------------------------------------------------------------------------
#show hap/2.
#show hyp/1.
#show applies/2.
#show relevant/2.
#show unexplained/2.

#program blocker(j).
% --- check: not an explanation already found, nor one that contains it -------------
#external blocker_on(j).
#external blocker_hyp(j,H) : hidden(H).
#external blocker_hap(j,E,T) : abducible(E,_), event(E), slot(T).
:- blocker_on(j), hyp(H) : blocker_hyp(j,H); hap(E,T) : blocker_hap(j,E,T).

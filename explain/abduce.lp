% Abduction over explanation patterns: choose hypotheses that, with the
% patterns' causal rules and the known state, entail every observation and
% contradict none.  Grounded once per set of objects; the state and the
% observations are switched through externals on each call.
%
% Input, from a domain's patterns (see kb/README.md, "Explanation patterns"):
%   abducible(H,C)   H may be assumed, at cost C (abducible(H): at cost 1)
%   cause(R,E)       rule instance R, when it fires, makes literal E true
%   if(R,A)          R fires only when literal A holds (one fact per antecedent)
%   requires(H,L)    H may be assumed only while literal L holds
%   observable(L)    a literal the patterns test with known/1 but no rule names
%   counter(G,L,P)   achieving goal G blocks literal L; P is G's priority
% Input, from the engine:
%   the type facts of the state (block(a), ...), as plain facts
%   known(L)         L holds in the known state           (external)
%   obs(L)           L was observed and must be explained  (external)
% Literals are atoms, or neg(Atom) for a negated atom.
% Output:
%   hyp(H)           the hypotheses of an explanation
%   fires(R)         the rules that fire
%   relevant(L)      literals on a derivation of an observation

% --- input: the literals the patterns speak of ---------------------------------
#program base.
abducible(H,1) :- abducible(H).
literal(E) :- cause(_,E).
literal(A) :- if(_,A).
literal(H) :- abducible(H,_).
literal(L) :- requires(_,L).
literal(L) :- observable(L).
literal(F) :- literal(neg(F)).      % so that a known F can contradict a derived neg(F)
#external known(L) : literal(L).
#external obs(L) : literal(L).

% --- guess: any set of hypotheses ------------------------------------------------
{ hyp(H) : abducible(H,_) }.

% --- define: what holds, which rules fire ----------------------------------------
% An observed literal holds only when it is derived: observations are what
% an explanation must account for, not premises it may lean on.
holds(L) :- hyp(L).
holds(L) :- known(L), not obs(L).
fires(R) :- cause(R,_), holds(A) : if(R,A).
holds(E) :- cause(R,E), fires(R).
explained(L) :- cause(R,L), fires(R).

relevant(L) :- obs(L).
relevant(A) :- relevant(E), cause(R,E), fires(R), if(R,A).

% --- check: every observation explained, no idle hypothesis, no contradiction ----
:- obs(L), not explained(L).
:- hyp(H), not relevant(H).
:- relevant(L), #count { R : cause(R,L), fires(R) } > 1.   % one derivation a literal: no redundancy
:- hyp(H), requires(H,L), not holds(L).
:- holds(F), known(neg(F)).
:- holds(neg(F)), known(F).
:- holds(F), holds(neg(F)).

% --- optimise: lowest total cost, then fewest hypotheses -------------------------
#minimize { C@2,H : hyp(H), abducible(H,C) }.
#minimize { 1@1,H : hyp(H) }.

% --- display -------------------------------------------------------------------------
#show hyp/1.
#show fires/1.
#show relevant/1.

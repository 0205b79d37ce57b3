% Explanation patterns of the arsonist world (MIDCA 1.3, Table 1, left column).
%
% Input: the type facts of the state (block/1, arsonist/1, ...); the engine's
% known/1 and obs/1 (explain/abduce.lp).
% Output: abducible/2, cause/2, if/2, requires/2 and counter/3 facts.
%
% A block that is not clear when it was expected to be is explained by a
% fire; a fire by an accident, or by an arsonist at work.  One arsonist
% explains any number of fires, so it wins once there are two.

% --- input: the pieces that can burn --------------------------------------------
piece(X) :- block(X).
piece(X) :- pyramid(X).

% --- abducibles: what may be assumed, at what cost -----------------------------
abducible(accident(X), 2) :- piece(X).          % the piece caught fire by itself
abducible(at_work(P), 3) :- arsonist(P).        % an arsonist is setting fires ...
abducible(lit(P,X), 0) :- arsonist(P), piece(X). % ... and lit this piece
requires(at_work(P), free(P)) :- arsonist(P).   % only a free arsonist sets fires

% --- causal rules: cause(Rule, Effect) and one if(Rule, Antecedent) each --------
cause(fire_blocks(X), neg(clear(X))) :- block(X).   % nothing is put on a burning block
if(fire_blocks(X), onfire(X)) :- block(X).

cause(accidental_fire(X), onfire(X)) :- piece(X).
if(accidental_fire(X), accident(X)) :- piece(X).

cause(arson(P,X), onfire(X)) :- arsonist(P), piece(X).
if(arson(P,X), at_work(P)) :- arsonist(P), piece(X).
if(arson(P,X), lit(P,X)) :- arsonist(P), piece(X).

% --- goals: counter(Goal, Literal, Priority), Goal blocks Literal ------------------
counter(neg(onfire(X)), onfire(X), 2) :- piece(X).       % put the fire out
counter(neg(free(P)), at_work(P), 3) :- arsonist(P).     % apprehend the arsonist

/** <module> The arsonist world of MIDCA 1.3: houses of blocks, and fires

Blocks are walls and pyramids are roofs; a tower with a pyramid on top is
a finished house (the blocks world's domain is included whole).  Blocks
catch fire, by accident or because an arsonist lights them; the agent can
put a fire out, search for the arsonist and apprehend them.  Fire and arson are events (event/4): the simulator applies
them, the planner never chooses them.
*/

% --- the blocks world: blocks, a hand, pickup, putdown, stack, unstack ----
:- include(kb('domains/blocksworld/domain.pl')).

% --- types and predicates ---------------------------------------------------
type(pyramid).                   % a roof: not a block, so nothing is stacked on it
type(arsonist).
type(location).                  % a place where an arsonist may hide

predicate(onfire(piece)).        % a block or a pyramid burns
predicate(free(arsonist)).       % not yet apprehended
predicate(hides(arsonist, location)).
predicate(searched(arsonist, location)).

% --- operators: operator(Head, Preconditions, Deletes, Adds) ----------------
operator(putoutfire(X),
         [onfire(X)],
         [onfire(X)],
         []).
operator(searchfor(P, L),
         [free(P), location(L), \+ searched(P, L)],
         [],
         [searched(P, L)]).
operator(apprehend(P),
         [free(P), hides(P, L), searched(P, L)],
         [free(P)],
         []).

% --- events: event(Head, Preconditions, Deletes, Adds) -------------------
event(catchfire(X),
      [piece(X), \+ onfire(X)],
      [],
      [onfire(X)]).
event(lightonfire(P, X),
      [free(P), piece(X), \+ onfire(X)],
      [],
      [onfire(X)]).

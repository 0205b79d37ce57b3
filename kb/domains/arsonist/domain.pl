/** <module> The arsonist world of MIDCA 1.3: houses of blocks, and fires

Blocks are walls and pyramids are roofs; a tower with a pyramid on top is
a finished house.  Blocks catch fire, by accident or because an arsonist
lights them; the agent can put a fire out, search for the arsonist and
apprehend them.  Fire and arson are events (event/4): the simulator applies
them, the planner never chooses them.
*/

% --- types and predicates -----------------------------------------------
type(block).                     % a wall: anything can be stacked on it
type(pyramid).                   % a roof: nothing can be stacked on it
type(arsonist).
type(location).                  % a place where an arsonist may hide

predicate(on(piece, piece)).
predicate(ontable(piece)).
predicate(clear(piece)).
predicate(holding(piece)).
predicate(handempty).
predicate(onfire(block)).
predicate(free(arsonist)).       % not yet apprehended
predicate(hides(arsonist, location)).
predicate(searched(arsonist, location)).

% --- operators: operator(Head, Preconditions, Deletes, Adds) -------------
operator(pickup(X),
         [clear(X), ontable(X), handempty],
         [clear(X), ontable(X), handempty],
         [holding(X)]).
operator(putdown(X),
         [holding(X)],
         [holding(X)],
         [ontable(X), clear(X), handempty]).
operator(stack(X, Y),
         [holding(X), clear(Y), block(Y), X \== Y],
         [holding(X), clear(Y)],
         [on(X, Y), clear(X), handempty]).
operator(unstack(X, Y),
         [on(X, Y), clear(X), handempty],
         [on(X, Y), clear(X), handempty],
         [holding(X), clear(Y)]).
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
      [block(X), \+ onfire(X)],
      [],
      [onfire(X)]).
event(lightonfire(P, X),
      [free(P), block(X), \+ onfire(X)],
      [],
      [onfire(X)]).

/** <module> A windy grid with quicksand: a walker visits waypoints

A walker moves between the cells of a grid, one step north, south, east or
west at a time.  Two things happen that the walker does not choose: a gust
of wind pushes it one cell on, and a cell of quicksand traps it until it
climbs out.  Which cells hold quicksand is known (quicksand/1, static); when
it sinks, and where the wind blows it, is not.

Cells are c(X, Y); adjacent(From, To, Direction) is a static relation of the
problem, so the planners and the explainer ground moves and gusts over the
grid's own cells only.
*/

% --- types and predicates ---------------------------------------------------
type(cell).
type(direction).

predicate(adjacent(cell, cell, direction)).   % static: the grid
predicate(quicksand(cell)).                    % static: where it is
predicate(at(cell)).                           % the walker is in the cell
predicate(trapped).                            % stuck in quicksand

% --- operators: operator(Head, Preconditions, Deletes, Adds) ----------------
operator(move(From, To),
         [at(From), \+ trapped, adjacent(From, To, _)],
         [at(From)],
         [at(To)]).
operator(climb_out,
         [trapped],
         [trapped],
         []).

% --- events: event(Head, Preconditions, Deletes, Adds) ----------------------
event(gust(From, To),                  % the wind pushes the walker one cell on
      [at(From), \+ trapped, adjacent(From, To, _)],
      [at(From)],
      [at(To)]).
event(sink(C),                         % the quicksand takes the walker
      [at(C), quicksand(C), \+ trapped],
      [],
      [trapped]).

% --- methods: achieve(Goal) for at(Cell) and not(trapped) goals -------------
method(achieve(Goal), free_first,
       [trapped],
       [climb_out, achieve(Goal)]).
method(achieve(Goal), walk,
       [member(at(C), Goal)],
       [walk_to(C)]).
method(achieve(Goal), done,
       [reached(Goal)],
       []).

method(walk_to(C), walk, [at(C)], []).
method(walk_to(C), walk, [at(From), next_cell(From, C, Next)], [move(From, Next), walk_to(C)]).

% --- axioms ---------------------------------------------------------------------

%!  reached(+Goal) is semidet.
%   The walker is free and in every cell Goal names.
reached(Goal) :-
    \+ trapped,
    forall(member(at(C), Goal), at(C)).

%!  next_cell(+From, +To, -Next) is semidet.
%   Next is the first cell on a shortest way from From to To that keeps off
%   quicksand where it can (through quicksand only when there is no other way).
next_cell(From, To, Next) :-
    (   way(From, To, [From], dry, Way) -> true ; way(From, To, [From], any, Way) ),
    Way = [From, Next|_].

way(From, To, _, Ground, Way) :-
    breadth([[From]], To, [From], Ground, Rev),
    reverse(Rev, Way).

breadth([[To|Rest]|_], To, _, _, [To|Rest]) :- !.
breadth([[C|Rest]|Queue], To, Seen, Ground, Way) :-
    findall([N, C|Rest], ( adjacent(C, N, _), \+ memberchk(N, Seen), passable(N, To, Ground) ), Longer),
    findall(N, member([N|_], Longer), New),
    append(Seen, New, Seen1),
    append(Queue, Longer, Queue1),
    breadth(Queue1, To, Seen1, Ground, Way).

passable(_, _, any).
passable(N, To, dry) :- ( N == To -> true ; \+ quicksand(N) ).

% --- display ----------------------------------------------------------------------

%!  picture(-Lines) is det.
%   The grid as text, north up: W the walker (T when trapped), ~ quicksand.
picture(Lines) :-
    findall(X, adjacent(c(X, _), _, _), Xs0), max_list(Xs0, MaxX),
    findall(Y, adjacent(c(_, Y), _, _), Ys0), max_list(Ys0, MaxY),
    numlist(1, MaxY, Ys0r), reverse(Ys0r, Ys),
    numlist(1, MaxX, Xs),
    findall(Line, ( member(Y, Ys),
                    findall(Ch, ( member(X, Xs), cell_char(c(X, Y), Ch) ), Chs),
                    atomic_list_concat(Chs, ' ', Line) ), Lines).

%!  pictured(+Atom) is semidet.
%   What the picture shows: the whole state.
pictured(cell(_)).
pictured(direction(_)).
pictured(adjacent(_, _, _)).
pictured(quicksand(_)).
pictured(at(_)).
pictured(trapped).

cell_char(C, Ch) :-
    (   at(C) -> ( trapped -> Ch = 'T' ; Ch = 'W' )
    ;   quicksand(C) -> Ch = '~'
    ;   Ch = '.'
    ).

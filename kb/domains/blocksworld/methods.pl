/** <module> Near-optimal tower building: Gupta and Nau's methods

achieve(Goal) for a goal of on/2, ontable/1 and clear/1 atoms.  The rule:
move a clear block straight to its final place whenever one can go there;
only when none can, move a misplaced block that is in the way to the table.
Its plans are at most twice the optimal length and usually within a few
percent of it.

To stay fast on thousands of blocks, the methods never rescan the blocks
after a move.  They carry three values from move to move: Home, the blocks
that can go to their final place now; Stuck, the misplaced clear blocks
that are in the way; and Done, an assoc of the blocks already in their
final place (such a block is never moved again).  After each move they add
only what the move changed.  A block that can go home stays able to until
it is moved, so an entry is checked once more when taken and dropped if it
is stale.
*/

% --- methods -------------------------------------------------------------
% A plan interrupted for another goal may leave a block in the hand.
method(achieve(Goal), free_hand,
       [holding(X), \+ goal_holds],
       [putdown(X), achieve(Goal)]).

method(achieve(_), towers,
       [initially_done(Done), candidates(Done, Home, Stuck)],
       [move_blocks(Home, Stuck, Done)]).

method(move_blocks(Home0, Stuck0, Done), towers,
       [choose_move(Home0, Stuck0, Done, X, To, Kind, Home, Stuck), position(X, From)],
       [move(X, To), after_move(Kind, X, From, Home, Stuck, Done)]).
method(move_blocks(_, _, _), towers,
       [goal_holds],
       []).

method(after_move(Kind, X, From, Home0, Stuck0, Done0), towers,
       [now_done(Kind, X, Done0, Done), freed(Kind, X, From, Done, Home0, Stuck0, Home, Stuck)],
       [move_blocks(Home, Stuck, Done)]).

method(move(X, table), to_table,
       [on(X, Y)],
       [unstack(X, Y), putdown(X)]).
method(move(X, Y), to_block,
       [Y \== table, on(X, Z)],
       [unstack(X, Z), stack(X, Y)]).
method(move(X, Y), to_block,
       [Y \== table, ontable(X)],
       [pickup(X), stack(X, Y)]).

% --- axioms --------------------------------------------------------------

%!  position(+X, -Where) is semidet.
%   Where is the block X is on, or table.
position(X, Where) :-
    (   on(X, Y) -> Where = Y ; ontable(X) -> Where = table ).

%!  target(+X, -Where) is det.
%   Where X belongs: the block the goal puts it on, else the table.
target(X, Where) :-
    (   goal(on(X, Y)) -> Where = Y ; Where = table ).

%!  in_place(+X) is semidet.
%   X and everything under it are where they belong, and nothing the goal
%   reserves for the spot under X is in the way.  Used on the initial state
%   only; after that, Done says it.
in_place(X) :-
    ontable(X), !,
    \+ goal(on(X, _)).
in_place(X) :-
    on(X, Y),
    (   goal(on(X, Y))
    ->  true
    ;   \+ goal(on(X, _)), \+ goal(ontable(X)), \+ goal(on(_, Y)), \+ goal(clear(Y))
    ),
    in_place(Y).

initially_done(Done) :-
    findall(X-true, ( ( ontable(X) ; on(X, _) ), in_place(X) ), Pairs),
    list_to_assoc(Pairs, Done).

done(X, Done) :-
    get_assoc(X, Done, _).

%!  ready(+X, +Done, -To) is semidet.
%   X is clear, misplaced, and its place To is free now.
ready(X, Done, To) :-
    clear(X),
    \+ done(X, Done),
    target(X, To),
    (   To == table -> true ; clear(To), done(To, Done) ).

stuck(X, Done) :-
    clear(X), \+ ontable(X), \+ done(X, Done).

candidates(Done, Home, Stuck) :-
    findall(X, ( clear(X), ready(X, Done, _) ), Home),
    findall(X, ( stuck(X, Done), \+ ready(X, Done, _) ), Stuck).

%!  choose_move(+Home0, +Stuck0, +Done, -X, -To, -Kind, -Home, -Stuck) is semidet.
%   The next move: a block that can go home (Kind home), else a stuck
%   block to the table (Kind aside).
choose_move(Home0, Stuck0, Done, X, To, Kind, Home, Stuck) :-
    (   first(Home0, ready_to(Done, To), X, Home)
    ->  Kind = home, Stuck = Stuck0
    ;   first(Stuck0, stuck_(Done), X, Stuck),
        Kind = aside, To = table, Home = []
    ).

ready_to(Done, To, X) :- ready(X, Done, To).
stuck_(Done, X) :- stuck(X, Done).

first([X|Xs], Test, Y, Rest) :-
    (   call(Test, X) -> Y = X, Rest = Xs ; first(Xs, Test, Y, Rest) ).

now_done(home, X, Done0, Done) :- put_assoc(X, Done0, true, Done).
now_done(aside, _, Done, Done).

%!  freed(+Kind, +X, +From, +Done, +Home0, +Stuck0, -Home, -Stuck) is det.
%   Add the blocks that moving X off From has let go home or left in the way.
freed(Kind, X, From, Done, Home0, Stuck0, Home, Stuck) :-
    findall(B, freed_home(Kind, X, From, Done, B), New),
    append(New, Home0, Home),
    (   From \== table, stuck(From, Done), \+ ready(From, Done, _)
    ->  Stuck = [From|Stuck0]
    ;   Stuck = Stuck0
    ).

freed_home(home, X, _, Done, Z) :- goal(on(Z, X)), ready(Z, Done, _).
freed_home(_, _, From, Done, From) :- From \== table, ready(From, Done, _).
freed_home(_, _, From, Done, Z) :- From \== table, done(From, Done), goal(on(Z, From)), ready(Z, Done, _).

goal_holds :-
    \+ ( goal(G), \+ G ).

:- module(blocks_floor,
          [ floor_plan/3                        % +Init, +Goal, -Plan
          ]).
:- use_module(library(apply), [maplist/2]).
:- use_module(library(assoc), [list_to_assoc/2, get_assoc/3, put_assoc/4]).
:- use_module(library(lists), [append/3]).
:- set_prolog_flag(optimise, true).
:- op(0, fx, table).                    % table is a place here, not a directive

/** <module> The Gupta-Nau methods as a bare Prolog loop: the Prolog floor

kb/domains/blocksworld/methods.pl written out as one deterministic loop, for
benchmarks/blocks_floor.py: the same axioms (ready/3, stuck/2, freed/8, the
Home / Stuck / Done bookkeeping, Done an assoc), taken in the same order,
so that it finds the very plan midca's HTN planner finds, but with no HTN
engine between them and the machine: no tasks, no methods to choose, no
search, no store, no loop or dead-end memo.  The state is the module's
dynamic facts, changed with retract/1 and assertz/1 (nothing is ever undone,
so no choice point is left).  It is what the methods cost in SWI-Prolog on
its own, beside the plain-Python floor of the same methods.
*/

:- dynamic on/2, ontable/1, clear/1, holding/1, handempty/0, block/1.
:- dynamic goal_on/2, goal_ontable/1, goal_clear/1.

%!  floor_plan(+Init:list(string), +Goal:list(string), -Plan:string) is semidet.
%
%   Plan, one text with an action a line, is the plan of the methods for
%   the atoms Init and Goal (texts); fails if they find none.  Init is
%   taken in the order given (sorted, as midca stores a state).

floor_plan(Init, Goal, Plan) :-
    retractall(on(_, _)), retractall(ontable(_)), retractall(clear(_)),
    retractall(holding(_)), retractall(handempty), retractall(block(_)),
    retractall(goal_on(_, _)), retractall(goal_ontable(_)), retractall(goal_clear(_)),
    maplist(add_text, Init),
    maplist(add_goal_text, Goal),
    free_hand(Actions, Actions1),
    initially_done(Done),
    candidates(Done, Home, Stuck),
    move_blocks(Home, Stuck, Done, Actions1),
    with_output_to(string(Plan), maplist(write_line, Actions)).

add_text(Text) :-
    term_string(Atom, Text),
    assertz(Atom).

add_goal_text(Text) :-
    term_string(Atom, Text),
    Atom =.. [Name|Args],
    atom_concat(goal_, Name, GoalName),
    GoalAtom =.. [GoalName|Args],
    assertz(GoalAtom).

write_line(A) :-
    write_term(A, [quoted(true)]),
    nl.

%   The methods: free_hand, towers (move_blocks/4), after a move (after_move),
%   move/2's two actions.  Actions is a difference list ending in Tail.

free_hand(Actions, Tail) :-
    (   holding(X), \+ goal_holds
    ->  apply(putdown(X)),
        Actions = [putdown(X)|Tail]
    ;   Actions = Tail
    ).

move_blocks(Home0, Stuck0, Done0, Actions) :-
    (   choose_move(Home0, Stuck0, Done0, X, To, Kind, Home1, Stuck1)
    ->  position(X, From),
        move(X, From, To, Actions, Rest),
        now_done(Kind, X, Done0, Done),
        freed(Kind, X, From, Done, Home1, Stuck1, Home, Stuck),
        move_blocks(Home, Stuck, Done, Rest)
    ;   goal_holds,
        Actions = []
    ).

move(X, From, table, [unstack(X, From), putdown(X)|T], T) :-
    !,
    apply(unstack(X, From)), apply(putdown(X)).
move(X, table, To, [pickup(X), stack(X, To)|T], T) :-
    !,
    apply(pickup(X)), apply(stack(X, To)).
move(X, From, To, [unstack(X, From), stack(X, To)|T], T) :-
    apply(unstack(X, From)), apply(stack(X, To)).

%   apply(+Action): the four operators' effects (their preconditions hold:
%   the methods chose the action so that they do).

apply(pickup(X)) :-
    retract(ontable(X)), retract(clear(X)), retract(handempty),
    assertz(holding(X)).
apply(putdown(X)) :-
    retract(holding(X)),
    assertz(ontable(X)), assertz(clear(X)), assertz(handempty).
apply(stack(X, Y)) :-
    retract(holding(X)), retract(clear(Y)),
    assertz(on(X, Y)), assertz(clear(X)), assertz(handempty).
apply(unstack(X, Y)) :-
    retract(on(X, Y)), retract(clear(X)), retract(handempty),
    assertz(holding(X)), assertz(clear(Y)).

%   The axioms, as in methods.pl.

position(X, Where) :-
    (   on(X, Y) -> Where = Y ; ontable(X) -> Where = table ).

target(X, Where) :-
    (   goal_on(X, Y) -> Where = Y ; Where = table ).

in_place(X) :-
    ontable(X), !,
    \+ goal_on(X, _).
in_place(X) :-
    on(X, Y),
    (   goal_on(X, Y)
    ->  true
    ;   \+ goal_on(X, _), \+ goal_ontable(X), \+ goal_on(_, Y), \+ goal_clear(Y)
    ),
    in_place(Y).

initially_done(Done) :-
    findall(X-true, ( ( ontable(X) ; on(X, _) ), in_place(X) ), Pairs),
    list_to_assoc(Pairs, Done).

done(X, Done) :-
    get_assoc(X, Done, _).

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

freed(Kind, X, From, Done, Home0, Stuck0, Home, Stuck) :-
    findall(B, freed_home(Kind, X, From, Done, B), New),
    append(New, Home0, Home),
    (   From \== table, stuck(From, Done), \+ ready(From, Done, _)
    ->  Stuck = [From|Stuck0]
    ;   Stuck = Stuck0
    ).

freed_home(home, X, _, Done, Z) :- goal_on(Z, X), ready(Z, Done, _).
freed_home(_, _, From, Done, From) :- From \== table, ready(From, Done, _).
freed_home(_, _, From, Done, Z) :- From \== table, done(From, Done), goal_on(Z, From), ready(Z, Done, _).

goal_holds :-
    \+ ( goal_on(X, Y), \+ on(X, Y) ),
    \+ ( goal_ontable(X), \+ ontable(X) ),
    \+ ( goal_clear(X), \+ clear(X) ).

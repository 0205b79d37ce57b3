:- module(blocks_floor,
          [ floor_plan/3                        % +Init, +Goal, -Plan
          ]).
:- use_module(library(apply), [maplist/2]).
:- use_module(library(assoc), [list_to_assoc/2, get_assoc/3, put_assoc/4]).
:- use_module(library(lists), [append/3]).
:- set_prolog_flag(optimise, true).
:- op(0, fx, table).                    % table is a place here, not a directive

/** <module> The Gupta-Nau methods as a bare Prolog loop: the Prolog floor

kb/domains/blocksworld/methods.pl run by one deterministic loop, for
benchmarks/blocks_floor.py: its own axioms (ready/3, stuck/2, freed/8, the
Home / Stuck / Done bookkeeping, Done an assoc), included here as they are,
taken in the order its methods take them, so that it finds the very plan
midca's HTN planner finds, but with no HTN engine between them and the
machine: no tasks, no methods to choose, no search, no store, no loop or
dead-end memo.  The state and the goal are this module's dynamic facts
(the goal as goal/1, as midca keeps it), the state changed with retract/1
and assertz/1 (nothing is ever undone, so no choice point is left).  It is
what the methods cost in SWI-Prolog on its own, beside the plain-Python
floor of the same methods.
*/

:- dynamic on/2, ontable/1, clear/1, holding/1, handempty/0, block/1.
:- dynamic goal/1.

%!  floor_plan(+Init:list(string), +Goal:list(string), -Plan:string) is semidet.
%
%   Plan, one text with an action a line, is the plan of the methods for
%   the atoms Init and Goal (texts); fails if they find none.  Init is
%   taken in the order given (sorted, as midca stores a state).

floor_plan(Init, Goal, Plan) :-
    retractall(on(_, _)), retractall(ontable(_)), retractall(clear(_)),
    retractall(holding(_)), retractall(handempty), retractall(block(_)),
    retractall(goal(_)),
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
    assertz(goal(Atom)).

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

%   The axioms: methods.pl's own (its method/4 facts come along, unused).

:- include('../kb/domains/blocksworld/methods.pl').

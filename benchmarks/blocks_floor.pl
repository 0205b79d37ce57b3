:- module(blocks_floor,
          [ floor_plan/3,                       % +Init, +Goal, -Plan
            floor_check/4                       % +Init, +Plan, +Goal, -Valid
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
dead-end memo.  It is what the methods cost in SWI-Prolog on its own,
beside the plain-Python floor of the same methods, and floor_check/4 what
a check of a plan by simulation costs.

The state is kept the fastest way SWI-Prolog has to change a value found
by an atom: a global variable per block, named by the block itself (a
lookup hashed in C, no clause to find, nothing to assert or retract),
holding s(Below, Clear): Below the block it is on, table, or hand while
the hand holds it; Clear 1 or 0.  The hand is the global variable
'$floor_hand' (a block or none).  Global variables belong to a thread, so
each call runs in a thread of its own, which takes them along when it
ends; block/1 and goal/1 are its thread-local facts.
*/

:- thread_local block/1, goal/1.

%!  floor_plan(+Init:list(string), +Goal:list(string), -Plan:string) is semidet.
%
%   Plan, one text with an action a line, is the plan of the methods for
%   the atoms Init and Goal (texts); fails if they find none.  Init is
%   taken in the order given (sorted, as midca stores a state).

floor_plan(Init, Goal, Plan) :-
    in_thread(Plan, plan(Init, Goal, Plan)).

%!  floor_check(+Init:list(string), +Plan:string, +Goal:list(string), -Valid:boolean) is det.
%
%   Valid is true when Plan (one text, an action a line) can be done from
%   Init, each action's preconditions holding when it is, and ends with
%   Goal holding.

floor_check(Init, Plan, Goal, Valid) :-
    in_thread(Valid, check(Init, Plan, Goal, Valid)).

%   in_thread(?Template, :Goal): run Goal once in a thread of its own; its
%   answer's Template comes back (Goal's failure or error too).

in_thread(Template, Goal) :-
    message_queue_create(Q),
    call_cleanup(( thread_create(answer(Goal, Template, Q), Id, []),
                   thread_join(Id, Status),
                   thread_get_message(Q, Answer) ),
                 message_queue_destroy(Q)),
    (   Status == true -> true ; throw(error(floor_thread(Status), _)) ),
    Answer = found(Template).

answer(Goal, Template, Q) :-
    (   catch(Goal, E, true)
    ->  (   var(E) -> thread_send_message(Q, found(Template)) ; thread_send_message(Q, error(E)) )
    ;   thread_send_message(Q, none)
    ).

plan(Init, Goal, Plan) :-
    set_state(Init, Goal),
    free_hand(Actions, Actions1),
    initially_done(Done),
    candidates(Done, Home, Stuck),
    move_blocks(Home, Stuck, Done, Actions1),
    with_output_to(string(Plan), maplist(write_line, Actions)).

check(Init, Plan, Goal, Valid) :-
    set_state(Init, Goal),
    (   actions(Plan, Actions),
        checked(Actions),
        \+ ( goal(G), \+ call(G) )
    ->  Valid = true
    ;   Valid = false
    ).

%   actions(+Plan, -Actions): the lines of Plan, each ending with a newline,
%   read in one go as midca reads a plan.

actions(Plan, Actions) :-
    split_string(Plan, "\n", "", Lines0),
    append(Lines, [""], Lines0),
    atomic_list_concat(Lines, ',', Joined),
    format(string(List), "[~w]", [Joined]),
    catch(term_string(Actions, List), _, fail),
    is_list(Actions).

checked([]).
checked([A|As]) :-
    possible(A),
    apply(A),
    checked(As).

set_state(Init, Goal) :-
    nb_setval('$floor_hand', none),
    maplist(add_text, Init),
    maplist(add_goal_text, Goal).

add_text(Text) :-
    term_string(Atom, Text),
    add(Atom).

%   add(+Atom): an atom of the initial state, the atoms taken in sorted
%   order (block/1 first, then clear/1, holding/1, on/2, ontable/1).

add(block(X)) :- !, assertz(block(X)), nb_setval(X, s(table, 0)).
add(clear(X)) :- !, nb_getval(X, s(B, _)), nb_setval(X, s(B, 1)).
add(holding(X)) :- !, nb_getval(X, s(_, C)), nb_setval(X, s(hand, C)), nb_setval('$floor_hand', X).
add(on(X, Y)) :- !, nb_getval(X, s(_, C)), nb_setval(X, s(Y, C)).
add(ontable(_)) :- !.                   % a block is on the table until put elsewhere
add(handempty).

add_goal_text(Text) :-
    term_string(Atom, Text),
    assertz(goal(Atom)).

write_line(A) :-
    write_term(A, [quoted(true)]),
    nl.

%   The state's predicates, as methods.pl's axioms and the operators ask them.

on(X, Y) :-
    (   atom(X) -> true ; block(X) ),
    nb_getval(X, s(Y0, _)),
    Y0 \== table, Y0 \== hand,
    Y = Y0.

ontable(X) :-
    (   atom(X) -> true ; block(X) ),
    nb_getval(X, s(table, _)).

clear(X) :-
    (   atom(X) -> true ; block(X) ),
    nb_getval(X, s(_, 1)).

holding(X) :-
    nb_getval('$floor_hand', H),
    H \== none,
    X = H.

handempty :-
    nb_getval('$floor_hand', none).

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

%   possible(+Action): the four operators' preconditions hold (as
%   domain.pl states them).

possible(pickup(X)) :- clear(X), ontable(X), handempty.
possible(putdown(X)) :- holding(X).
possible(stack(X, Y)) :- holding(X), clear(Y), block(Y), X \== Y.
possible(unstack(X, Y)) :- on(X, Y), clear(X), handempty.

%   apply(+Action): the four operators' effects.

apply(pickup(X)) :-
    nb_setval(X, s(hand, 0)), nb_setval('$floor_hand', X).
apply(putdown(X)) :-
    nb_setval(X, s(table, 1)), nb_setval('$floor_hand', none).
apply(stack(X, Y)) :-
    nb_setval(X, s(Y, 1)), set_clear(Y, 0), nb_setval('$floor_hand', none).
apply(unstack(X, Y)) :-
    nb_setval(X, s(hand, 0)), set_clear(Y, 1), nb_setval('$floor_hand', X).

set_clear(X, C) :-
    nb_getval(X, s(B, _)),
    nb_setval(X, s(B, C)).

%   The axioms: methods.pl's own (its method/4 facts come along, unused).

:- include('../kb/domains/blocksworld/methods.pl').

:- module(midca_util,
          [                                     % Atoms as text
            term_text/2,                        % ?Term, ?Text
            terms_texts/2,                      % +Terms, -Texts
            lines_text/2,                       % +Terms, -Text
            text_term/2,                        % +Text, -Term
            pi_list/2,                          % +PIs, -Text
                                                % Errors as text
            message_text/2,                     % +Error, -Text
                                                % Goals
            goal_call/3,                        % +Module, +Goal, -Call
            list_goal/2,                        % +Goals, -Goal
                                                % Threads
            in_worker/1,                        % :Goal
            in_worker/2,                        % :Goal, +StackLimit
            release_stacks/0,
            with_lean_stacks/1                  % :Goal
          ]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(apply), [maplist/3, exclude/3]).
:- use_module(library(lists), [append/3, member/2]).
:- use_module(library(prolog_code), [comma_list/2]).

/** <module> What every part of midca's Prolog library needs

Atoms cross between Prolog and Python as text: term_text/2 writes a term
the one way midca writes it (`on(a,b)`), and text_term/2 reads it back.

goal_call/3 is the one goal walker: the linter uses it to find calls to
undefined predicates, the grounder to find axioms over changing facts.  It
knows the control constructs and follows the meta-arguments of every
meta-predicate (findall/3, forall/2, maplist/2, ...) by their declaration,
so the two never disagree on what a goal calls.

```
?- goal_call(user, (a, \+ findall(X, b(X), _)), C).
C = a ;
C = findall(X, b(X), _) ;
C = b(X).
```
*/

                 /*******************************
                 *         ATOMS AS TEXT        *
                 *******************************/

%!  term_text(?Term, ?Text) is det.
%
%   Text is the canonical text of Term, as midca exchanges atoms with
%   Python: quoted, with standard spacing (`on(a,b)`).  With Text given,
%   Term is the term Text denotes.

term_text(T, S) :-
    (   var(S)
    ->  with_output_to(string(S), write_term(T, [quoted(true), spacing(standard)]))
    ;   term_string(T, S)
    ).

%!  terms_texts(+Terms, -Texts) is det.
%
%   Texts are the texts of Terms, in order, as term_text/2 writes each:
%   written into one text and split at the line ends (a quoted atom or
%   string never holds a raw newline), as a text each costs a stream each.

terms_texts([], []) :- !.
terms_texts(Terms, Texts) :-
    lines_text(Terms, All),
    split_string(All, "\n", "", Parts),
    append(Texts, [""], Parts),
    !.

%!  lines_text(+Terms, -Text) is det.
%
%   Text is the texts of Terms (as term_text/2 writes each), each followed
%   by a newline, written in one go.

lines_text(Terms, Text) :-
    with_output_to(string(Text), write_lines(Terms)).

write_lines([]).
write_lines([T|Ts]) :-
    write_term(T, [quoted(true), spacing(standard)]),
    nl,
    write_lines(Ts).

%!  text_term(+Text, -Term) is det.
%
%   Term is the term that Text (a string or an atom) denotes; any other
%   term is taken as it is, so callers may pass texts or terms.
%
%   @error syntax_error(Message) if Text cannot be read.

text_term(Text, T) :-
    (   ( string(Text) ; atom(Text) )
    ->  term_string(T, Text)
    ;   T = Text
    ).

%!  pi_list(+PIs, -Text) is det.
%
%   Text is `a/1, b/2` for the list of Name/Arity PIs, sorted and without
%   duplicates: how messages name what is known.

pi_list(PIs0, Text) :-
    sort(PIs0, PIs),
    maplist(pi_text, PIs, Texts),
    atomic_list_concat(Texts, ', ', Text).

pi_text(N/A, S) :-
    format(string(S), "~w/~w", [N, A]).

                 /*******************************
                 *        ERRORS AS TEXT        *
                 *******************************/

%!  message_text(+Error, -Text) is det.
%
%   Text is what SWI-Prolog would print for Error (message_to_string/2),
%   its lines trimmed and joined into one: a finding or a reason is one
%   line.

message_text(E, Text) :-
    message_to_string(E, S),
    split_string(S, "\n", " \t", Lines0),
    exclude(==(""), Lines0, Lines),
    atomic_list_concat(Lines, ' ', A),
    atom_string(A, Text).

                 /*******************************
                 *             GOALS            *
                 *******************************/

%!  goal_call(+Module, +Goal, -Call) is nondet.
%
%   Call is, on backtracking, each goal that running Goal in Module calls:
%   Goal itself unless it is a control construct (`,`, `;`, `->`, `*->`,
%   `\+`) or a module-qualified goal, then the goals inside those, and the
%   goals in the meta-arguments of a meta-predicate, with the extra
%   arguments its declaration adds (`maplist(p, L)` calls `p(_)`).  A
%   variable calls nothing known in advance; a Call that is no callable
%   term is a mistake for the caller to report.

goal_call(_, G, _) :-
    var(G),
    !,
    fail.
goal_call(M, _:G, Call) :-
    !,
    goal_call(M, G, Call).
goal_call(M, G, Call) :-
    control(G, Parts),
    !,
    member(P, Parts),
    goal_call(M, P, Call).
goal_call(M, G, Call) :-
    (   Call = G
    ;   callable(G),
        predicate_property(M:G, meta_predicate(Spec)),
        arg(I, Spec, S),
        meta_goal(S, G, I, Sub),
        goal_call(M, Sub, Call)
    ).

control((A, B), [A, B]).
control((A ; B), [A, B]).
control((A -> B), [A, B]).
control((A *-> B), [A, B]).
control(\+ A, [A]).

%   meta_goal(+Spec, +Goal, +I, -Sub): the I-th argument of Goal, declared
%   Spec, is a goal that is called as Sub.

meta_goal(N, G, I, Sub) :-
    integer(N),
    arg(I, G, A),
    extended(A, N, Sub).
meta_goal(^, G, I, Sub) :-
    arg(I, G, A),
    bare_goal(A, Sub).

extended(G, 0, G) :- !.
extended(G, _, G) :- \+ callable(G), !.      % a variable or a mistake: nothing to add
extended(G, N, G1) :-
    length(Extra, N),
    G =.. L0,
    append(L0, Extra, L1),
    G1 =.. L1.

bare_goal(G, G) :- var(G), !.
bare_goal(_^G0, G) :- !, bare_goal(G0, G).
bare_goal(G, G).

%!  list_goal(+Goals, -Goal) is det.
%
%   Goal is the conjunction of the list Goals, `true` for the empty list.

list_goal([], true) :- !.
list_goal(Goals, Goal) :-
    comma_list(Goal, Goals).

                 /*******************************
                 *            THREADS           *
                 *******************************/

%!  release_stacks is det.
%
%   Give the memory of this thread's stacks back to the system when they
%   have grown large: a janus query that read a large problem or state
%   leaves them at the size it needed, for the whole run.

release_stacks :-
    statistics(stack, Bytes),
    (   Bytes > 64 * 2**20
    ->  garbage_collect,
        trim_stacks
    ;   true
    ).

%!  with_lean_stacks(:Goal) is semidet.
%
%   Run Goal once with this thread's global and trail stacks grown by a
%   factor 2 instead of 3 after a garbage collection: a long deterministic
%   search or simulation needs about twice what it keeps alive, not three
%   times, for a little more time collecting.

:- meta_predicate with_lean_stacks(0).

with_lean_stacks(Goal) :-
    prolog_stack_property(global, factor(G)),
    prolog_stack_property(trail, factor(T)),
    setup_call_cleanup(( set_prolog_stack(global, factor(2)), set_prolog_stack(trail, factor(2)) ),
                       once(Goal),
                       ( set_prolog_stack(global, factor(G)), set_prolog_stack(trail, factor(T)) )).

%!  in_worker(:Goal) is semidet.
%!  in_worker(:Goal, +StackLimit) is semidet.
%
%   Run Goal once in midca's worker thread and take its bindings back; an
%   error of Goal is thrown again here.  Deep searches grow Prolog's stacks
%   many times; in janus's embedded main thread each growth is several
%   times slower than in a thread (measured: 3.1 s against 0.5 s of stack
%   shifts for a 10,000-block plan).  StackLimit, in bytes, bounds the
%   worker's stacks together while Goal runs (default: the process's
%   stack_limit flag, 1 GB unless changed); beyond it Goal raises a
%   resource error.
%
%   The worker is started on first use and kept: its tables (a thread's
%   own) and its stacks are then built once, where a thread a call cost
%   1.3 ms for a plan of 0.09 ms.  Its stacks are trimmed after each goal,
%   so a deep search does not keep its memory.  A call from inside the
%   worker runs Goal there and then.

:- meta_predicate in_worker(0), in_worker(0, +).

in_worker(Goal) :-
    current_prolog_flag(stack_limit, Limit),
    in_worker(Goal, Limit).

in_worker(Goal, Limit) :-
    must_be(positive_integer, Limit),
    (   thread_self(midca_worker)
    ->  call(Goal)
    ;   with_mutex(midca_worker, worker_call(Goal, Limit))
    ).

worker_call(Goal, Limit) :-
    worker_running,
    thread_self(Me),
    flag(midca_worker_call, Ref, Ref + 1),  % an answer left by an interrupted call is not this one's
    thread_send_message(midca_worker, run(Me, Ref, Goal, Limit)),
    thread_get_message(Me, midca_worker(Ref, Outcome)),
    (   Outcome = true(Goal) -> true
    ;   Outcome = error(E) -> throw(E)
    ;   fail
    ).

worker_running :-
    (   catch(thread_property(midca_worker, status(running)), _, fail)
    ->  true
    ;   catch(thread_join(midca_worker, _), _, true),      % one that died: gone
        thread_create(worker_loop, _, [alias(midca_worker)])
    ).

worker_loop :-
    thread_get_message(run(Parent, Ref, Goal, Limit)),
    set_prolog_flag(stack_limit, Limit),
    (   catch(Goal, E, true)
    ->  ( var(E) -> Outcome = true(Goal) ; Outcome = error(E) )
    ;   Outcome = false
    ),
    thread_send_message(Parent, midca_worker(Ref, Outcome)),
    statistics(stack, Used),
    (   Used > 67108864                     % a deep search: give its memory back
    ->  garbage_collect, trim_stacks
    ;   true
    ),
    worker_loop.

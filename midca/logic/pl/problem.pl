:- module(midca_problem,
          [ kb_read_problem/2,                  % +File, -Problem
            kb_generate/4                       % +Module, +Size, +Seed, -Result
          ]).
:- use_module(library(apply), [maplist/2, maplist/3, foldl/4]).
:- use_module(library(yall)).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [append/3, member/2]).
:- use_module(midca_pl(source), [collect_findings/2, note/5, note_read_error/2, read_error_ends/4, included_file/4,
                                         with_include_roots/2]).
:- use_module(midca_pl(util), [term_text/2, terms_texts/2, release_stacks/0]).

/** <module> Problem files: reading them, and writing the ones a generator draws

A problem file holds facts, not a program: init(Atoms), goal(Literals),
tasks(Tasks) and, in a history file, discrepancy(Cycle, Expected, Observed).  It
is read term by term without loading anything, so a problem never adds
clauses to a domain; what is wrong in it is a finding, as for a domain's
files (see source.pl).

```prolog
init([block(a), block(b), ontable(a), ontable(b), clear(a), clear(b), handempty]).
goal([on(a, b)]).
```
*/

                 /*******************************
                 *           READING            *
                 *******************************/

%!  kb_read_problem(+File, -Problem) is det.
%
%   Read a problem file: a dict with keys init, goal and tasks (lists of
%   texts; a missing one is []), history (the discrepancy(Cycle, Expected,
%   Observed) facts in file order, as dicts with keys cycle, expected and
%   observed; discrepancy(Expected, Observed) has no cycle: none), has_init
%   and findings (as for kb_load/4).

kb_read_problem(File, _{init:Init, goal:Goal, tasks:Tasks, history:History,
                         has_init:HasInit, findings:Findings}) :-
    (   getenv('MIDCA_TRUST', '1')                     % midca --trust
    ->  Roots = any
    ;   file_directory_name(File, Dir), Roots = [Dir]
    ),
    collect_findings(with_include_roots(Roots, read_problem_file(File, Terms)), Findings),
    problem_part(init, Terms, Init),
    problem_part(goal, Terms, Goal),
    problem_part(tasks, Terms, Tasks),
    findall(_{cycle:C, expected:E, observed:O}, member(discrepancy-[C, E, O], Terms), History),
    ( memberchk(init-_, Terms) -> HasInit = true ; HasInit = false ),
    release_stacks.

read_problem_file(File, Terms) :-
    (   exists_file(File)
    ->  catch(setup_call_cleanup(open(File, read, S), read_problem(S, File, [File], Terms), close(S)),
              error(resource_error(_), _),
              too_big(File, Terms))
    ;   note(error, File, 0, "no such file", []),
        Terms = []
    ).

%   read_problem(+Stream, +File, -Terms): Key-Texts for each fact, in order.

%   too_big(+File, -Terms): File could not be read within the stacks.
too_big(File, []) :-
    size_file(File, Bytes),
    MB is Bytes / 1_000_000,
    current_prolog_flag(stack_limit, Limit),
    LimitMB is Limit // 1_000_000,
    note(error, File, 0, "too big to read (~1f MB) within SWI-Prolog's stack limit (~D MB)", [MB, LimitMB]).

read_problem(S, File, Seen, Terms) :-
    findall(Key-Texts, problem_term(S, File, Seen, Key, Texts), Terms).

problem_term(S, File, Seen, Key, Texts) :-
    repeat,
      catch(read_term(S, T, [term_position(P), syntax_errors(error)]),
            E, read_error_ends(File, S, E, T)),
      (   T == end_of_file
      ->  !, fail
      ;   T == '$skip'
      ->  fail
      ;   T = (:- include(Spec))
      ->  stream_position_data(line_count, P, Line),
          problem_include(Spec, File, Line, Seen, Key, Texts)
      ;   stream_position_data(line_count, P, Line),
          problem_fact(T, File, Line, Key, Texts)
      ).

%   problem_include(+Spec, +File, +Line, +Seen, -Key, -Texts): the facts of an
%   included problem file, on backtracking.

problem_include(Spec, File, Line, Seen, Key, Texts) :-
    included_file(Spec, File, Line, Inc),
    (   memberchk(Inc, Seen)
    ->  note(error, File, Line, "include: ~w includes itself (through ~w)", [Inc, File]),
        fail
    ;   true
    ),
    setup_call_cleanup(open(Inc, read, S), read_problem(S, Inc, [Inc|Seen], Terms), close(S)),
    member(Key-Texts, Terms).

%   open_tasks(+Tasks): tasks whose variables (an HDDL network's parameters,
%   for the planner to bind) appear in one task each, as each is read alone.

open_tasks(Tasks) :-
    maplist(callable, Tasks),
    foldl([T, Seen0, Seen]>>( term_variables(T, Vs),
                              \+ ( member(V, Vs), member(W, Seen0), V == W ),
                              append(Vs, Seen0, Seen) ), Tasks, [], _).

problem_fact(T, File, Line, Key, Texts) :-
    (   T =.. [Key, List], memberchk(Key, [init, goal, tasks])
    ->  (   is_list(List), ( ground(List) ; Key == tasks, open_tasks(List) )
        ->  terms_texts(List, Texts)
        ;   Key == tasks
        ->  note(error, File, Line, "tasks/1 must hold a list of tasks, each variable in one task only", []), fail
        ;   note(error, File, Line, "~w/1 must hold a list of ground atoms", [Key]), fail
        )
    ;   discrepancy_fact(T, Cycle, Expected, Observed)
    ->  (   is_list(Expected), is_list(Observed), ground(Expected-Observed),
            ( Cycle == none ; integer(Cycle) )
        ->  Key = discrepancy,
            maplist(term_text, Expected, E), maplist(term_text, Observed, O),
            Texts = [Cycle, E, O]
        ;   note(error, File, Line, "discrepancy/3 holds a cycle (an integer) and two lists of ground literals: expected, observed", []),
            fail
        )
    ;   T = (:- _)
    ->  fail
    ;   note(warning, File, Line,
             "ignored: a problem file holds init/1, goal/1, tasks/1 and discrepancy/3", []),
        fail
    ).

discrepancy_fact(discrepancy(Cycle, Expected, Observed), Cycle, Expected, Observed).
discrepancy_fact(discrepancy(Expected, Observed), none, Expected, Observed).

problem_part(Key, Terms, Texts) :-
    (   memberchk(Key-Texts, Terms) -> true ; Texts = [] ).

                 /*******************************
                 *           WRITING            *
                 *******************************/

%!  kb_generate(+Module, +Size, +Seed, -Result) is det.
%
%   Result is a dict whose key text is a problem file drawn by the domain's
%   generate(+Size, -Init, -Goal), with the random generator seeded by
%   Seed.
%
%   @error existence_error(procedure, generate/3) if the domain has no
%   generator, determinism_error(generate(Size,Init,Goal), det, fail, goal)
%   if it fails, and whatever error it raises.

kb_generate(M, Size, Seed, _{text:Text}) :-
    must_be(positive_integer, Size),
    must_be(integer, Seed),
    (   current_predicate(M:generate/3)
    ->  true
    ;   throw(error(existence_error(procedure, generate/3),
                    context(_, 'define generate(+Size, -Init, -Goal)')))
    ),
    set_random(seed(Seed)),
    (   once(M:generate(Size, Init, Goal))
    ->  true
    ;   Call = generate(Size, '$VAR'('Init'), '$VAR'('Goal')),     % printed as written
        throw(error(determinism_error(Call, det, fail, goal), _))
    ),
    with_output_to(string(Text),
                   ( format("% A random problem of size ~w, seed ~w (written by midca gen).~n",
                            [Size, Seed]),
                     write_fact(init(Init)),
                     write_fact(goal(Goal)) )).

%   write_fact(+Fact): Fact, a term of one list, and a full stop on current
%   output: on one line when it fits in 78 columns, else one element a
%   line.  Written here, not by print_term/2, which took seconds a problem
%   of 100,000 blocks (and portray_clause/1 never wraps a fact).

write_fact(Fact) :-
    Fact =.. [Name, Items],
    (   length(Items, N), N =< 40,
        format(string(Line), "~q.", [Fact]),
        string_length(Line, Width), Width =< 78
    ->  format("~s~n", [Line])
    ;   format("~q([ ", [Name]),
        write_items(Items),
        format("~n     ]).~n")
    ).

write_items([]).
write_items([X|Xs]) :-
    writeq(X),
    (   Xs == [] -> true ; format(",~n       "), write_items(Xs) ).

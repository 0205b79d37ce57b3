:- module(midca_load,
          [ kb_load/4,                          % +Name, +Files, -Module, -Findings
            kb_load/5,                          % +Name, +Files, +Options, -Module, -Findings
            kb_unload/1,                        % +Module
            kb_idle/2                           % +Module, -Files
          ]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2]).
:- use_module(library(aggregate), [aggregate_all/3]).
:- use_module(library(option), [option/2]).
:- use_module(midca_pl(compile), [compile_operators/1, compile_methods/1]).
:- use_module(midca_pl(lint), [lint/1]).
:- use_module(midca_pl(source),
              [ collect_findings/2, note/5, source/5, note_read_error/2, read_error_ends/4, add_source/5,
                forget_sources/1, included_file/4, with_include_roots/2, trust/1, trusted/1
              ]).
:- use_module(midca_pl(state), [declare_state/1, clear_state/1, forget_state/1, fluent/2]).
:- use_module(midca_pl(gamma), [forget_actions/1]).
:- use_module(midca_pl(util), [message_text/2]).

/** <module> Loading a domain's files into a module of its own

A domain is a folder of Prolog files written in the vocabulary of
`kb/README.md` (types, predicates, operators, methods, axioms).  Each load
reads the files term by term into a fresh module, so two domains live side
by side and a reload never mixes old and new clauses.  Then its state is
declared, its operators and methods compiled and the whole linted.  What
is wrong in a user's file is returned as a finding (see source.pl), never
printed and never thrown.

```
?- kb_load(blocksworld, ['/.../domain.pl', '/.../methods.pl'], M, Findings).
M = midca_domain_blocksworld_1,
Findings = [].
```
*/

:- dynamic generation/1.

%!  kb_load(+Name, +Files, -Module, -Findings) is det.
%
%   Load Files (absolute paths of `.pl` files) into a fresh module named
%   after Name.  Findings lists every problem as a dict with keys severity
%   (error or warning), file, line and message.

kb_load(Name, Files, M, Findings) :-
    kb_load(Name, Files, [], M, Findings).

%!  kb_load(+Name, +Files, +Options, -Module, -Findings) is det.
%
%   As kb_load/4.  With the option trust(true) the user trusts the
%   domain's author: its directives are run as they are and its rules may
%   call anything.  Otherwise a domain is someone else's code, as a PDDL
%   file is: loading it runs only the directives that declare
%   (dynamic/1, discontiguous/1, use_module/1,2 of SWI-Prolog's library),
%   and the linter refuses rules that call outside midca (lint.pl).

kb_load(Name, Files, Options, M, Findings) :-
    must_be(list, Files),
    must_be(list, Options),
    fresh_module(Name, M),
    ( option(trust(true), Options) -> trust(M) ; true ),
    collect_findings(load_domain(M, Files), Findings).

load_domain(M, Files) :-
    (   trusted(M)
    ->  Roots = any
    ;   findall(D, ( member(F, Files), file_directory_name(F, D) ), Ds),
        sort(Ds, Roots)
    ),
    with_include_roots(Roots, forall(member(F, Files), load_file(M, F, []))),
    declare_state(M),
    compile_operators(M),
    compile_methods(M),
    lint(M),
    as_loaded(M, Loaded),
    findall(F, source(M, _, F, _, _), Read),
    sort(Read, Sorted),
    assertz(loaded_(M, Loaded, Sorted)).

%   loaded_(Module, AsLoaded, Files): what Module was when loaded
%   (as_loaded/2) and the files its clauses came from, for kb_idle/2.
:- dynamic loaded_/3.

%   as_loaded(+M, -AsLoaded): as_loaded(Count, Generations), Count the
%   number of M's own predicates (wrap_predicate/4's aside) and
%   Generations PI-G for each dynamic one but the state's, goal/1 and
%   param/2, G the database generation that last changed it; none when the
%   state or goal/1 has clauses (facts of the state in a domain's files).

as_loaded(M, AsLoaded) :-
    findall(N/A, own_predicate(M, N, A), PIs),
    length(PIs, Count),
    (   member(N/A, [goal/1|PIs]), ( N/A == goal/1 ; fluent(M, N/A) ),
        functor(H, N, A), clause(M:H, _)
    ->  AsLoaded = none
    ;   findall(N/A-G,
                ( member(N/A, PIs),
                  N/A \== param/2, N/A \== goal/1, \+ fluent(M, N/A),
                  functor(H, N, A),
                  predicate_property(M:H, dynamic),
                  predicate_property(M:H, last_modified_generation(G)) ),
                Gens),
        AsLoaded = as_loaded(Count, Gens)
    ).

own_predicate(M, N, A) :-
    current_predicate(M:N/A),
    \+ sub_atom(N, 0, _, _, '$wrap$'),        % wrap_predicate/4's (agent.pl wraps param/2)
    functor(H, N, A),
    \+ predicate_property(M:H, imported_from(_)).

still_as_loaded(M, as_loaded(Count, Gens)) :-
    aggregate_all(count, own_predicate(M, _, _), Count),
    forall(member(N/A-G, Gens),
           ( functor(H, N, A), predicate_property(M:H, last_modified_generation(G)) )).

fresh_module(Name, M) :-
    with_mutex(midca_load, next_generation(G)),
    format(atom(M), 'midca_domain_~w_~w', [Name, G]),
    set_module(M:class(temporary)),   % so that kb_unload/1 may delete it
    M:op(0, fx, table),          % `table` is a place in many domains, not tabling
    M:use_module(library(lists)),
    M:use_module(library(apply)),
    M:dynamic([goal/1, param/2, '$op'/3, '$event'/3, '$method'/3, '$method_key'/3]).

next_generation(G) :-
    ( retract(generation(G0)) -> true ; G0 = 0 ),
    G is G0 + 1,
    assertz(generation(G)).

%!  kb_unload(+Module) is det.
%
%   Forget a loaded domain: its module and its source records.

kb_unload(M) :-
    forall(unloading(M), true),
    retractall(loaded_(M, _, _)),
    forget_sources(M),
    forget_state(M),
    forget_actions(M),
    % SWI-Prolog has no public predicate that deletes a module: its own
    % library(modules) removes temporary modules (the class fresh_module/2
    % gives a domain's) with this one.
    '$destroy_module'(M).

%!  unloading(+Module) is nondet.
%
%   Multifile hook: each clause forgets what a part of midca remembers of
%   Module (which its code fixes), as Module is unloaded.

:- multifile unloading/1.
:- dynamic unloading/1.

%!  kb_idle(+Module, -Files) is semidet.
%
%   Empty a loaded domain for its next load, which midca/logic/domain.py
%   serves with it when its files are the same: no state and no goal (its
%   parameters get their defaults when it is taken, as after a load:
%   agent_init_parameters/1).  Fails, leaving Module to kb_unload/1, when it
%   cannot be as freshly loaded: it is trusted (its code may have done
%   anything), its files gave facts of the state or goal/1, or it has
%   predicates it was not loaded with or a dynamic one other than the
%   state's, goal/1 and param/2 changed since (a rule that asserts).
%   Files are the files its clauses were read from, included ones too,
%   sorted: the caller's to compare.

kb_idle(M, Files) :-
    \+ trusted(M),
    loaded_(M, AsLoaded, Files),
    AsLoaded \== none,
    clear_state(M),
    retractall(M:goal(_)),
    forget_actions(M),
    still_as_loaded(M, AsLoaded).

%   load_file(+Module, +File, +Seen): read File term by term.  Syntax errors
%   are noted and reading goes on after the bad term; `:- include(F)` reads F
%   in place.  Seen are the files being read, so that an include cycle ends.

load_file(M, File, Seen) :-
    (   memberchk(File, Seen)
    ->  true
    ;   exists_file(File)
    ->  setup_call_cleanup(open(File, read, S),
                           read_terms(S, M, File, [File|Seen]),
                           close(S))
    ;   note(error, File, 0, "no such file", [])
    ).

read_terms(S, M, File, Seen) :-
    repeat,
      catch(read_term(S, T, [term_position(P), variable_names(Vs),
                             module(M), syntax_errors(error)]),
            E, read_error_ends(File, S, E, T)),
      (   T == end_of_file
      ->  !
      ;   T == '$skip'
      ->  fail
      ;   stream_position_data(line_count, P, Line),
          add_term(T, M, File, Line, Vs, Seen),
          fail
      ).

add_term((:- include(Spec)), M, File, Line, _, Seen) :-
    !,
    (   included_file(Spec, File, Line, Inc)
    ->  load_file(M, Inc, Seen)
    ;   true
    ).
add_term((:- module(_, _)), _, File, Line, _, _) :-
    !,
    note(warning, File, Line,
         "module/2 ignored: each domain is loaded into a module of its own", []).
add_term((:- Directive), M, File, Line, _, _) :-
    \+ trusted(M),
    \+ declaring(Directive),
    !,
    note(error, File, Line, "directive ~q is not run: an untrusted domain runs no code when it is loaded (only dynamic/1, discontiguous/1 and use_module of library(...)); run `midca --trust ...` if you trust its author", [Directive]).
add_term((:- Directive), M, File, Line, _, _) :-
    !,
    (   catch(M:Directive, E, true)
    ->  (   var(E)
        ->  true
        ;   message_text(E, Text),
            note(error, File, Line, "directive failed: ~w", [Text])
        )
    ;   note(error, File, Line, "directive failed: ~q", [Directive])
    ).
add_term(T, M, File, Line, Vs, _) :-
    catch(expand_term(T, Expanded), _, Expanded = T),
    ( is_list(Expanded) -> Clauses = Expanded ; Clauses = [Expanded] ),
    forall(member(C, Clauses), add_clause(C, M, File, Line, Vs)).

%   declaring(+Directive): a directive that only declares, within the domain.
declaring(dynamic(Spec)) :- unqualified(Spec).
declaring(discontiguous(Spec)) :- unqualified(Spec).
declaring(use_module(library(L))) :- atom(L).
declaring(use_module(library(L), Imports)) :- atom(L), is_list(Imports).

unqualified(Spec) :-
    \+ sub_term(_:_, Spec).

add_clause(C, M, File, Line, _) :-
    \+ trusted(M),
    ( C = (Q:_ :- _) ; C = Q:_ ),
    !,
    note(error, File, Line, "a clause for module ~q: a domain defines predicates of its own only", [Q]).
add_clause(C, M, File, Line, Vs) :-
    (   catch(assertz(M:C), E, (message_text(E, Text), note(error, File, Line, "~w", [Text]), fail))
    ->  add_source(M, C, File, Line, Vs)
    ;   true
    ).

:- module(midca_load,
          [ kb_load/4,                          % +Name, +Files, -Module, -Findings
            kb_unload/1                         % +Module
          ]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2]).
:- use_module(midca_pl(compile), [compile_operators/1, compile_methods/1]).
:- use_module(midca_pl(lint), [lint/1]).
:- use_module(midca_pl(source),
              [ collect_findings/2, note/5, note_read_error/2, add_source/5,
                forget_sources/1, included_file/4
              ]).
:- use_module(midca_pl(state), [declare_state/1]).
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
    must_be(list, Files),
    fresh_module(Name, M),
    collect_findings(load_domain(M, Files), Findings).

load_domain(M, Files) :-
    forall(member(F, Files), load_file(M, F, [])),
    declare_state(M),
    compile_operators(M),
    compile_methods(M),
    lint(M).

fresh_module(Name, M) :-
    with_mutex(midca_load, next_generation(G)),
    format(atom(M), 'midca_domain_~w_~w', [Name, G]),
    set_module(M:class(temporary)),   % so that kb_unload/1 may delete it
    M:op(0, fx, table),          % `table` is a place in many domains, not tabling
    M:use_module(library(lists)),
    M:use_module(library(apply)),
    M:dynamic([goal/1, param/2, '$op'/3, '$event'/3, '$method'/3]).

next_generation(G) :-
    ( retract(generation(G0)) -> true ; G0 = 0 ),
    G is G0 + 1,
    assertz(generation(G)).

%!  kb_unload(+Module) is det.
%
%   Forget a loaded domain: its module and its source records.

kb_unload(M) :-
    forget_sources(M),
    % SWI-Prolog has no public predicate that deletes a module: its own
    % library(modules) removes temporary modules (the class fresh_module/2
    % gives a domain's) with this one.
    '$destroy_module'(M).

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
            E, (note_read_error(File, E), T = '$skip')),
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

add_clause(C, M, File, Line, Vs) :-
    (   catch(assertz(M:C), E, (message_text(E, Text), note(error, File, Line, "~w", [Text]), fail))
    ->  add_source(M, C, File, Line, Vs)
    ;   true
    ).

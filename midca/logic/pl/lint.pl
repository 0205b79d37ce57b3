:- module(midca_lint,
          [ lint/1                              % +Module
          ]).
:- use_module(library(lists), [member/2]).
:- use_module(midca_pl(compile), [action_clause/6, method_clause/5, owner/3]).
:- use_module(library(sandbox), [safe_goal/1]).
:- use_module(midca_pl(source), [note/5, source/5, trusted/1]).
:- use_module(midca_pl(state), [fluent/2, known_predicates/2]).
:- use_module(midca_pl(util), [goal_call/3]).

/** <module> The linter: mistakes in a loaded domain that Prolog itself accepts

A domain's files can be valid Prolog and still not work: a precondition
calls a predicate nothing defines, an effect names an undeclared predicate,
a method names a task that no operator or method defines.  lint/1 notes
each as an error finding at the line of the clause, after the domain is
loaded and compiled (so that every definition is known).
*/

%!  lint(+Module) is det.
%
%   Note calls to undefined predicates (in axioms and in preconditions),
%   effects on undeclared predicates, and subtasks that no operator or
%   method defines, for every clause loaded into Module.

lint(M) :-
    forall(source(M, C, File, Line, Vs), ignore(lint_clause(M, C, File, Line, Vs))),
    (   trusted(M) -> true ; sandbox(M) ).

lint_clause(M, C, File, Line, Vs) :-
    action_clause(C, Kind, H, Pre, Del, Add),
    !,
    owner(Kind, H, Owner),
    (   is_list(Pre) -> forall(member(L, Pre), check_goal(M, L, File, Line, Owner)) ; true ),
    forall(( is_list(Del), member(E, Del) ; is_list(Add), member(E, Add) ),
           check_effect(M, E, Vs, File, Line, Owner)).
lint_clause(M, C, File, Line, _) :-
    method_clause(C, T, _, Pre, Subs),
    !,
    owner('method for', T, Owner),
    (   is_list(Pre) -> forall(member(L, Pre), check_goal(M, L, File, Line, Owner)) ; true ),
    (   is_list(Subs) -> forall(member(S, Subs), check_subtask(M, S, File, Line, Owner)) ; true ).
lint_clause(M, (H :- Body), File, Line, _) :-
    !,
    owner(rule, H, Owner),
    check_goal(M, Body, File, Line, Owner).
lint_clause(_, _, _, _, _).

                 /*******************************
                 *            SANDBOX           *
                 *******************************/

%   sandbox(+M): in an untrusted domain, note every goal (of a rule, or a
%   precondition of an operator, event or method) that library(sandbox)
%   finds reaching outside midca (files, processes, the system, other
%   modules' predicates), anywhere it leads.  Files found safe are
%   remembered by name, size and time, so that loading the same domain
%   again (each run of an experiment does) does not analyse it again.

:- dynamic safe_files/1.

sandbox(M) :-
    setof(F, L^C^Vs^source(M, C, F, L, Vs), Fs),
    findall(F-T-S, ( member(F, Fs), time_file(F, T), size_file(F, S) ), Files),
    (   safe_files(Files)
    ->  true
    ;   findall(unsafe(File, Line, Owner, PI),
                ( source(M, C, File, Line, _), clause_goal(C, Owner, Goal),
                  unsafe(M, Goal, PI) ),
                Unsafe),
        forall(member(unsafe(File, Line, Owner, N/A), Unsafe),
               note(error, File, Line, "~w calls ~w/~w, which an untrusted domain may not: it reaches outside midca; run `midca --trust ...` if you trust the domain's author", [Owner, N, A])),
        ( Unsafe == [] -> assertz(safe_files(Files)) ; true )
    ).
sandbox(_).                       % a domain of no clauses

%   clause_goal(+Clause, -Owner, -Goal): the goals a loaded clause runs.
clause_goal(C, Owner, Goal) :-
    action_clause(C, Kind, H, Pre, _, _),
    !,
    is_list(Pre), owner(Kind, H, Owner), member(Goal, Pre).
clause_goal(C, Owner, Goal) :-
    method_clause(C, T, _, Pre, _),
    !,
    is_list(Pre), owner('method for', T, Owner), member(Goal, Pre).
clause_goal((H :- Goal), Owner, Goal) :-
    owner(rule, H, Owner).

unsafe(M, Goal, N/A) :-
    catch(safe_goal(M:Goal), E, true),
    nonvar(E),
    E = error(permission_error(call, sandboxed, Called), _),
    strip_module(Called, _, G),
    ( callable(G) -> functor(G, N, A) ; N = G, A = 0 ).

check_effect(M, E, Vs, File, Line, Owner) :-
    (   callable(E), functor(E, N, A), \+ fluent(M, N/A)
    ->  known_predicates(M, Known),
        with_output_to(string(ET), write_term(E, [variable_names(Vs), quoted(true)])),
        note(error, File, Line, "~w: effect ~w is not a declared predicate (declared: ~w)",
             [Owner, ET, Known])
    ;   true
    ).

check_subtask(M, S, File, Line, Owner) :-
    (   callable(S), \+ task_defined(M, S)
    ->  functor(S, N, A),
        note(error, File, Line, "~w: unknown task ~w/~w (no operator or method defines it)",
             [Owner, N, A])
    ;   true
    ).

task_defined(M, S) :-
    functor(S, N, A),
    functor(G, N, A),
    (   clause(M:'$op'(G, _, _), _)
    ;   clause(M:'$method'(G, _, _), _)
    ),
    !.

%   check_goal(+M, +Goal, +File, +Line, +Owner): note every call of Goal
%   that nothing defines, and every part of it that is not a goal.

check_goal(M, Goal, File, Line, Owner) :-
    forall(goal_call(M, Goal, Call), check_call(M, Call, File, Line, Owner)).

check_call(M, G, File, Line, Owner) :-
    (   \+ callable(G)
    ->  note(error, File, Line, "~w: ~q is not a goal", [Owner, G])
    ;   defined(M, G)
    ->  true
    ;   functor(G, N, A),
        note(error, File, Line, "~w: call to undefined predicate ~w/~w", [Owner, N, A])
    ).

defined(M, G) :-
    functor(G, N, A),
    (   fluent(M, N/A)
    ;   current_predicate(M:N/A)
    ;   predicate_property(M:G, visible)     % built in, imported or autoloadable
    ),
    !.

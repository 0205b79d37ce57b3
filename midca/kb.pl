:- module(midca_kb,
          [ kb_load/4,            % +Name, +Files, -Module, -Findings
            kb_unload/1,          % +Module
            kb_read_problem/2,    % +File, -Problem
            kb_set_state/3,       % +Module, +Atoms, -Errors
            kb_check_atoms/3,     % +Module, +Literals, -Errors
            kb_state/2,           % +Module, -Atoms
            kb_set_goal/3,        % +Module, +Goal, -Errors
            kb_apply/4,           % +Module, +State, +Actions, -Result
            kb_apply_event/4,     % +Module, +State, +Event, -Result
            kb_ask/5,             % +Module, +State, +Query, +Max, -Answers
            kb_goal_holds/3,      % +Module, +Goal, -Unmet
            kb_unmet/4,           % +Module, +State, +Goal, -Unmet
            kb_validate/5,        % +Module, +State, +Actions, +Goal, -Result
            kb_describe/2,        % +Module, -Summary
            kb_generate/4,        % +Module, +Size, +Seed, -Result
            kb_towers/3,          % +Module, +State, -Towers
            change/3,             % +Module, +Deletes, +Adds
            fluent/2,             % ?Module, ?Name/Arity
            term_text/2,          % ?Term, ?Text
            in_worker/1,          % :Goal
            message_text/2        % +Error, -Text
          ]).
:- use_module(library(apply)).
:- use_module(library(lists)).
:- use_module(library(terms)).
:- use_module(library(yall)).

/** <module> Knowledge bases: load a domain's logic files, hold a state, apply actions

A domain is a folder of Prolog files written in the vocabulary of
`kb/README.md` (types, predicates, operators, methods, axioms).  Each load
reads the files term by term into a module of its own, so two domains live
side by side and a reload never mixes old and new clauses.  What is wrong in
a user's file is returned as a finding (a dict: severity, file, line,
message), never printed and never thrown.

The state of the world is held as dynamic facts of the domain's declared
predicates inside its module: preconditions are then plain Prolog goals and
axioms are plain Prolog clauses over the state.  Atoms cross to Python as
text (`term_text/2`).

Operators are compiled at load time into `'$op'(Head, Del, Add) :- Pre`
and methods into `'$method'(Task, Name, Subtasks)`, whose branches are tried
in order with a soft cut (the first branch whose precondition holds is
taken; its bindings are backtracked over), as in SHOP2.
*/

:- dynamic
    src/5,                   % Module, Term, File, Line, VarNames
    kb_root/1,               % the folder of midca's own kb/ (set by midca.prolog)
    finding_/4,              % Severity, File, Line, Message
    generation/1.

%!  kb_load(+Name, +Files, -Module, -Findings) is det.
%
%   Load Files (absolute paths of `.pl` files) into a fresh module named
%   after Name.  Findings lists every problem as a dict with keys severity
%   (error or warning), file, line and message.

kb_load(Name, Files, M, Findings) :-
    fresh_module(Name, M),
    retractall(finding_(_, _, _, _)),
    forall(member(F, Files), load_file(M, F, [])),
    declare_state(M),
    compile_operators(M),
    compile_methods(M),
    lint(M),
    collect_findings(Findings).

%   collect_findings(-Findings): the noted findings as dicts, for Python.

collect_findings(Findings) :-
    findall(_{severity:S, file:F, line:L, message:Msg},
            retract(finding_(S, F, L, Msg)), Findings).

fresh_module(Name, M) :-
    ( retract(generation(G0)) -> true ; G0 = 0 ),
    G is G0 + 1,
    assertz(generation(G)),
    format(atom(M), 'midca_domain_~w_~w', [Name, G]),
    set_module(M:class(user)),
    M:op(0, fx, table),          % `table` is a place in many domains, not tabling
    M:use_module(library(lists)),
    M:use_module(library(apply)),
    M:dynamic([goal/1, '$op'/3, '$event'/3, '$method'/3]).

%!  kb_unload(+Module) is det.
%
%   Forget a loaded domain and its source records.

kb_unload(M) :-
    retractall(src(M, _, _, _, _)),
    % SWI-Prolog has no public predicate to delete a module; its temporary
    % modules (in_temporary_module/3) are removed with this one.
    catch('$destroy_module'(M), _, true).

note(Severity, File, Line, Format, Args) :-
    format(string(Msg), Format, Args),
    assertz(finding_(Severity, File, Line, Msg)).

%   load_file(+Module, +File, +Seen): read File term by term.  Syntax errors
%   are noted and reading goes on after the bad term; `:- include(F)` reads F
%   (relative to the including file) in place.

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
            E, (syntax_note(File, E), T = '$skip')),
      (   T == end_of_file
      ->  !
      ;   T == '$skip'
      ->  fail
      ;   stream_position_data(line_count, P, Line),
          add_term(T, M, File, Line, Vs, Seen),
          fail
      ).

syntax_note(File, error(syntax_error(What), Context)) :-
    !,
    ( Context = stream(_, Line, _, _) -> true
    ; Context = file(_, Line, _, _) -> true
    ; Line = 0
    ),
    ( atom(What) -> atomic_list_concat(Ws, '_', What), atomic_list_concat(Ws, ' ', Text)
    ; term_string(What, Text)
    ),
    note(error, File, Line, "syntax error: ~w", [Text]).
syntax_note(File, E) :-
    message_text(E, Text),
    note(error, File, 0, "~w", [Text]).

%!  message_text(+Error, -Text) is det.
%
%   Text is what SWI-Prolog would print for Error, on one line.

message_text(E, Text) :-
    catch(( '$messages':translate_message(E, Lines, []),
            with_output_to(string(S0), print_message_lines(current_output, '', Lines)),
            split_string(S0, "", "\n ", [S1]),
            split_string(S1, "\n", " ", Parts),
            atomic_list_concat(Parts, ' ', A),
            atom_string(A, Text) ),
          _, fail),
    !.
message_text(E, Text) :-
    term_string(E, Text).

add_term((:- include(Rel)), M, File, Line, _, Seen) :-
    !,
    file_directory_name(File, Dir),
    (   include_base(Rel, Dir, Base, Rel0)
    ->  ( file_name_extension(_, '', Rel0) -> file_name_extension(Rel0, pl, Rel1) ; Rel1 = Rel0 ),
        absolute_file_name(Rel1, Inc, [relative_to(Base)]),
        (   exists_file(Inc)
        ->  load_file(M, Inc, Seen)
        ;   note(error, File, Line, "include: no such file ~w", [Inc])
        )
    ;   note(error, File, Line, "include/1 takes a file name relative to the including file, or kb(Path), not ~q", [Rel])
    ).

add_term((:- module(_, _)), _, File, Line, _, _) :-
    !,
    note(warning, File, Line,
         "module/2 ignored: each domain is loaded into a module of its own", []).
add_term((:- Directive), M, File, Line, _, _) :-
    !,
    (   catch(M:Directive, E, (message_text(E, Text),
                               note(error, File, Line, "directive failed: ~w", [Text]),
                               fail))
    ->  true
    ;   note(error, File, Line, "directive failed: ~q", [Directive])
    ).
add_term(T, M, File, Line, Vs, _) :-
    catch(expand_term(T, Expanded), _, Expanded = T),
    ( is_list(Expanded) -> Clauses = Expanded ; Clauses = [Expanded] ),
    forall(member(C, Clauses), add_clause(C, M, File, Line, Vs)).

%   include_base(+Spec, +Dir, -Base, -Rel): kb(Path) is relative to midca's
%   own kb/ folder (kb_root/1, set by Python); a plain name to Dir.
include_base(kb(Rel0), _, Base, Rel) :-
    !,
    kb_root(Base),
    format(atom(Rel), '~w', [Rel0]).
include_base(Rel, Dir, Dir, Rel) :-
    ( atom(Rel) ; string(Rel) ).
add_clause(C, M, File, Line, Vs) :-
    (   catch(assertz(M:C), E, (message_text(E, Text), note(error, File, Line, "~w", [Text]), fail))
    ->  assertz(src(M, C, File, Line, Vs))
    ;   true
    ).

                 /*******************************
                 *     DECLARATIONS AND STATE   *
                 *******************************/

%!  fluent(?Module, ?PI) is nondet.
%
%   PI is Name/Arity of a predicate whose facts make up the state: one
%   declared with predicate/1, or a type declared with type/1,2.

fluent(M, N/A) :-
    current_predicate(M:predicate/1),
    M:predicate(P),
    callable(P),
    functor(P, N, A).
fluent(M, T/1) :-
    current_predicate(M:type/1),
    M:type(T),
    atom(T).
fluent(M, T/1) :-
    current_predicate(M:type/2),
    M:type(T, _),
    atom(T).

declare_state(M) :-
    forall(fluent(M, N/A), catch(M:dynamic(N/A), _, true)).

%!  kb_set_state(+Module, +Atoms, -Errors) is det.
%
%   Make Atoms (a list of texts or terms, or one text of a Prolog list of
%   atoms, which is read faster) the state of Module.  Errors lists
%   the texts that are not ground atoms of a declared predicate, each as
%   Text-Reason.  Facts are stored in the standard order of terms, whatever
%   the order of Atoms, so that what enumerates them is deterministic.

kb_set_state(M, Atoms, Errors) :-
    forall(fluent(M, N/A), ( functor(H, N, A), retractall(M:H) )),
    (   text(Atoms)                   % the whole state as one text "[a,b]": one parse
    ->  joined_terms(Atoms, M, Terms, Errors)
    ;   state_terms(Atoms, M, Terms, Errors)
    ),
    sort(Terms, Sorted),
    forall(member(T, Sorted), assertz(M:T)).

%!  kb_check_atoms(+Module, +Literals, -Errors) is det.
%
%   Errors lists, as Text-Reason, the literals (atoms, or not(Atom)) that
%   are not ground atoms of a declared predicate; the state is untouched.

kb_check_atoms(M, Literals, Errors) :-
    findall(L-Why, ( member(L, Literals), literal_problem(M, L, Why) ), Errors).

literal_problem(M, L, Why) :-
    (   \+ to_term(L, _, _)
    ->  once(to_term_error(L, Why))
    ;   to_term(L, T, _),
        ( T = not(A) -> true ; A = T ),
        atom_problem(M, A, Why)
    ).

text(T) :- atom(T), T \== [], !.
text(T) :- string(T).

joined_terms(Text, M, Terms, Errors) :-
    (   catch(term_string(List, Text), _, fail), is_list(List)
    ->  state_terms(List, M, Terms, Errors)
    ;   Terms = [], Errors = [Text-"the state cannot be read"]
    ).

state_terms([], _, [], []).
state_terms([Text|Xs], M, Ts, Es) :-
    (   \+ to_term(Text, _, _)
    ->  once(to_term_error(Text, Why)), Ts = Ts1, Es = [Text-Why|Es1]
    ;   to_term(Text, T, _),
        (   atom_problem(M, T, Why)
        ->  Ts = Ts1, Es = [Text-Why|Es1]
        ;   Ts = [T|Ts1], Es = Es1
        )
    ),
    state_terms(Xs, M, Ts1, Es1).

%   to_term(+Text, -Term, -Why): Term is the term Text denotes (Text may be
%   a term already); fails, with nothing bound, when Text cannot be read.

to_term(Text, T, _) :-
    (   string(Text) ; atom(Text) ),
    !,
    catch(term_string(T, Text), _, fail).
to_term(T, T, _).

to_term_error(Text, Why) :-
    catch(term_string(_, Text), E, true),
    nonvar(E),
    message_text(E, Why0),
    format(string(Why), "cannot be read: ~w", [Why0]).
to_term_error(_, "cannot be read").

%   atom_problem(+M, +T, -Why): T is not a ground atom of a declared predicate.

atom_problem(_, T, "not an atom") :- \+ callable(T), !.
atom_problem(_, T, "not ground") :- \+ ground(T), !.
atom_problem(M, T, Why) :-
    functor(T, N, A),
    \+ fluent(M, N/A),
    known_predicates(M, Known),
    format(string(Why), "unknown predicate ~w/~w (declared: ~w)", [N, A, Known]).

known_predicates(M, Text) :-
    findall(PI, fluent(M, PI), PIs),
    pi_list(PIs, Text).

%   pi_list(+PIs, -Text): "a/1, b/2" for a list of Name/Arity, sorted.
pi_list(PIs0, Text) :-
    sort(PIs0, PIs),
    maplist([N/A, S]>>format(string(S), "~w/~w", [N, A]), PIs, Ss),
    atomic_list_concat(Ss, ', ', Text).

%!  kb_state(+Module, -Atoms) is det.
%
%   Atoms are the texts of the facts that make up Module's state, sorted.

kb_state(M, Atoms) :-
    findall(S, ( fluent(M, N/A), functor(H, N, A), M:H, term_text(H, S) ), Atoms0),
    sort(Atoms0, Atoms).

%!  kb_set_goal(+Module, +Goal, -Errors) is det.
%
%   Make Goal (a list of atoms, `not(Atom)` allowed) the goal/1 facts of
%   Module, which methods and axioms may consult during planning.

kb_set_goal(M, Goal, Errors) :-
    retractall(M:goal(_)),
    foldl(add_goal_atom(M), Goal, Errors, []).

add_goal_atom(M, Text, Es0, Es) :-
    (   \+ to_term(Text, _, _)
    ->  once(to_term_error(Text, Why)), Es0 = [Text-Why|Es]
    ;   to_term(Text, T, _),
        ( T = not(A) -> true ; A = T ),
        (   atom_problem(M, A, Why)
        ->  Es0 = [Text-Why|Es]
        ;   assertz(M:goal(T)), Es0 = Es
        )
    ).

%!  kb_towers(+Module, +State, -Towers) is semidet.
%
%   Towers (lists of texts, bottom first) that the domain's towers/1 draws
%   State as; fails when the domain has no towers/1.

kb_towers(M, State, Towers) :-
    current_predicate(M:towers/1),
    kb_set_state(M, State, _),
    M:towers(Towers0),
    maplist(maplist(term_text), Towers0, Towers).

%!  term_text(?Term, ?Text) is det.
%
%   The canonical text of a term, as midca exchanges atoms with Python.

term_text(T, S) :-
    (   var(S)
    ->  with_output_to(string(S), write_term(T, [quoted(true), spacing(standard)]))
    ;   term_string(T, S)
    ).

%!  change(+Module, +Deletes, +Adds) is nondet.
%
%   Apply a STRIPS effect, (S - Deletes) + Adds, to Module's state.  On
%   backtracking the state is restored, which lets the planner search over
%   a state held as facts.

change(M, Del, Add) :-
    change_det(M, Del, Add, Removed, Added),
    (   true
    ;   undo(M, Removed, Added),
        fail
    ).

change_det(M, Del, Add, Removed, Added) :-
    removed(Del, M, Removed),
    added(Add, M, Added).

removed([], _, []).
removed([D|Ds], M, Rs) :-
    (   retract(M:D) -> Rs = [D|Rs1] ; Rs = Rs1 ),
    removed(Ds, M, Rs1).

added([], _, []).
added([A|As], M, Rs) :-
    (   M:A -> Rs = Rs1 ; assertz(M:A), Rs = [A|Rs1] ),
    added(As, M, Rs1).

undo(M, Removed, Added) :-
    forall(member(A, Added), retract(M:A)),
    forall(member(R, Removed), assertz(M:R)).

%!  in_worker(:Goal) is semidet.
%
%   Run Goal once in a Prolog thread of its own and take its bindings back.
%   Deep searches grow Prolog's stacks many times; in janus's embedded main
%   thread each growth is several times slower than in a thread (measured:
%   3.1 s against 0.5 s of stack shifts for a 10,000-block plan).

:- meta_predicate in_worker(0).

in_worker(Goal) :-
    thread_self(Me),
    thread_create(worker(Me, Goal), Id, []),
    thread_join(Id, _),
    thread_get_message(Me, midca_worker(Id, Outcome)),
    (   Outcome = true(Goal) -> true
    ;   Outcome = error(E) -> throw(E)
    ;   fail
    ).

worker(Parent, Goal) :-
    thread_self(Id),
    (   catch(Goal, E, true)
    ->  ( var(E) -> Outcome = true(Goal) ; Outcome = error(E) )
    ;   Outcome = false
    ),
    thread_send_message(Parent, midca_worker(Id, Outcome)).

                 /*******************************
                 *         TRANSITIONS (γ)      *
                 *******************************/

%!  kb_apply(+Module, +State, +Actions, -Result) is det.
%
%   Apply Actions one after the other to State with the domain's operators:
%   the paper's γ.  Result is a dict: ok true and the final state, or ok
%   false with the step (1-based), action and reason of the first action
%   that is unknown or not applicable, and the state before it.

kb_apply(M, State, Actions, Result) :-
    kb_set_state(M, State, Errors),
    (   Errors = [Text-Why|_]
    ->  format(string(Msg), "bad state atom ~w: ~w", [Text, Why]),
        Result = _{ok:false, step:0, action:"", reason:Msg, state:[]}
    ;   apply_steps(Actions, 1, M, Result)
    ).

apply_steps([], _, M, _{ok:true, state:Final}) :-
    kb_state(M, Final).
apply_steps([Text|As], I, M, Result) :-
    (   to_term(Text, A, _), ground(A), catch(M:'$op'(A, Del, Add), _, fail)
    ->  change_det(M, Del, Add, _, _),
        I1 is I + 1,
        apply_steps(As, I1, M, Result)
    ;   once(step_error(M, Text, Why)),
        kb_state(M, Before),
        Result = _{ok:false, step:I, action:Text, reason:Why, state:Before}
    ).

step_error(_, Text, Why) :- \+ to_term(Text, _, _), to_term_error(Text, Why).
step_error(_, Text, "the action is not ground") :- to_term(Text, A, _), \+ ground(A).
step_error(M, Text, Why) :- to_term(Text, A, _), inapplicable(M, A, Why).

inapplicable(M, A, Why) :-
    (   \+ ( callable(A), catch(M:operator(A, _, _, _), _, fail) )
    ->  findall(N/Ar, ( catch(M:operator(H, _, _, _), _, fail), functor(H, N, Ar) ), Ops),
        pi_list(Ops, Known),
        format(string(Why), "no operator ~q (operators: ~w)", [A, Known])
    ;   M:operator(A, Pre, _, _),
        first_failing(M, Pre, Lit)
    ->  term_text(Lit, LT),
        format(string(Why), "precondition ~w does not hold", [LT])
    ;   Why = "its preconditions do not hold"
    ).

first_failing(M, [L|Ls], Failing) :-
    (   catch(M:L, _, fail)
    ->  first_failing(M, Ls, Failing)
    ;   Failing = L
    ).

%!  kb_apply_event(+Module, +State, +Event, -Result) is det.
%
%   Apply an exogenous event (event/4) to State; Result as for kb_apply/4.

kb_apply_event(M, State, Text, Result) :-
    kb_set_state(M, State, _),
    (   to_term(Text, E, _), ground(E), catch(M:'$event'(E, Del, Add), _, fail)
    ->  change_det(M, Del, Add, _, _),
        kb_state(M, Final),
        Result = _{ok:true, state:Final}
    ;   kb_state(M, Before),
        Result = _{ok:false, step:1, action:Text, reason:"the event's preconditions do not hold",
                   state:Before}
    ).

%!  kb_ask(+Module, +State, +Query, +Max, -Answers) is det.
%
%   Answers are the first Max solutions of Query (a text, run in Module with
%   State as its state), each a dict of its named variables' values:
%   numbers, atoms and lists as such, other terms as text.  A query that
%   raises answers a dict with key error.

kb_ask(M, State, Query, Max, Answers) :-
    kb_set_state(M, State, _),
    catch(( term_string(G, Query, [variable_names(Vs)]),
            findall(D, ( limit(Max, M:G), answer_dict(Vs, D) ), Answers) ),
          E,
          ( message_text(E, Text), Answers = _{error:Text} )).

answer_dict(Vs, D) :-
    findall(K-V, ( member(K=V0, Vs), \+ sub_atom(K, 0, _, _, '_'), plain(V0, V) ), Pairs),
    dict_pairs(D, answer, Pairs).

plain(V, V) :- ( number(V) ; atom(V) ; string(V) ), !.
plain(L, P) :- is_list(L), !, maplist(plain, L, P).
plain(T, S) :- term_text(T, S).

%!  kb_goal_holds(+Module, +Goal, -Unmet) is det.
%
%   Unmet are the literals of Goal (texts) that do not hold in Module's state.

kb_goal_holds(M, Goal, Unmet) :-
    include(unmet(M), Goal, Unmet).

%!  kb_unmet(+Module, +State, +Goal, -Unmet) is det.
%
%   Unmet are the literals of Goal that do not hold in State.

kb_unmet(M, State, Goal, Unmet) :-
    kb_set_state(M, State, _),
    kb_goal_holds(M, Goal, Unmet).

%!  kb_validate(+Module, +State, +Actions, +Goal, -Result) is det.
%
%   Result is kb_apply/4's, with key unmet added when the actions apply:
%   the literals of Goal that do not hold at the end.

kb_validate(M, State, Actions, Goal, Result) :-
    kb_apply(M, State, Actions, R0),
    (   R0.ok == true
    ->  kb_goal_holds(M, Goal, Unmet),
        Result = R0.put(unmet, Unmet)
    ;   Result = R0
    ).

unmet(M, Text) :-
    to_term(Text, G, _),
    \+ catch(M:G, _, fail).

                 /*******************************
                 *          COMPILATION         *
                 *******************************/

compile_operators(M) :-
    forall(( src(M, C, File, Line, Vs), action_clause(C, Kind, _, _, _, _) ),
           compile_action(M, Kind, C, File, Line, Vs)),
    forall(( src(M, C, File, Line, _), vocabulary_misuse(C, Msg) ),
           note(error, File, Line, "~w", [Msg])).

vocabulary_misuse(C, Msg) :-
    clause_head(C, H),
    functor(H, N, A),
    expected_arity(N, Arities),
    \+ memberchk(A, Arities),
    atomic_list_concat(Arities, ' or ', As),
    format(string(Msg), "~w/~w: ~w takes ~w arguments", [N, A, N, As]).

expected_arity(operator, [4]).
expected_arity(event, [4]).
expected_arity(method, [3, 4]).
expected_arity(predicate, [1]).
expected_arity(cost, [2]).

clause_head((H :- _), H) :- !.
clause_head(H, H).

%   compile_action(+M, +Kind, +Clause, ...): an operator becomes a clause of
%   '$op'/3 and an event one of '$event'/3, with the preconditions as body.
compile_action(M, Kind, C, File, Line, Vs) :-
    action_clause(C, Kind, H, Pre, Del, Add),
    (   malformed_operator(H, Pre, Del, Add, Why)
    ->  note(error, File, Line, "malformed ~w ~w: ~w", [Kind, H, Why])
    ;   list_goal(Pre, Body),
        compiled(Kind, Name),
        Compiled =.. [Name, H, Del, Add],
        assertz(M:(Compiled :- Body)),
        unbound_effects(H, Pre, Del, Add, Vs, File, Line)
    ).

compiled(operator, '$op').
compiled(event, '$event').

malformed_operator(H, Pre, Del, Add, Why) :-
    (   \+ callable(H) -> Why = "the head must be an atom or compound term"
    ;   \+ is_list(Pre) -> Why = "the preconditions (2nd argument) must be a list"
    ;   \+ is_list(Del) -> Why = "the delete list (3rd argument) must be a list"
    ;   \+ is_list(Add) -> Why = "the add list (4th argument) must be a list"
    ;   member(E, Del), \+ callable(E) -> format(string(Why), "~q in the delete list is not an atom", [E])
    ;   member(E, Add), \+ callable(E) -> format(string(Why), "~q in the add list is not an atom", [E])
    ).

unbound_effects(H, Pre, Del, Add, Vs, File, Line) :-
    term_variables(H-Pre, Bound),
    term_variables(Del-Add, InEffects),
    owner(operator, H, Owner),
    forall(( member(V, InEffects), \+ ( member(B, Bound), B == V ) ),
           ( var_name(V, Vs, Name),
             note(error, File, Line,
                  "~w: variable ~w in its effects is bound by neither its head nor its preconditions",
                  [Owner, Name]) )).

var_name(V, Vs, Name) :-
    (   member(Name=V0, Vs), V0 == V -> true ; Name = '_' ).

list_goal([], true).
list_goal([G], G) :- !.
list_goal([G|Gs], (G, Body)) :-
    list_goal(Gs, Body).

%   compile_methods(+Module): every method is one clause of '$method'/3.
%   The branches of a named method are its clauses with the same task and
%   name, in file order; an unnamed method has one branch.

compile_methods(M) :-
    findall(Key-b(T, Pre, Subs, File, Line),
            (   src(M, C, File, Line, _),
                method_clause(C, T, Name0, Pre, Subs),
                (   malformed_method(T, Pre, Subs, Why)
                ->  note(error, File, Line, "malformed method for ~w: ~w", [T, Why]), fail
                ;   true
                ),
                functor(T, F, A),
                ( Name0 == '$unnamed' -> Key = F/A-(File:Line) ; Key = F/A-Name0 )
            ),
            Pairs),
    group_in_order(Pairs, Groups),
    forall(member(Key-Branches, Groups), assert_method(M, Key, Branches)).

method_clause(method(T, Pre, Subs), T, '$unnamed', Pre, Subs).
method_clause(method(T, Name, Pre, Subs), T, Name, Pre, Subs).

malformed_method(T, Pre, Subs, Why) :-
    (   \+ callable(T) -> Why = "the task must be an atom or compound term"
    ;   \+ is_list(Pre) -> Why = "the precondition must be a list"
    ;   \+ is_list(Subs) -> Why = "the subtasks must be a list"
    ;   member(S, Subs), \+ callable(S) -> format(string(Why), "subtask ~q is not a task", [S])
    ).

group_in_order(Pairs, Groups) :-
    group_in_order(Pairs, [], Groups).

group_in_order([], Acc, Groups) :-
    reverse(Acc, Groups).
group_in_order([K-B|Ps], Acc, Groups) :-
    (   selectchk(K-Bs, Acc, Acc1)
    ->  append(Bs, [B], Bs1),
        group_in_order(Ps, [K-Bs1|Acc1], Groups0),
        Groups = Groups0
    ;   group_in_order(Ps, [K-[B]|Acc], Groups)
    ).

assert_method(M, _/_-Name0, Branches) :-
    Branches = [b(_, _, _, File, Line)|_],
    ( Name0 = (_:_) -> format(atom(Name), 'line ~w', [Line]) ; Name = Name0 ),
    findall(T, member(b(T, _, _, _, _), Branches), [T0|Ts]),
    foldl([T1, G0, G]>>term_subsumer(T1, G0, G), Ts, T0, Task),   % for first-argument indexing
    branches_goal(Branches, Task, Subs, Body),
    assertz(M:('$method'(Task, Name, Subs) :- Body)),
    assertz(src(M, '$method_at'(Task, Name), File, Line, [])).

branches_goal([], _, _, fail).
branches_goal([b(T, Pre, S, _, _)|Bs], Task, Subs, (((Task = T, PreGoal) *-> Subs = S) ; Rest)) :-
    list_goal(Pre, PreGoal),
    branches_goal(Bs, Task, Subs, Rest).

                 /*******************************
                 *              LINT            *
                 *******************************/

%   lint(+Module): note calls to undefined predicates (in axioms and in
%   preconditions), effects on undeclared predicates, and subtasks that no
%   operator or method defines.

lint(M) :-
    forall(src(M, C, File, Line, Vs), ignore(lint_clause(M, C, File, Line, Vs))).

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

action_clause(operator(H, P, D, A), operator, H, P, D, A).
action_clause(event(H, P, D, A), event, H, P, D, A).

owner(Kind, H, Owner) :-
    (   callable(H), functor(H, N, A)
    ->  format(string(Owner), "~w ~w/~w", [Kind, N, A])
    ;   format(string(Owner), "~w ~q", [Kind, H])
    ).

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
    (   catch(clause(M:'$op'(G, _, _), _), _, fail)
    ;   catch(clause(M:'$method'(G, _, _), _), _, fail)
    ),
    !.

%   check_goal(+M, +Goal, ...): walk a goal through control constructs and
%   meta-arguments; note every call that nothing defines.

check_goal(_, G, _, _, _) :-
    var(G), !.
check_goal(M, G, File, Line, Owner) :-
    control(G, Args),
    !,
    forall(member(A, Args), check_goal(M, A, File, Line, Owner)).
check_goal(M, G, File, Line, Owner) :-
    callable(G),
    !,
    (   defined(M, G)
    ->  (   predicate_property(M:G, meta_predicate(Spec))
        ->  forall(( arg(I, Spec, S), integer(S), arg(I, G, Sub), S >= 0 ),
                   ( extend(Sub, S, Sub1), check_goal(M, Sub1, File, Line, Owner) ))
        ;   true
        )
    ;   functor(G, N, A),
        note(error, File, Line, "~w: call to undefined predicate ~w/~w", [Owner, N, A])
    ).
check_goal(_, G, File, Line, Owner) :-
    note(error, File, Line, "~w: ~q is not a goal", [Owner, G]).

control((A, B), [A, B]).
control((A ; B), [A, B]).
control((A -> B), [A, B]).
control((A *-> B), [A, B]).
control(\+ A, [A]).
control(not(A), [A]).
control(call(A), [A]).
control(findall(_, G, _), [G]).
control(forall(C, A), [C, A]).
control(_:G, [G]).

extend(G, 0, G) :- !.
extend(G, _, G) :- \+ callable(G), !.        % a variable or a mistake: nothing to check
extend(G, N, G1) :-
    length(Extra, N),
    G =.. L0, append(L0, Extra, L1), G1 =.. L1.

defined(M, G) :-
    functor(G, N, A),
    (   fluent(M, N/A)
    ;   current_predicate(M:N/A)
    ;   predicate_property(M:G, visible)     % built in, imported or autoloadable
    ),
    !.

%!  kb_describe(+Module, -Summary) is det.
%
%   Summary is a dict with the domain's predicates, types, operators and
%   compound tasks, each a sorted list of Name/Arity texts.

kb_describe(M, _{predicates:Ps, types:Ty, operators:Os, tasks:Ts}) :-
    findall(S, ( fluent(M, N/A), format(string(S), "~w/~w", [N, A]) ), Ps0), sort(Ps0, Ps),
    findall(S, ( type_name(M, T), format(string(S), "~w/1", [T]) ), Ty0), sort(Ty0, Ty),
    findall(S, ( catch(M:operator(H, _, _, _), _, fail), functor(H, N, A),
                 format(string(S), "~w/~w", [N, A]) ), Os0), sort(Os0, Os),
    findall(S, ( clause(M:'$method'(T, _, _), _), functor(T, N, A),
                 format(string(S), "~w/~w", [N, A]) ), Ts0), sort(Ts0, Ts).

type_name(M, T) :-
    (   current_predicate(M:type/1), M:type(T)
    ;   current_predicate(M:type/2), M:type(T, _)
    ),
    atom(T).

%!  kb_generate(+Module, +Size, +Seed, -Result) is det.
%
%   Result is a dict: text, a problem file drawn by the domain's
%   generate(+Size, -Init, -Goal) with the random generator seeded by Seed;
%   or error, a text saying why there is none.

kb_generate(M, Size, Seed, Result) :-
    (   \+ current_predicate(M:generate/3)
    ->  Result = _{error:"no generator: define generate(+Size, -Init, -Goal)"}
    ;   set_random(seed(Seed)),
        catch(( once(M:generate(Size, Init, Goal)) -> Outcome = ok ; Outcome = failed ),
              E, Outcome = raised(E)),
        generated(Outcome, Size, Seed, Init, Goal, Result)
    ).

generated(ok, Size, Seed, Init, Goal, _{text:Text}) :-
    with_output_to(string(Text),
                   ( format("% A random problem of size ~w, seed ~w (written by midca gen).~n",
                            [Size, Seed]),
                     write_list(init, Init),
                     write_list(goal, Goal) )).
generated(failed, _, _, _, _, _{error:"the generator failed"}).
generated(raised(E), _, _, _, _, _{error:Msg}) :-
    message_text(E, Text),
    format(string(Msg), "the generator raised an error: ~w", [Text]).

write_list(Name, Atoms) :-
    format("~w([ ", [Name]),
    foldl([A, Sep0, ',\n       ']>>(write(Sep0), term_text(A, T), write(T)), Atoms, '', _),
    format("~n     ]).~n", []).

%!  kb_read_problem(+File, -Problem) is det.
%
%   Read a problem file: a dict with keys init, goal and tasks (lists of
%   texts; a missing one is []), history (the discrepancy(Expected,
%   Observed) facts in file order, as dicts), has_init and findings (as for
%   kb_load/4).

kb_read_problem(File, _{init:Init, goal:Goal, tasks:Tasks, history:History,
                         has_init:HasInit, findings:Findings}) :-
    retractall(finding_(_, _, _, _)),
    (   exists_file(File)
    ->  setup_call_cleanup(open(File, read, S), read_problem(S, File, Terms), close(S))
    ;   note(error, File, 0, "no such file", []), Terms = []
    ),
    problem_part(init, Terms, Init),
    problem_part(goal, Terms, Goal),
    problem_part(tasks, Terms, Tasks),
    findall(_{expected:E, observed:O}, member(discrepancy-[E, O], Terms), History),
    ( memberchk(init-_, Terms) -> HasInit = true ; HasInit = false ),
    collect_findings(Findings).

read_problem(S, File, Terms) :-
    findall(Key-Texts, problem_term(S, File, Key, Texts), Terms).

problem_term(S, File, Key, Texts) :-
    repeat,
      catch(read_term(S, T, [term_position(P), syntax_errors(error)]),
            E, (syntax_note(File, E), T = '$skip')),
      (   T == end_of_file
      ->  !, fail
      ;   T == '$skip'
      ->  fail
      ;   T = (:- include(Rel))
      ->  problem_include(Rel, File, Key, Texts)
      ;   stream_position_data(line_count, P, Line),
          problem_fact(T, File, Line, Key, Texts)
      ).

%   problem_include(+Spec, +File, -Key, -Texts): the facts of an included
%   problem file (relative to File, or kb(Path)), on backtracking.
problem_include(Rel, File, Key, Texts) :-
    file_directory_name(File, Dir),
    include_base(Rel, Dir, Base, Rel0),
    absolute_file_name(Rel0, Inc, [relative_to(Base)]),
    (   exists_file(Inc)
    ->  setup_call_cleanup(open(Inc, read, S), read_problem(S, Inc, Terms), close(S)),
        member(Key-Texts, Terms)
    ;   note(error, File, 0, "include: no such file ~w", [Inc]), fail
    ).

problem_fact(T, File, Line, Key, Texts) :-
    (   T =.. [Key, List], memberchk(Key, [init, goal, tasks])
    ->  (   is_list(List), ground(List)
        ->  maplist(term_text, List, Texts)
        ;   note(error, File, Line, "~w/1 must hold a list of ground atoms", [Key]), fail
        )
    ;   T = discrepancy(Expected, Observed)
    ->  (   is_list(Expected), is_list(Observed), ground(Expected-Observed)
        ->  Key = discrepancy,
            maplist(term_text, Expected, E), maplist(term_text, Observed, O),
            Texts = [E, O]
        ;   note(error, File, Line, "discrepancy/2 holds two lists of ground literals: expected, observed", []),
            fail
        )
    ;   T = (:- _)
    ->  fail
    ;   note(warning, File, Line,
             "ignored: a problem file holds init/1, goal/1, tasks/1 and discrepancy/2", []),
        fail
    ).

problem_part(Key, Terms, Texts) :-
    (   memberchk(Key-Texts, Terms) -> true ; Texts = [] ).

:- module(midca_compile,
          [                                     % Compiling a loaded domain
            compile_operators/1,                % +Module
            compile_methods/1,                  % +Module
            method_key/3,                       % +Name/Arity, +Method, -Key
                                                % The vocabulary's clauses
            action_clause/6,                    % ?Clause, ?Kind, ?Head, ?Pre, ?Del, ?Add
            method_clause/5,                    % ?Clause, ?Task, ?Name, ?Pre, ?Subtasks
            domain_action/6,                    % +Module, ?Kind, ?Head, ?Pre, ?Del, ?Add
            owner/3,                            % +Kind, +Head, -Owner
                                                % What a domain defines
            kb_describe/2,                      % +Module, -Summary
            kb_events/2                         % +Module, -Events
          ]).
:- use_module(library(apply), [foldl/4]).
:- use_module(library(lists), [append/3, member/2, reverse/2, selectchk/3]).
:- use_module(library(terms), [term_subsumer/3]).
:- use_module(library(yall), [(>>)/5]).
:- use_module(midca_pl(source), [note/5, source/5]).
:- use_module(midca_pl(state), [fluent/2]).
:- use_module(midca_pl(util), [list_goal/2]).

/** <module> Operators, events and methods compiled for the planners

Once a domain's files are loaded (see load.pl), its operators and events
are compiled into `'$op'(Head, Del, Add) :- Pre` and
`'$event'(Head, Del, Add) :- Pre`, so that applying an action is one call
whose body is its preconditions.  Methods are compiled into
`'$method'(Task, Name, Subtasks)`: the branches of a named method are tried
in order with a soft cut (the first branch whose precondition holds is
taken; its bindings are backtracked over), as in SHOP2.

What cannot be compiled (a malformed operator or method, a vocabulary
clause with the wrong number of arguments, an effect variable that nothing
binds) is noted as a finding at the user's line.
*/

                 /*******************************
                 *           OPERATORS          *
                 *******************************/

%!  compile_operators(+Module) is det.
%
%   Compile every operator/4 and event/4 loaded into Module, and note the
%   vocabulary clauses written with the wrong number of arguments.

compile_operators(M) :-
    forall(( source(M, C, File, Line, Vs), action_clause(C, Kind, _, _, _, _) ),
           compile_action(M, Kind, C, File, Line, Vs)),
    forall(( source(M, C, File, Line, _), vocabulary_misuse(C, Msg) ),
           note(error, File, Line, "~w", [Msg])).

%   vocabulary_misuse(+Clause, -Message): Clause uses midca's vocabulary
%   wrongly: with the wrong number of arguments, or an operator, event or
%   method written as a rule (they are read as data, never run).
vocabulary_misuse((H :- _), Msg) :-
    functor(H, N, A),
    memberchk(N/A, [operator/4, event/4, method/3, method/4]),
    !,
    format(string(Msg), "~w/~w is written as a rule: operators, events and methods are facts, read as data (put what one needs in its preconditions)",
           [N, A]).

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
% the agent's vocabulary (agent.pl)
expected_arity(scheduled_goal, [2]).
expected_arity(schedule, [1]).
expected_arity(exogenous_goal, [2]).
expected_arity(learned_goal, [1]).
expected_arity(goal_priority, [2]).
expected_arity(weaker_goal, [2]).
expected_arity(strategy, [2]).
expected_arity(default_strategy, [1]).
expected_arity(goal_value, [2]).
expected_arity(achieved_effects, [3]).
expected_arity(tally, [2]).
expected_arity(parameter, [4]).
expected_arity(chance, [3]).
% drawing, and the robot
expected_arity(stacks, [1]).
expected_arity(picture, [1]).
expected_arity(pictured, [1]).
expected_arity(perceivable, [1]).
expected_arity(perceived, [3]).
expected_arity(robot_skills, [2]).
expected_arity(robot_piece, [5]).

clause_head((H :- _), H) :- !.
clause_head(H, H).

%   compile_action(+M, +Kind, +Clause, +File, +Line, +VarNames): an operator
%   becomes a clause of '$op'/3 and an event one of '$event'/3, with the
%   preconditions as body.

compile_action(M, Kind, C, File, Line, Vs) :-
    action_clause(C, Kind, H, Pre, Del, Add),
    (   malformed_action(H, Pre, Del, Add, Why)
    ->  note(error, File, Line, "malformed ~w ~w: ~w", [Kind, H, Why])
    ;   \+ forall(member(L, Pre), callable(L))
    ->  true                                    % not a goal: the linter says so
    ;   list_goal(Pre, Body),
        compiled(Kind, Name),
        Compiled =.. [Name, H, Del, Add],
        assertz(M:(Compiled :- Body)),
        unbound_effects(H, Pre, Del, Add, Vs, File, Line)
    ).

compiled(operator, '$op').
compiled(event, '$event').

malformed_action(H, Pre, Del, Add, Why) :-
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

                 /*******************************
                 *            METHODS           *
                 *******************************/

%!  compile_methods(+Module) is det.
%
%   Compile every method loaded into Module into one clause of
%   '$method'/3 per method.  The branches of a named method are its clauses
%   with the same task and name, in file order; an unnamed method has one
%   branch.  Each is also a clause of '$method_key'(Key, Task, Subtasks),
%   Key its method_key/3: a planner that calls one method at a time finds
%   it by first-argument indexing, with no choice point left for the other
%   methods of the same task.

compile_methods(M) :-
    findall(Key-b(T, Pre, Subs, Line),
            (   source(M, C, File, Line, _),
                method_clause(C, T, Name0, Pre, Subs),
                (   malformed_method(T, Pre, Subs, Why)
                ->  note(error, File, Line, "malformed method for ~w: ~w", [T, Why]), fail
                ;   forall(member(L, Pre), callable(L))
                ->  true
                ;   fail                                % not a goal: the linter says so
                ),
                functor(T, F, A),
                ( Name0 == '$unnamed' -> Key = F/A-(File:Line) ; Key = F/A-Name0 )
            ),
            Pairs),
    group_in_order(Pairs, Groups),
    forall(member(Key-Branches, Groups), assert_method(M, Key, Branches)).

malformed_method(T, Pre, Subs, Why) :-
    (   \+ callable(T) -> Why = "the task must be an atom or compound term"
    ;   \+ is_list(Pre) -> Why = "the precondition must be a list"
    ;   \+ is_list(Subs) -> Why = "the subtasks must be a list"
    ;   member(S, Subs), \+ callable(S) -> format(string(Why), "subtask ~q is not a task", [S])
    ).

%   group_in_order(+Pairs, -Groups): Key-[Value...] for each key of Pairs,
%   keys and values in the order they first appear.

group_in_order(Pairs, Groups) :-
    group_in_order(Pairs, [], Groups).

group_in_order([], Acc, Groups) :-
    reverse(Acc, Groups).
group_in_order([K-B|Ps], Acc, Groups) :-
    (   selectchk(K-Bs, Acc, Acc1)
    ->  append(Bs, [B], Bs1),
        group_in_order(Ps, [K-Bs1|Acc1], Groups)
    ;   group_in_order(Ps, [K-[B]|Acc], Groups)
    ).

assert_method(M, F/A-Name0, Branches) :-
    Branches = [b(_, _, _, Line)|_],
    ( Name0 = (_:_) -> format(atom(Name), 'line ~w', [Line]) ; Name = Name0 ),
    findall(T, member(b(T, _, _, _), Branches), [T0|Ts]),
    foldl([T1, G0, G]>>term_subsumer(T1, G0, G), Ts, T0, Task),   % for first-argument indexing
    branches_goal(Branches, Task, Subs, Body),
    assertz(M:('$method'(Task, Name, Subs) :- Body)),
    method_key(F/A, Name, Key),
    assertz(M:('$method_key'(Key, Task, Subs) :- Body)).

%!  method_key(+Name/Arity, +Method, -Key) is det.
%
%   Key is the atom that names the method Method of the tasks Name/Arity
%   in '$method_key'/3.

method_key(F/A, Method, Key) :-
    format(atom(Key), '~q/~q ~q', [F, A, Method]).

branches_goal([], _, _, fail).
branches_goal([b(T, Pre, S, _)|Bs], Task, Subs, (((Task = T, PreGoal) *-> Subs = S) ; Rest)) :-
    list_goal(Pre, PreGoal),
    branches_goal(Bs, Task, Subs, Rest).

                 /*******************************
                 *    THE VOCABULARY'S CLAUSES  *
                 *******************************/

%!  action_clause(?Clause, ?Kind, ?Head, ?Pre, ?Del, ?Add) is semidet.
%
%   Clause is an operator/4 (Kind operator) or event/4 (Kind event) clause
%   as written in a domain file.

action_clause(operator(H, P, D, A), operator, H, P, D, A).
action_clause(event(H, P, D, A), event, H, P, D, A).

%!  method_clause(?Clause, ?Task, ?Name, ?Pre, ?Subtasks) is semidet.
%
%   Clause is a method/4 clause, or a method/3 clause with Name '$unnamed'.

method_clause(method(T, Pre, Subs), T, '$unnamed', Pre, Subs).
method_clause(method(T, Name, Pre, Subs), T, Name, Pre, Subs).

%!  domain_action(+Module, ?Kind, ?Head, ?Pre, ?Del, ?Add) is nondet.
%
%   Module defines the operator (Kind operator) or event (Kind event) Head
%   with preconditions Pre, deletes Del and adds Add, as written.

domain_action(M, Kind, H, Pre, Del, Add) :-
    action_clause(C, Kind, H, Pre, Del, Add),
    functor(C, Name, Arity),
    current_predicate(M:Name/Arity),
    M:C.

%!  owner(+Kind, +Head, -Owner) is det.
%
%   Owner names what a finding is about, as `operator pickup/1`.

owner(Kind, H, Owner) :-
    (   callable(H), functor(H, N, A)
    ->  format(string(Owner), "~w ~w/~w", [Kind, N, A])
    ;   format(string(Owner), "~w ~q", [Kind, H])
    ).

                 /*******************************
                 *      WHAT A DOMAIN DEFINES   *
                 *******************************/

%!  kb_describe(+Module, -Summary) is det.
%
%   Summary is a dict with the domain's predicates, types, operators and
%   compound tasks, each a sorted list of Name/Arity texts.

kb_describe(M, _{predicates:Ps, types:Ty, operators:Os, tasks:Ts}) :-
    findall(N/A, fluent(M, N/A), Ps0), pi_texts(Ps0, Ps),
    findall(T/1, type_name(M, T), Ty0), pi_texts(Ty0, Ty),
    findall(N/A, ( domain_action(M, operator, H, _, _, _), functor(H, N, A) ), Os0),
    pi_texts(Os0, Os),
    findall(N/A, ( clause(M:'$method'(T, _, _), _), functor(T, N, A) ), Ts0),
    pi_texts(Ts0, Ts).

%!  kb_events(+Module, -Events) is det.
%
%   Events describes each event/4 of Module as written, for the pattern
%   linter: a dict with name (name/arity), adds and dels (the name/arity of
%   its effects), file and line.

kb_events(M, Events) :-
    findall(_{name:N, adds:As, dels:Ds, file:File, line:Line},
            ( source(M, C, File, Line, _),
              action_clause(C, event, H, _, Del, Add), callable(H),
              pi_text(H, N), effect_texts(Add, As), effect_texts(Del, Ds) ),
            Events).

effect_texts(Effects, Texts) :-
    (   is_list(Effects)
    ->  findall(T, ( member(E, Effects), callable(E), pi_text(E, T) ), Texts0), sort(Texts0, Texts)
    ;   Texts = []
    ).

pi_text(T, Text) :-
    functor(T, N, A),
    format(string(Text), "~w/~w", [N, A]).

pi_texts(PIs, Texts) :-
    findall(S, ( member(N/A, PIs), format(string(S), "~w/~w", [N, A]) ), Texts0),
    sort(Texts0, Texts).

type_name(M, T) :-
    (   current_predicate(M:type/1), M:type(T)
    ;   current_predicate(M:type/2), M:type(T, _)
    ),
    atom(T).

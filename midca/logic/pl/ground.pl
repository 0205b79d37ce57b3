:- module(midca_ground,
          [ ground_actions/2                    % +Module, -Result
          ]).
:- use_module(library(apply), [maplist/3]).
:- use_module(library(lists), [member/2]).
:- use_module(midca_pl(compile), [domain_action/6]).
:- use_module(midca_pl(state), [fluent/2]).
:- use_module(midca_pl(util), [term_text/2, goal_call/3, message_text/2]).

/** <module> Ground a domain's operators for the ASP planner

The ASP planner reads the same operators as the HTN planner.  Rather than
translate Prolog preconditions into ASP, this module grounds them here, in
Prolog, by delete-relaxed reachability from the module's current state:
every action whose positive preconditions can become true is found, with
its fluent preconditions, negated preconditions and effects as plain atoms.
Static predicates (those no operator changes), comparisons and axioms over
static facts are evaluated while grounding and leave no trace in ASP.

An axiom whose truth depends on changing facts cannot be evaluated in
advance; such an operator is reported, not silently mistranslated.
*/

%!  ground_actions(+Module, -Result) is det.
%
%   Result is actions(Actions) where each action is a dict with keys name,
%   pre, pre_not, del, add (texts), or error(Message).  The state of Module
%   afterwards is the relaxed closure of the state before.

ground_actions(M, Result) :-
    changing(M, Changing),
    catch(( closure(M, Changing, Actions0),
            maplist(action_dict, Actions0, Actions),
            Result = actions(Actions) ),
          Error,
          ground_error(Error, Result)).

ground_error(midca_ground_error(Msg), error(Msg)) :- !.
ground_error(Error, error(Msg)) :-
    message_text(Error, Text),
    format(string(Msg), "grounding the operators raised an error: ~w", [Text]).

%   changing(+M, -PIs): predicates that some operator adds or deletes.

changing(M, PIs) :-
    findall(N/A, ( domain_action(M, operator, _, _, Del, Add),
                   ( member(E, Del) ; member(E, Add) ),
                   callable(E), functor(E, N, A) ),
            PIs0),
    sort(PIs0, PIs).

closure(M, Changing, Actions) :-
    findall(a(H, Pos, Neg, Del, Add),
            ( domain_action(M, operator, H, Pre, Del, Add),
              relaxed(Pre, M, Changing, H, Pos, Neg),
              ( ground(H-Del-Add) -> true
              ; throw(midca_ground_error("operator effects not ground after its preconditions"))
              ) ),
            Found0),
    sort(Found0, Found),
    findall(F, ( member(a(_, _, _, _, Add), Found), member(F, Add), \+ M:F ), New0),
    sort(New0, New),
    (   New == []
    ->  Actions = Found
    ;   forall(member(F, New), assertz(M:F)),
        closure(M, Changing, Actions)
    ).

%   relaxed(+Pre, +M, +Changing, +Head, -Pos, -Neg): Pre holds in the
%   relaxed state, with Pos and Neg the changing atoms it needs true/false.

relaxed([], _, _, _, [], []).
relaxed([L|Ls], M, Ch, H, Pos, Neg) :-
    (   negated(L, A)
    ->  (   changing_atom(A, Ch)
        ->  (   ground(A) -> Neg = [A|Neg1], Pos = Pos1
            ;   unground_error(H, L)
            )
        ;   \+ M:A, Pos = Pos1, Neg = Neg1
        )
    ;   changing_atom(L, Ch)
    ->  M:L, Pos = [L|Pos1], Neg = Neg1
    ;   depends_on(M, L, Ch)
    ->  term_text(H, HT), term_text(L, LT),
        format(string(Msg), "operator ~w: precondition ~w is an axiom over changing facts, which the ASP planner cannot ground", [HT, LT]),
        throw(midca_ground_error(Msg))
    ;   M:L, Pos = Pos1, Neg = Neg1
    ),
    relaxed(Ls, M, Ch, H, Pos1, Neg1).

negated(not(A), A).
negated(\+ A, A).

changing_atom(A, Ch) :-
    callable(A), functor(A, N, Ar), memberchk(N/Ar, Ch).

unground_error(H, L) :-
    term_text(H, HT), term_text(L, LT),
    format(string(Msg), "operator ~w: negated precondition ~w has unbound variables", [HT, LT]),
    throw(midca_ground_error(Msg)).

%   depends_on(+M, +Goal, +Changing): Goal calls, directly or through the
%   clauses of axioms, a changing predicate.

depends_on(M, G, Ch) :-
    depends_on(M, G, Ch, []).

depends_on(M, G, Ch, Seen) :-
    goal_call(M, G, Call),
    (   changing_atom(Call, Ch)
    ->  true
    ;   callable(Call),
        functor(Call, N, A),
        \+ memberchk(N/A, Seen),
        \+ fluent(M, N/A),
        predicate_property(M:Call, dynamic),
        functor(Head, N, A),
        clause(M:Head, Body),
        depends_on(M, Body, Ch, [N/A|Seen])
    ),
    !.

action_dict(a(H, Pos, Neg, Del, Add),
            _{name:HT, pre:PT, pre_not:NT, del:DT, add:AT}) :-
    term_text(H, HT),
    maplist(term_text, Pos, PT),
    maplist(term_text, Neg, NT),
    maplist(term_text, Del, DT),
    maplist(term_text, Add, AT).

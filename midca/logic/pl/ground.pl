:- module(midca_ground,
          [ ground_actions/2,                   % +Module, -Result
            ground_events/2,                    % +Module, -Result
            ground_events_for/3,                % +Module, +Literals, -Result
            changing_predicates/2,              % +Module, -PIs
            event_predicates/2                  % +Module, -PIs
          ]).
:- use_module(library(apply), [maplist/3, maplist/4, foldl/4]).
:- use_module(library(lists), [member/2, append/3]).
:- use_module(library(prolog_code), [comma_list/2]).
:- use_module(midca_pl(compile), [domain_action/6, owner/3]).
:- use_module(midca_pl(state), [fluent/2, forget_state_text/1]).
:- use_module(midca_pl(util), [term_text/2, terms_texts/2, text_term/2, goal_call/3, message_text/2]).

/** <module> Ground a domain's operators and events, for ASP

The ASP planner and the explainer read the same operators and events as
the HTN planner and the simulated world.  Rather than translate Prolog
preconditions into ASP, this module grounds them here, in Prolog, by
delete-relaxed reachability from the module's current state: every
instance whose positive preconditions can become true is found, with its
fluent preconditions, negated preconditions and effects as plain atoms.
Static predicates (declared ones that nothing changes), comparisons and
axioms over static facts are evaluated while grounding and leave no trace
in ASP.

ground_actions/2 grounds the operators, as a planner sees the world: what
only events change is static for it.  ground_events/2 grounds the events,
reached through operators and events together, so that an event that only
some action enables is found too.

A formula over changing facts that comes apart into literals (a
conjunction, forall/2 over a static condition, a disjunction, a negated
conjunction with static parts) is ground into them (formula_over/5).
Any other axiom whose truth depends on changing facts cannot be evaluated
in advance; such an operator or event is reported, not silently
mistranslated.

```
?- ground_events(M, events(Es)), member(E, Es), E.name == "catchfire(a)".
E = _{name:"catchfire(a)", pre:[], pre_not:["onfire(a)"], del:[], add:["onfire(a)"]}.
```
*/

%!  ground_actions(+Module, -Result) is det.
%
%   Result is actions(Actions), each action a dict with keys name, pre,
%   pre_not, del, add (texts) and cost (what cost/2 says of its head, a
%   number; 1 if it says nothing), for every operator instance reachable from
%   Module's state through the operators; or error(Message).  The state of
%   Module afterwards is the relaxed closure of the state before.

ground_actions(M, Result) :-
    grounded(actions, M, Result).

%!  ground_events(+Module, -Result) is det.
%
%   Result is events(Events), each event a dict with keys name, pre,
%   pre_not, del, add (texts, as for ground_actions/2), for every event/4
%   instance reachable from Module's state through operators and events
%   together; or error(Message).  The state of Module afterwards is the
%   relaxed closure of the state before.

ground_events(M, Result) :-
    grounded(events, M, Result).

%!  ground_events_for(+Module, +Literals, -Result) is det.
%
%   As ground_events/2, but only the event instances that could bring about
%   one of Literals (texts: an atom, which they add, or not(Atom), which they
%   delete), with their preconditions met in Module's state as it is: the
%   events that could explain seeing Literals there.  What the explainer
%   grounds is then bound by what was seen, not by the size of the world.

ground_events_for(M, Literals, Result) :-
    Why = "which cannot be grounded in advance",
    changing(M, [operator, event], Changing),
    catch(( maplist(text_term, Literals, Ls),
            findall(D, ( member(L, Ls),
                         effect_side(L, Side, A),
                         domain_action(M, event, H, Pre, Del, Add),
                         side_effects(Side, Del, Add, Effects),
                         member(A, Effects),
                         relaxed(Pre, M, g([operator, event], Changing, Why), event-H, Pos, Neg),
                         ground(H-Del-Add),
                         D = i(H, Pos, Neg, Del, Add) ), Instances),
            instance_dicts(Instances, Dicts0),
            sort(Dicts0, Dicts),
            Result = events(Dicts) ),
          Error,
          ground_error(Error, "the events", Result)).

effect_side(not(A), del, A) :- !.
effect_side(A, add, A).

side_effects(add, _, Add, Add).
side_effects(del, Del, _, Del).

%!  event_predicates(+Module, -PIs) is det.
%
%   PIs are the Name/Arity, sorted, of the changing predicates that some
%   event reads (in a precondition, plain or negated) or changes: the part
%   of the world the explainer takes the agent to see all of, so that an
%   atom of them that was not seen is false.

event_predicates(M, PIs) :-
    changing(M, [operator, event], Changing),
    findall(N/A, ( domain_action(M, event, _, Pre, Del, Add),
                   (   member(G, Pre), goal_call(M, G, X)
                   ;   member(X, Del)
                   ;   member(X, Add)
                   ),
                   callable(X), functor(X, N, A), memberchk(N/A, Changing) ),
            PIs0),
    sort(PIs0, PIs).

%!  changing_predicates(+Module, -PIs) is det.
%
%   PIs are the Name/Arity, sorted, of every declared predicate of Module
%   that some operator or event adds or deletes.

changing_predicates(M, PIs) :-
    changing(M, [operator, event], PIs).

%   grounding(?What, -Kinds, -Wanted, -Subject, -Why): grounding What
%   reaches through Kinds and answers the instances of Wanted; Subject and
%   Why go into its messages.

grounding(actions, [operator], operator, "the operators", "which the ASP planner cannot ground").
grounding(events, [operator, event], event, "the events", "which cannot be grounded in advance").

grounded(What, M, Result) :-
    grounding(What, Kinds, Wanted, Subject, Why),
    changing(M, Kinds, Changing),
    catch(( closure(M, g(Kinds, Changing, Why), Found),
            findall(i(H, Pos, Neg, Del, Add), member(a(Wanted, H, Pos, Neg, Del, Add), Found), Instances),
            instance_dicts(Instances, Dicts0),
            maplist(priced(What, M), Instances, Dicts0, Dicts),
            Result =.. [What, Dicts] ),
          Error,
          ground_error(Error, Subject, Result)).

ground_error(midca_ground_error(Msg), _, error(Msg)) :- !.
ground_error(midca_limit(Limit, Where), _, _) :- !,    % a limit around the call: not ours to report
    throw(midca_limit(Limit, Where)).
ground_error(Error, Subject, error(Msg)) :-
    message_text(Error, Text),
    format(string(Msg), "grounding ~w raised an error: ~w", [Subject, Text]).

%   changing(+M, +Kinds, -PIs): the declared predicates that some action of
%   Kinds adds or deletes.

changing(M, Kinds, PIs) :-
    findall(N/A, ( member(Kind, Kinds),
                   domain_action(M, Kind, _, _, Del, Add),
                   ( member(E, Del) ; member(E, Add) ),
                   callable(E), functor(E, N, A),
                   fluent(M, N/A) ),
            PIs0),
    sort(PIs0, PIs).

%   closure(+M, +Job, -Found): every instance a(Kind, Head, Pos, Neg,
%   Del, Add) of the kinds of Job, g(Kinds, Changing, Why), whose
%   relaxed preconditions hold once the add effects of all are in the state.

closure(M, Job, Found) :-
    Job = g(Kinds, _, _),
    findall(a(Kind, H, Pos, Neg, Del, Add),
            ( member(Kind, Kinds),
              domain_action(M, Kind, H, Pre, Del, Add),
              relaxed(Pre, M, Job, Kind-H, Pos, Neg),
              (   ground(H-Del-Add)
              ->  true
              ;   grounding_error(Kind-H, "its effects are not ground after its preconditions", [])
              ) ),
            Found0),
    sort(Found0, Found1),
    findall(F, ( member(a(_, _, _, _, _, Add), Found1), member(F, Add), \+ M:F ), New0),
    sort(New0, New),
    (   New == []
    ->  Found = Found1
    ;   forget_state_text(M),
        forall(member(F, New), assertz(M:F)),
        closure(M, Job, Found)
    ).

%   relaxed(+Pre, +M, +Job, +Owner, -Pos, -Neg): Pre holds in the
%   relaxed state, with Pos and Neg the changing atoms it needs true/false.

relaxed([], _, _, _, [], []).
relaxed([L|Ls], M, Job, Owner, Pos, Neg) :-
    Job = g(_, Ch, _),
    formula_over(L, M, Ch, Ls, Ls1),
    !,
    relaxed(Ls1, M, Job, Owner, Pos, Neg).
relaxed([L|Ls], M, Job, Owner, Pos, Neg) :-
    Job = g(_, Ch, Why),
    (   negated(L, A)
    ->  (   changing_atom(A, Ch)
        ->  (   ground(A)
            ->  Neg = [A|Neg1], Pos = Pos1
            ;   goal_text(L, LT),
                grounding_error(Owner, "negated precondition ~w has unbound variables", [LT])
            )
        ;   depends_on(M, A, Ch)                 % \+ (p(X), q(X)): not one atom to ask for
        ->  goal_text(L, LT),
            grounding_error(Owner, "negated precondition ~w is a formula over changing facts, ~w",
                            [LT, Why])
        ;   \+ M:A, Pos = Pos1, Neg = Neg1
        )
    ;   changing_atom(L, Ch)
    ->  M:L, Pos = [L|Pos1], Neg = Neg1
    ;   depends_on(M, L, Ch)
    ->  goal_text(L, LT),
        grounding_error(Owner, "precondition ~w is an axiom over changing facts, ~w", [LT, Why])
    ;   M:L, Pos = Pos1, Neg = Neg1
    ),
    relaxed(Ls, M, Job, Owner, Pos1, Neg1).

negated(not(A), A).
negated(\+ A, A).

%   formula_over(+L, +M, +Changing, +Rest, -Literals): L is a formula over
%   changing facts that grounds into literals, Literals with Rest after
%   them: a conjunction into its parts; forall(C, G) whose condition C
%   is static into G once for every solution of C; a disjunction into
%   either side (on backtracking, the other: two instances of the
%   action); and a negated conjunction, with S its static parts, into
%   forall(S, the negation of the rest) (`\+ (in(X, R), on(X))`: no lamp
%   of R is on).

formula_over((A, B), _, _, Rest, [A, B|Rest]).
formula_over((A ; B), M, Ch, Rest, [G|Rest]) :-
    depends_on(M, (A ; B), Ch),
    ( G = A ; G = B ).
formula_over(forall(C, G), M, Ch, Rest, Literals) :-
    depends_on(M, G, Ch),
    \+ depends_on(M, C, Ch),
    findall(G, M:C, Gs),
    append(Gs, Rest, Literals).
formula_over(Not, M, Ch, Rest, [forall(S, Negation)|Rest]) :-
    negated(Not, F),
    F = (_, _),
    depends_on(M, F, Ch),
    comma_list(F, Fs),
    static_parts(Fs, M, Ch, Static, Changing),
    Static \== [], Changing \== [],
    comma_list(S, Static),
    maplist(negation, Changing, Negated),
    disjunction(Negated, Negation).

static_parts([], _, _, [], []).
static_parts([F|Fs], M, Ch, S, C) :-
    (   depends_on(M, F, Ch)
    ->  C = [F|C1], S = S1
    ;   S = [F|S1], C = C1
    ),
    static_parts(Fs, M, Ch, S1, C1).

negation(G, \+ G).

disjunction([G], G) :- !.
disjunction([G|Gs], (G ; D)) :-
    disjunction(Gs, D).

changing_atom(A, Ch) :-
    callable(A), functor(A, N, Ar), memberchk(N/Ar, Ch).

%   grounding_error(+Kind-Head, +Format, +Args): stop grounding with a
%   message about the operator or event Head.

grounding_error(Kind-H, Format, Args) :-
    owner(Kind, H, Owner),
    format(string(What), Format, Args),
    format(string(Msg), "~w: ~w", [Owner, What]),
    throw(midca_ground_error(Msg)).

%   goal_text(+Goal, -Text): Goal as text, its variables named A, B, ...

goal_text(G, Text) :-
    copy_term(G, G1),
    numbervars(G1, 0, _),
    with_output_to(string(Text),
                   write_term(G1, [quoted(true), numbervars(true), spacing(standard)])).

%   depends_on(+M, +Goal, +Changing): Goal calls, directly or through the
%   clauses of axioms, a changing predicate.

depends_on(M, G, Ch) :-
    (   plain_call(M, G, N, A)
    ->  term_hash(N/A-Ch, H),
        (   depends_(H, M, N/A, Ch, Depends)
        ->  true
        ;   functor(Head, N, A),
            ( depends_on(M, Head, Ch, []) -> Depends = true ; Depends = false ),
            assertz(depends_(H, M, N/A, Ch, Depends))
        ),
        Depends == true
    ;   depends_on(M, G, Ch, [])
    ).

%   depends_(Hash, Module, Name/Arity, Changing, Depends): whether a call
%   of Name/Arity in Module depends on the changing predicates Changing;
%   Hash is term_hash/2 of Name/Arity-Changing.  A plain call (no control
%   construct, no meta-predicate) depends on them or not whatever its
%   arguments, and grounding asks of each literal of every instance of
%   every operator, again at each round of the closure.  Kept until the
%   module is unloaded (its code fixes the answers).
:- dynamic depends_/5, plain_/4.

plain_call(M, G, N, A) :-
    callable(G),
    G \= _:_,
    functor(G, N, A),
    (   plain_(M, N, A, Plain)
    ->  true
    ;   functor(G0, N, A),
        (   \+ control(G0),
            \+ predicate_property(M:G0, meta_predicate(_))
        ->  Plain = true
        ;   Plain = false
        ),
        assertz(plain_(M, N, A, Plain))
    ),
    Plain == true.

control((_, _)).
control((_ ; _)).
control((_ -> _)).
control((_ *-> _)).
control(\+ _).

:- multifile midca_load:unloading/1.
midca_load:unloading(M) :-
    retractall(depends_(_, M, _, _, _)),
    retractall(plain_(M, _, _, _)).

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

%   priced(+What, +M, +Head, +Dict0, -Dict): an action's dict with its cost
%   added (cost/2 of Module for Head, the first number it gives, else 1, as
%   the HTN planner counts it); an event's as it is.

priced(events, _, _, D, D).
priced(actions, M, i(H, _, _, _, _), D0, D) :-
    (   current_predicate(M:cost/2), M:cost(H, C0), number(C0) -> C = C0 ; C = 1 ),
    !,
    D = D0.put(cost, C).

%   instance_dicts(+Instances, -Dicts): a dict for each i(Head, Pos, Neg,
%   Del, Add), with keys name, pre, pre_not, del and add (texts).  Every
%   text of all of them is written in one go (terms_texts/2): a stream a
%   text was half of grounding a small world's operators.

instance_dicts(Instances, Dicts) :-
    foldl(instance_terms, Instances, All, []),
    terms_texts(All, Texts),
    instance_texts(Instances, Texts, Dicts).

instance_terms(i(H, Pos, Neg, Del, Add), [H|T0], T) :-
    append(Pos, T1, T0),
    append(Neg, T2, T1),
    append(Del, T3, T2),
    append(Add, T, T3).

instance_texts([], [], []).
instance_texts([i(_, Pos, Neg, Del, Add)|Is], [HT|T0],
               [_{name:HT, pre:PT, pre_not:NT, del:DT, add:AT}|Ds]) :-
    texts_of(Pos, T0, PT, T1),
    texts_of(Neg, T1, NT, T2),
    texts_of(Del, T2, DT, T3),
    texts_of(Add, T3, AT, T4),
    instance_texts(Is, T4, Ds).

texts_of([], Ts, [], Ts).
texts_of([_|Xs], [T|Ts], [T|Texts], Rest) :-
    texts_of(Xs, Ts, Texts, Rest).

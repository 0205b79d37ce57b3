:- module(midca_foil,
          [ learn_goal_rules/2,                 % +Files, -Rules
            learn_goal_rules/3                  % +Files, -Rules, -Reasons
          ]).
:- use_module(library(apply), [include/3, maplist/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [max_member/2, member/2, nth1/3, reverse/2]).
:- use_module(library(listing), [portray_clause/1]).
:- use_module(library(yall), [(>>)/3, (>>)/4]).
:- use_module(midca_pl(util), [list_goal/2]).

/** <module> Learn goal-formulation rules from labelled example states (FOIL)

An example is example(Label, Goal, State): in State the agent should (pos)
or should not (neg) formulate Goal.  For each goal shape, learn_goal_rules/2
grows one clause `learned_goal(Goal) :- Body` greedily, FOIL style: it adds
the literal, built from the examples' atoms with the goal's constants made
variables (and the other constants kept, or made anonymous), that best
separates the positive examples it still covers from the negative ones,
until it covers no negative example.  A rule that covers no positive
example is not kept.  A goal without objects (not(trapped)) is learned
from the examples' atoms as they are.
*/

%!  learn_goal_rules(+Files, -Rules) is det.
%
%   Rules are the learned clauses, as texts laid out by portray_clause/1
%   (without its final newline), one per goal shape in Files.

learn_goal_rules(Files, Rules) :-
    learn_goal_rules(Files, Rules, _).

%!  learn_goal_rules(+Files, -Rules, -Reasons) is det.
%
%   As learn_goal_rules/2; Reasons says, as sentences, why a goal shape of
%   the examples has no rule (or that the files hold no example at all).

learn_goal_rules(Files, Rules, Reasons) :-
    must_be(list, Files),
    findall(example(L, G, S), ( member(F, Files), read_examples(F, L, G, S) ), Examples),
    findall(Name/Arity, ( member(example(_, G, _), Examples), shape(G, Name/Arity) ), Shapes0),
    sort(Shapes0, Shapes),
    findall(Shape-Outcome, ( member(Shape, Shapes), learn_shape(Shape, Examples, Outcome) ), Outcomes),
    findall(Text, member(_-rule(Text), Outcomes), Rules),
    findall(Why, ( member(_-none(Head, Why0), Outcomes), head_why(Head, Why0, Why) ), Reasons0),
    (   Examples == []
    ->  Reasons = ["no rule: the example files hold no example(Label, Goal, State) fact"]
    ;   Reasons = Reasons0
    ).

head_why(Head, Why0, Why) :-
    numbervars(Head, 0, _),
    format(string(Why), "no rule for ~W: ~w", [Head, [numbervars(true), quoted(true)], Why0]).

has_shape(Shape, example(_, G, _)) :-
    shape(G, Shape).

read_examples(File, L, G, S) :-
    setup_call_cleanup(open(File, read, In), read_example(In, L, G, S), close(In)).

read_example(In, L, G, S) :-
    repeat,
      read_term(In, T, []),
      (   T == end_of_file -> !, fail
      ;   T = example(L, G, S)
      ).

shape(not(A), not/N) :- !, functor(A, Name, N0), atom_concat('not_', Name, N1), N = N1/N0.
shape(A, Name/N) :- functor(A, Name, N).

%   learn_shape(+Shape, +Examples, -Text): the clause for one goal shape.

learn_shape(Shape, Examples, Outcome) :-
    include(has_shape(Shape), Examples, Mine),
    Mine = [example(_, G0, _)|_],
    generalise(G0, Head, Vars),
    examples_for(Mine, Head, Vars, Pos, Neg),
    (   Pos == []
    ->  Outcome = none(Head, "no positive example to learn from")
    ;   \+ grow(Pos, Neg, [], _)
    ->  Outcome = none(Head, "no atom of the examples' states tells the positive examples from the negative ones")
    ;   once(grow(Pos, Neg, [], Body)),
        reverse(Body, Literals0),
        maplist(instantiate(Vars), Literals0, Literals),
        list_goal(Literals, BodyGoal),
        with_output_to(string(Clause), portray_clause((learned_goal(Head) :- BodyGoal))),
        split_string(Clause, "", "\n", [Text]),
        Outcome = rule(Text)
    ).

%   generalise(+Goal, -Head, -Vars): Head is Goal with its constants as
%   variables, Vars those variables in order.
generalise(Goal, Head, Vars) :-
    (   Goal = not(A) -> A =.. [F|Args], length(Args, N), length(Vs, N),
        A1 =.. [F|Vs], Head = not(A1)
    ;   Goal =.. [F|Args], length(Args, N), length(Vs, N), Head =.. [F|Vs]
    ),
    Vars = Vs.

%   An example as (Bindings, State): the head's variables bound to the goal's constants.
examples_for(Examples, Head, Vars, Pos, Neg) :-
    findall(Vals-S, ( member(example(pos, G, S), Examples), copy_term(Head-Vars, G-Vals) ), Pos),
    findall(Vals-S, ( member(example(neg, G, S), Examples), copy_term(Head-Vars, G-Vals) ), Neg).

%   Literals are kept ground while learning: '$x'(I) stands for the I-th
%   variable of the goal (findall/3 copies terms, which would lose the link).

%   grow(+Pos, +Neg, +Body0, -Body): add literals until no negative is covered.
grow(_, [], Body, Body) :- !.
grow(Pos, Neg, Body0, Body) :-
    candidates(Pos, Cands),
    findall(Score-L, ( member(L, Cands), \+ memberchk(L, Body0), gain(L, Pos, Neg, Score) ), Scored),
    Scored \== [],
    max_member(Best-Lit, Scored),
    Best > 0,
    covered(Lit, Pos, Pos1),
    covered(Lit, Neg, Neg1),
    grow(Pos1, Neg1, [Lit|Body0], Body).

%   candidates: the atoms of the positive examples that mention a goal's
%   constant, with those constants replaced by their placeholders; for a
%   goal without objects, every atom of them.
candidates(Pos, Cands) :-
    findall(L, ( member(Vals-S, Pos), member(A, S), lift(A, Vals, L) ), Cands0),
    sort(Cands0, Cands).

%   Other constants stay, or become '$any' (some object): on(b, a) lifts to
%   on(b, '$x'(1)) and to on('$any', '$x'(1)).
lift(A, Vals, L) :-
    A =.. [F|Args],
    maplist(lift_arg(Vals), Args, LArgs0),
    ( Vals == [] -> true ; LArgs0 \== Args ),  % it must speak of a goal's object, if any
    (   LArgs = LArgs0
    ;   maplist([X, Y]>>( X = '$x'(_) -> Y = X ; Y = '$any' ), LArgs0, LArgs),
        LArgs \== LArgs0
    ),
    L =.. [F|LArgs].

lift_arg(Vals, A, P) :-
    (   nth1(I, Vals, C), C == A -> P = '$x'(I) ; P = A ).

covered(Lit, Examples, Covered) :-
    include(holds(Lit), Examples, Covered).

holds(Lit, Vals-S) :-
    instantiate(Vals, Lit, L),
    memberchk(L, S).

instantiate(Vals, '$x'(I), V) :- !, nth1(I, Vals, V).
instantiate(_, '$any', _) :- !.
instantiate(Vals, T, T1) :-
    compound(T), !,
    T =.. [F|Args], maplist(instantiate(Vals), Args, Args1), T1 =.. [F|Args1].
instantiate(_, T, T).

%   FOIL's information gain, simplified: positives kept, weighted by how much
%   purer the covered set becomes.
gain(Lit, Pos, Neg, Gain) :-
    covered(Lit, Pos, P1), length(P1, NP1),
    covered(Lit, Neg, N1), length(N1, NN1),
    length(Pos, NP0), length(Neg, NN0),
    NP1 > 0,
    anonymous(Lit, Any),
    % ties go to the literal that speaks only of the goal's objects
    Gain is NP1 * (log(NP1 / (NP1 + NN1)) - log(NP0 / (NP0 + NN0))) - Any / 1000.

anonymous(Lit, N) :-
    Lit =.. [_|Args],
    include(==('$any'), Args, Anys),
    length(Anys, N).

:- module(midca_gamma,
          [                                     % γ, the state transition
            kb_apply/4,                         % +Module, +State, +Actions, -Result
            kb_apply_event/4,                   % +Module, +State, +Event, -Result
            kb_validate/5,                      % +Module, +State, +Actions, +Goal, -Result
            remember_actions/3,                 % +Module, +Text, +Actions
            forget_actions/1,                   % +Module
                                                % Questions about a state
            kb_unmet/4,                         % +Module, +State, +Goal, -Unmet
            kb_ask/5                            % +Module, +State, +Query, +Max, -Answers
          ]).
:- use_module(library(apply), [include/3, maplist/2, maplist/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2, nth1/3]).
:- use_module(library(solution_sequences), [limit/2]).
:- use_module(midca_pl(compile), [domain_action/6]).
:- use_module(midca_pl(state), [kb_set_state/3, apply_effects/3, fluent/2]).
:- use_module(midca_pl(store), [with_store/4, store_apply/2]).
:- use_module(midca_pl(util), [term_text/2, text_term/2, pi_list/2, message_text/2,
                                with_lean_stacks/1, release_stacks/0]).
:- use_module(midca_pl(limits), [with_inference_limit/3]).
:- set_prolog_flag(optimise, true).      % arithmetic compiled inline (this file only)

/** <module> γ: what actions and events do to a state, and what holds in it

The paper's state transition function γ over a domain's compiled operators
(see compile.pl), and the questions Python asks about a state.  Each
predicate takes the state it works on (a list of atom texts, or one text
of a Prolog list) and makes it Module's state first, so a call never
depends on what an earlier one left behind.

An action that cannot be applied is an answer, not an error: the result
says at which step and why, in words for the user.

```
?- kb_apply(M, "[handempty,clear(a),ontable(a),block(a)]", ["pickup(a)"], R).
R = _{ok:true, state:["block(a)", "holding(a)"]}.
```
*/

                 /*******************************
                 *  γ, THE STATE TRANSITION     *
                 *******************************/

%!  kb_apply(+Module, +State, +Actions, -Result) is det.
%
%   Apply Actions one after the other to State with the domain's operators:
%   the paper's γ.  Actions is a list of texts or terms, or one text with an
%   action a line (each followed by a newline), which is read in one go.
%   Result is a dict: ok true and the final state, or ok false with the
%   step (1-based), action and reason of the first action that is unknown
%   or not applicable, and the state before it.  The state is one text, an
%   atom a line, in no particular order.
%
%   The actions change the facts in a store (midca/logic/pl/store.pl), not
%   the module's: they add and delete without asserting and retracting, and
%   Module's state is State after, as kb_set_state/3 set it.

kb_apply(M, State, Actions, Result) :-
    simulate(M, State, Actions, none, Result).

%   simulate(+M, +State, +Actions, +Goal, -Result): kb_apply/4, and with Goal
%   a list (not none), kb_validate/5's unmet literals of it at the end.

simulate(M, State, Actions, Goal, Result) :-
    kb_set_state(M, State, Errors),
    (   Errors = [Text-Why|_]
    ->  format(string(Msg), "bad state atom ~w: ~w", [Text, Why]),
        Result = _{ok:false, step:0, action:"", reason:Msg, state:""}
    ;   action_terms(M, Actions, Steps),
        (   few_steps(Steps)                  % opening a store costs more than a few steps
        ->  apply_steps(Steps, 1, M-facts, Result0),
            at_end(Result0, M, Goal, Result)
        ;   with_lean_stacks(with_store(M, ( apply_steps(Steps, 1, M-store, Result0),
                                             at_end(Result0, M, Goal, Result) ),
                                        false, [hash(false)])),
            release_stacks
        )
    ).

few_steps(terms(Terms, _)) :- length(Terms, N), N =< 64.
few_steps(texts(Texts)) :- length(Texts, N), N =< 64.

%   effect(+M-Where, +Del, +Add): apply an effect to M's facts, or to the
%   store open for them.

effect(M-facts, Del, Add) :- apply_effects(M, Del, Add).
effect(_-store, Del, Add) :- store_apply(Del, Add).

%   action_terms(+M, +Actions, -Steps): terms(Terms, Lines) when Actions is
%   one text that reads as ground terms, one a line (Lines is the text, for
%   the text of a step that fails), else texts(Texts).  The text of the
%   plan the HTN planner found last is not read again: its terms are kept
%   (remember_actions/3).

action_terms(M, Actions, Steps) :-
    (   ( string(Actions) ; atom(Actions), Actions \== [] )
    ->  (   actions_text_(M, Text, Terms), atom_string(Text, Actions)
        ->  Steps = terms(Terms, Actions)
        ;   split_string(Actions, "\n", "", Parts0),
            append(Parts, [""], Parts0)           % each line ends with a newline
        ->  atomic_list_concat(Parts, ',', Joined),
            length(Parts, N),
            (   format(string(ListText), "[~w]", [Joined]),
                catch(term_string(Terms, ListText), _, fail),
                is_list(Terms), length(Terms, N), ground(Terms)
            ->  Steps = terms(Terms, Actions)
            ;   Steps = texts(Parts)
            )
        ;   Steps = texts([Actions])
        )
    ;   must_be(list, Actions),
        Steps = texts(Actions)
    ).

%   actions_text_(Module, Text, Actions): Text (an atom) is the text of the plan
%   Actions that the HTN planner gave last for Module.
:- dynamic actions_text_/3.

%!  remember_actions(+Module, +Text, +Actions) is det.
%
%   Text, one line an action, is the text of the ground terms Actions, as
%   the HTN planner gives a plan: kb_apply/4 given Text takes Actions as
%   they are, instead of reading it again.  Only the last plan of a module
%   is kept.

remember_actions(M, Text, Actions) :-
    retractall(actions_text_(M, _, _)),
    atom_string(Atom, Text),                % Python's texts come as atoms: compared in no time
    assertz(actions_text_(M, Atom, Actions)).

%!  forget_actions(+Module) is det.
%
%   Forget the plan remember_actions/3 keeps for Module.

forget_actions(M) :-
    retractall(actions_text_(M, _, _)).

apply_steps(terms(Terms, Lines), I, At, Result) :-
    apply_terms(Terms, I, At, Lines, Result).
apply_steps(texts(Texts), I, At, Result) :-
    apply_texts(Texts, I, At, Result).

apply_terms([], _, M-_, _, _{ok:true, state:Final}) :-
    state_text(M, Final).
apply_terms([A|As], I, At, Lines, Result) :-
    At = M-_,
    (   holds(M, '$op'(A, Del, Add), preconditions(A))
    ->  effect(At, Del, Add),
        I1 is I + 1,
        apply_terms(As, I1, At, Lines, Result)
    ;   split_string(Lines, "\n", "", Parts),
        nth1(I, Parts, Text),
        failed_step(M, I, Text, Result)
    ).

apply_texts([], _, M-_, _{ok:true, state:Final}) :-
    state_text(M, Final).
apply_texts([Text|As], I, At, Result) :-
    At = M-_,
    (   readable(Text, A), ground(A), holds(M, '$op'(A, Del, Add), preconditions(A))
    ->  effect(At, Del, Add),
        I1 is I + 1,
        apply_texts(As, I1, At, Result)
    ;   failed_step(M, I, Text, Result)
    ).

failed_step(M, I, Text0, _{ok:false, step:I, action:Text, reason:Why, state:Before}) :-
    ( string(Text0) -> Text = Text0 ; term_text(Text0, Text) ),
    step_error(M, Text, Why),
    state_text(M, Before).

at_end(Result0, M, Goal, Result) :-
    (   Goal \== none, Result0.ok == true
    ->  unmet(M, Goal, Unmet),
        Result = Result0.put(unmet, Unmet)
    ;   Result = Result0
    ).

%   state_text(+M, -Text): the atoms of M's state (the store's, when one is
%   open), a line each, written in one go: one text an atom costs more
%   than the simulation.

state_text(M, Text) :-
    findall(N/A, fluent(M, N/A), PIs0),
    sort(PIs0, PIs),
    with_output_to(string(Text), maplist(write_facts(M), PIs)).

write_facts(M, N/A) :-
    functor(H, N, A),
    forall(M:H, ( write_term(H, [quoted(true), spacing(standard)]), nl )).

readable(Text, T) :-
    catch(text_term(Text, T), _, fail).

%   step_error(+M, +Text, -Why): why the action Text cannot be applied.

step_error(_, Text, Why) :-
    catch(text_term(Text, A), E, true),
    (   nonvar(E)
    ->  message_text(E, Why0),
        format(string(Why), "cannot be read: ~w", [Why0])
    ;   \+ ground(A)
    ->  Why = "the action is not ground"
    ;   fail
    ),
    !.
step_error(M, Text, Why) :-
    text_term(Text, A),
    inapplicable(M, A, Why).

inapplicable(M, A, Why) :-
    (   \+ ( callable(A), domain_action(M, operator, A, _, _, _) )
    ->  findall(N/Ar, ( domain_action(M, operator, H, _, _, _), functor(H, N, Ar) ), Ops),
        pi_list(Ops, Known),
        format(string(Why), "no operator ~q (operators: ~w)", [A, Known])
    ;   domain_action(M, operator, A, Pre, _, _),
        first_failing(M, Pre, Lit)
    ->  term_text(Lit, LT),
        format(string(Why), "precondition ~w does not hold", [LT])
    ;   Why = "its preconditions do not hold"
    ).

first_failing(M, [L|Ls], Failing) :-
    (   holds(M, L, L)
    ->  first_failing(M, Ls, Failing)
    ;   Failing = L
    ).

%   holds(+M, :Goal, +About): Goal (a literal, or an operator's or event's
%   preconditions) holds in M; a domain's rule that raises an error makes
%   it not hold, one that does not end within with_inference_limit/3's
%   bound raises midca_endless_goal/2, which names About.
holds(M, Goal, About) :-
    catch(with_inference_limit(M:Goal, Max, Exceeded), E, endless_or_fail(E)),
    (   Exceeded == true
    ->  (   About = preconditions(A)
        ->  term_text(A, T), format(string(Text), "the preconditions of ~w hold", [T])
        ;   term_text(About, T), format(string(Text), "~w holds", [T])
        ),
        throw(error(midca_endless_goal(Text, Max), _))
    ;   true
    ).

endless_or_fail(E) :-
    E = error(midca_endless_goal(_, _), _),
    throw(E).

:- multifile prolog:message//1.
prolog:message(error(midca_endless_goal(What, Max), _)) -->
    [ 'the rules asked whether ~w did not answer within ~D inferences (a rule that never ends?)'-[What, Max] ].

%!  kb_apply_event(+Module, +State, +Event, -Result) is det.
%
%   Apply an exogenous event (event/4) to State; Result as for kb_apply/4.

kb_apply_event(M, State, Text, Result) :-
    kb_set_state(M, State, _),
    (   readable(Text, E), ground(E), holds(M, '$event'(E, Del, Add), preconditions(E))
    ->  apply_effects(M, Del, Add),
        state_text(M, Final),
        Result = _{ok:true, state:Final}
    ;   state_text(M, Before),
        Result = _{ok:false, step:1, action:Text, reason:"the event's preconditions do not hold",
                   state:Before}
    ).

%!  kb_validate(+Module, +State, +Actions, +Goal, -Result) is det.
%
%   Result is kb_apply/4's, with key unmet added when the actions apply:
%   the literals of Goal that do not hold at the end.

kb_validate(M, State, Actions, Goal, Result) :-
    must_be(list, Goal),
    simulate(M, State, Actions, Goal, Result).

                 /*******************************
                 *    QUESTIONS ABOUT A STATE   *
                 *******************************/

%!  kb_unmet(+Module, +State, +Goal, -Unmet) is det.
%
%   Unmet are the literals of Goal (texts) that do not hold in State.

kb_unmet(M, State, Goal, Unmet) :-
    kb_set_state(M, State, _),
    unmet(M, Goal, Unmet).

unmet(M, Goal, Unmet) :-
    must_be(list, Goal),
    length(Goal, N),
    (   N > 100,                                % many: read them in one go
        atomic_list_concat(Goal, ',', Joined),
        format(string(ListText), "[~w]", [Joined]),
        catch(term_string(Gs, ListText), _, fail),
        is_list(Gs), length(Gs, N), ground(Gs)
    ->  foldl_unmet(Goal, Gs, M, Unmet)
    ;   include(fails(M), Goal, Unmet)
    ).

foldl_unmet([], [], _, []).
foldl_unmet([Text|Ts], [G|Gs], M, Unmet) :-
    (   \+ holds(M, G, G)
    ->  Unmet = [Text|Unmet1]
    ;   Unmet = Unmet1
    ),
    foldl_unmet(Ts, Gs, M, Unmet1).

fails(M, Text) :-
    readable(Text, G),
    \+ holds(M, G, G).

%!  kb_ask(+Module, +State, +Query, +Max, -Answers) is det.
%
%   Answers are the first Max solutions of Query (a text, run in Module with
%   State as its state), each a dict of its named variables' values:
%   numbers, atoms and lists as such, other terms as text.
%
%   @error syntax_error(Message) if Query cannot be read, and whatever
%   error running Query raises.

kb_ask(M, State, Query, Max, Answers) :-
    must_be(nonneg, Max),
    kb_set_state(M, State, _),
    term_string(G, Query, [variable_names(Vs)]),
    findall(D, ( limit(Max, M:G), answer_dict(Vs, D) ), Answers).

answer_dict(Vs, D) :-
    findall(K-V, ( member(K=V0, Vs), \+ sub_atom(K, 0, _, _, '_'), plain(V0, V) ), Pairs),
    dict_pairs(D, answer, Pairs).

plain(V, V) :- ( number(V) ; atom(V) ; string(V) ), !.
plain(L, P) :- is_list(L), !, maplist(plain, L, P).
plain(T, S) :- term_text(T, S).

:- module(midca_gamma,
          [                                     % γ, the state transition
            kb_apply/4,                         % +Module, +State, +Actions, -Result
            kb_apply_event/4,                   % +Module, +State, +Event, -Result
            kb_validate/5,                      % +Module, +State, +Actions, +Goal, -Result
                                                % Questions about a state
            kb_unmet/4,                         % +Module, +State, +Goal, -Unmet
            kb_ask/5                            % +Module, +State, +Query, +Max, -Answers
          ]).
:- use_module(library(apply), [include/3, maplist/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2]).
:- use_module(library(solution_sequences), [limit/2]).
:- use_module(midca_pl(compile), [domain_action/6]).
:- use_module(midca_pl(state), [kb_set_state/3, kb_state/2, apply_effects/3]).
:- use_module(midca_pl(util), [term_text/2, text_term/2, pi_list/2, message_text/2]).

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
%   Apply Actions (texts or terms) one after the other to State with the
%   domain's operators: the paper's γ.  Result is a dict: ok true and the
%   final state, or ok false with the step (1-based), action and reason of
%   the first action that is unknown or not applicable, and the state
%   before it.

kb_apply(M, State, Actions, Result) :-
    must_be(list, Actions),
    kb_set_state(M, State, Errors),
    (   Errors = [Text-Why|_]
    ->  format(string(Msg), "bad state atom ~w: ~w", [Text, Why]),
        Result = _{ok:false, step:0, action:"", reason:Msg, state:[]}
    ;   apply_steps(Actions, 1, M, Result)
    ).

apply_steps([], _, M, _{ok:true, state:Final}) :-
    kb_state(M, Final).
apply_steps([Text|As], I, M, Result) :-
    (   readable(Text, A), ground(A), catch(M:'$op'(A, Del, Add), _, fail)
    ->  apply_effects(M, Del, Add),
        I1 is I + 1,
        apply_steps(As, I1, M, Result)
    ;   step_error(M, Text, Why),
        kb_state(M, Before),
        Result = _{ok:false, step:I, action:Text, reason:Why, state:Before}
    ).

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
    (   catch(M:L, _, fail)
    ->  first_failing(M, Ls, Failing)
    ;   Failing = L
    ).

%!  kb_apply_event(+Module, +State, +Event, -Result) is det.
%
%   Apply an exogenous event (event/4) to State; Result as for kb_apply/4.

kb_apply_event(M, State, Text, Result) :-
    kb_set_state(M, State, _),
    (   readable(Text, E), ground(E), catch(M:'$event'(E, Del, Add), _, fail)
    ->  apply_effects(M, Del, Add),
        kb_state(M, Final),
        Result = _{ok:true, state:Final}
    ;   kb_state(M, Before),
        Result = _{ok:false, step:1, action:Text, reason:"the event's preconditions do not hold",
                   state:Before}
    ).

%!  kb_validate(+Module, +State, +Actions, +Goal, -Result) is det.
%
%   Result is kb_apply/4's, with key unmet added when the actions apply:
%   the literals of Goal that do not hold at the end.

kb_validate(M, State, Actions, Goal, Result) :-
    kb_apply(M, State, Actions, R0),
    (   R0.ok == true
    ->  unmet(M, Goal, Unmet),
        Result = R0.put(unmet, Unmet)
    ;   Result = R0
    ).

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
    include(fails(M), Goal, Unmet).

fails(M, Text) :-
    readable(Text, G),
    \+ catch(M:G, _, fail).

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

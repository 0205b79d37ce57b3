:- module(midca_limits,
          [ with_time_limit/3,                  % +Seconds, +Module, :Goal
            with_time_limit/4,                  % +Seconds, +Shown, +Module, :Goal
            alarm_begin/4,                      % +Seconds, +Shown, +Module, -Key
            alarm_end/1,                        % +Key
            limit_text/2,                       % +Error, -Text
            where_text/2,                       % +Where, -Text
            seconds_text/2,                     % +Seconds, -Text
            call_rule/3,                        % +Module, +PI, +Goal
            rule_place/3,                       % +Module, +PI, -Place
            with_inference_limit/3,             % :Goal, -Max, -Exceeded
            rule_inferences/1                   % -Max
          ]).
:- use_module(library(time), [alarm/4, install_alarm/1, remove_alarm/1]).
:- use_module(library(lists), [member/2]).
:- use_module(midca_pl(source), [source/5]).
:- use_module(midca_pl(util), [message_text/2]).

/** <module> Limits around a call into a domain's rules

A domain's rules are someone else's code: an axiom that loops (`p :- p.`)
or one that takes an hour is called from a precondition, a method or an
event as readily as one that answers at once.  Every call of midca's that
runs a domain's rules is bounded here, in one of two ways:

  - by wall time, with_time_limit/3, where the user gives a budget
    (`--max-seconds`): the HTN search, grounding for ASP, checking a plan,
    grounding events for the explainer.  When the limit is reached the
    error says which rule of the domain was running, and where it is
    written, as the innermost frame of the stack that belongs to the
    domain:

```
?- with_time_limit(1, M, M:spins(a)).
ERROR: limit reached: wall time (1 s), in spins/1 (domain.pl:10)
```

  - by inferences, call_rule/3 and with_inference_limit/3, inside the
    cycle and wherever a state is drawn (a goal's priority, a
    precondition in the world's transition, a perception rule, stacks/1):
    counted, not timed, so that a run is the same on any machine and under
    any load.  The error names the rule and where it is written:

```
?- call_rule(M, goal_priority/2, goal_priority(G, P)).
ERROR: goal_priority/2 at agent.pl:23 did not answer within 10,000,000 inferences (a rule that never ends?)
```
*/

:- meta_predicate with_time_limit(+, +, 0), with_time_limit(+, +, +, 0),
                  with_inference_limit(0, -, -).

%!  call_rule(+Module, +PI, +Goal) is nondet.
%
%   Call Goal, a domain's rule PI (Name/Arity) in Module, each answer
%   within rule_inferences/1.  An error it raises becomes
%   error(midca_rule(PI, Place, Message), _), and a rule stopped at the
%   limit error(midca_endless(PI, Place, Max), _), Place being where the
%   rule is written (rule_place/3): no raw Prolog error reaches a user.

call_rule(M, PI, Goal) :-
    catch(with_inference_limit(M:Goal, Max, Exceeded), E, rule_error(M, PI, E)),
    (   Exceeded == true
    ->  rule_place(M, PI, Place),
        throw(error(midca_endless(PI, Place, Max), _))
    ;   true
    ).

rule_error(M, PI, E) :-
    (   E = error(midca_endless(_, _, _), _)
    ->  throw(E)
    ;   message_text(E, Text),
        rule_place(M, PI, Place),
        throw(error(midca_rule(PI, Place, Text), _))
    ).

%!  rule_place(+Module, +PI, -Place) is det.
%
%   Place is " at File:Line" of the first clause of PI in Module's source
%   files, or "" when none is there.

rule_place(M, Name/Arity, Place) :-
    functor(H, Name, Arity),
    (   source(M, C, File, Line, _), ( C = (H :- _) ; C = H ), !
    ->  format(string(Place), " at ~w:~w", [File, Line])
    ;   Place = ""
    ).

%!  rule_inferences(-Max) is det.
%
%   The inferences one answer of a domain's rule may take inside the cycle
%   (about a second of CPU on a slow machine).

rule_inferences(10_000_000).

%!  with_inference_limit(:Goal, -Max, -Exceeded) is nondet.
%
%   Call Goal, each of its answers within rule_inferences/1 inferences
%   (Max): Exceeded is false with each answer found within them, and true,
%   once, when Goal was stopped at the limit.

with_inference_limit(Goal, Max, Exceeded) :-
    rule_inferences(Max),
    call_with_inference_limit(Goal, Max, Result),
    (   Result == inference_limit_exceeded
    ->  Exceeded = true
    ;   Exceeded = false
    ).

%!  with_time_limit(+Seconds, +Module, :Goal) is semidet.
%
%   Run Goal once; if it runs longer than Seconds of wall time, stop it
%   with the error midca_limit(time(Seconds), Where), Where being
%   in(Name/Arity, File, Line) for the innermost rule of Module that was
%   running (an operator, method or event as operator(Name/Arity), ...),
%   or none.  Alarms nest: an inner limit that is longer than an outer one
%   leaves the outer in force.  Seconds must be a finite number above 0.

with_time_limit(Seconds, M, Goal) :-
    with_time_limit(Seconds, Seconds, M, Goal).

%!  with_time_limit(+Seconds, +Shown, +Module, :Goal) is semidet.
%
%   As with_time_limit/3, but the error names Shown seconds: the caller's
%   limit, of which Seconds are what is left.

with_time_limit(Seconds, Shown, M, Goal) :-
    must_be_seconds(Seconds),
    setup_call_cleanup(alarm(Seconds, time_up(Shown, M), Id, [install(false)]),
                       run_limited(Id, Goal),
                       remove_alarm(Id)).

run_limited(Id, Goal) :-
    install_alarm(Id),
    once(Goal).

%!  alarm_begin(+Seconds, +Shown, +Module, -Key) is det.
%!  alarm_end(+Key) is det.
%
%   A limit of Seconds from now on what this thread does in Prolog, over
%   several calls from Python (as with_time_limit/3 is over one): past it,
%   the call then running (or the next one) raises midca_limit(time(Shown),
%   Where).  alarm_end/1 takes it away; Key is an integer, for Python to
%   hold.

alarm_begin(Seconds, Shown, M, Key) :-
    must_be_seconds(Seconds),
    flag(midca_alarm, Key, Key + 1),
    alarm(Seconds, time_up(Shown, M), Id, [remove(false)]),
    assertz(alarm_(Key, Id)).

alarm_end(Key) :-
    (   retract(alarm_(Key, Id))
    ->  remove_alarm(Id)
    ;   true
    ).

:- dynamic alarm_/2.

must_be_seconds(S) :-
    (   number(S), S > 0, S < inf
    ->  true
    ;   throw(error(domain_error(positive_finite_seconds, S), with_time_limit/3))
    ).

%   time_up(+Seconds, +Module): the alarm's goal, run in the thread whose
%   call took too long, on top of that call's frames.

time_up(Seconds, M) :-
    (   catch(running_rule(M, Where), _, fail) -> true ; Where = none ),
    throw(midca_limit(time(Seconds), Where)).

%   running_rule(+Module, -Where): the innermost frame of a predicate of
%   Module that a source term defines, at most 100,000 frames up.

running_rule(M, Where) :-
    prolog_current_frame(Frame),
    frame_up(Frame, 100000, M, Where).

frame_up(Frame, N, M, Where) :-
    N > 0,
    (   prolog_frame_attribute(Frame, predicate_indicator, PI),
        qualified(PI, M, Name/Arity),
        prolog_frame_attribute(Frame, goal, Goal),
        strip_module(Goal, _, G),
        defined_at(M, Name, Arity, G, Where)
    ->  true
    ;   prolog_frame_attribute(Frame, parent, Parent),
        N1 is N - 1,
        frame_up(Parent, N1, M, Where)
    ).

qualified(M:PI, M, PI) :- !.
qualified(PI, M, PI) :- M == user.

%   defined_at(+M, +Name, +Arity, +Goal, -Where): where the domain's files
%   define the predicate of Goal: an axiom's first clause, or, for what
%   midca compiles from them (preconditions), the operator, event or method
%   (the first of the task's methods) whose preconditions are running.

defined_at(M, Name, 3, G, in(Kind-(N/A), File, Line)) :-
    compiled(Name, Kind, I),
    !,
    arg(I, G, Head),
    callable(Head),
    functor(Head, N, A),
    functor(General, N, A),
    once(( source(M, Term, File, Line, _),
           Term =.. [Kind, H|_],
           subsumes_term(General, H) )).
defined_at(_, Name, _, _, _) :-
    sub_atom(Name, 0, _, _, '$'),
    !,
    fail.                               % midca's own
defined_at(M, Name, Arity, _, in(Name/Arity, File, Line)) :-
    functor(Head, Name, Arity),
    once(( source(M, Term, File, Line, _),
           (   Term = (H :- _) -> true ; H = Term ),
           callable(H),
           H = Head )).

compiled('$op', operator, 1).
compiled('$event', event, 1).
compiled('$method_key', method, 2).

%!  limit_text(+Error, -Text) is semidet.
%
%   Text says what midca_limit/2 error Error is, on one line: `wall time
%   (2 s), in spins/1 (domain.pl:10)`.  Fails for any other error.

limit_text(midca_limit(time(S), Where), Text) :-
    where_text(Where, At),
    seconds_text(S, ST),
    format(string(Text), "wall time (~w s)~w", [ST, At]).

%!  seconds_text(+Seconds, -Text) is det.
%
%   Seconds as people write them: 2, 0.5 (not 2.0, 0.50000).

seconds_text(S, Text) :-
    (   integer(S) -> format(string(Text), "~d", [S])
    ;   S =:= round(S), abs(S) < 1.0e15 -> I is round(S), format(string(Text), "~d", [I])
    ;   format(string(Text), "~4g", [S]), true
    ).

%!  where_text(+Where, -Text) is det.
%
%   Where, as with_time_limit/3's error gives it, as text to follow a
%   reason: `, in spins/1 (domain.pl:10)`, or "" for none.

where_text(none, "").
where_text(in(Kind-(N/A), File, Line), Text) :- !,
    file_base_name(File, Base),
    format(string(Text), ", in ~w ~w/~w (~w:~w)", [Kind, N, A, Base, Line]).
where_text(in(N/A, File, Line), Text) :-
    file_base_name(File, Base),
    format(string(Text), ", in ~w/~w (~w:~w)", [N, A, Base, Line]).

:- multifile prolog:message//1.

prolog:message(error(midca_rule(PI, Place, Text), _)) -->
    [ '~w~w raised an error: ~w'-[PI, Place, Text] ].
prolog:message(error(midca_endless(PI, Place, Max), _)) -->
    [ '~w~w did not answer within ~D inferences (a rule that never ends?)'-[PI, Place, Max] ].
prolog:message(midca_limit(time(S), Where)) -->
    { limit_text(midca_limit(time(S), Where), Text) },
    [ 'limit reached: ~w'-[Text] ].

:- module(midca_htn,
          [ htn_plan/4                          % +Module, +Tasks, +Options, -Result
          ]).
:- use_module(library(apply), [maplist/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [append/3]).
:- use_module(library(option), [option/3]).
:- use_module(midca_pl(state), [change/3]).
:- use_module(midca_pl(util), [term_text/2, text_term/2, in_worker/1, message_text/2]).

/** <module> A SHOP2-style HTN planner over a domain module

Total-order forward decomposition: the first task of the list is expanded
in the current state; a primitive task is applied with its operator, a
compound task is replaced by the subtasks of the first method (in file
order) whose precondition holds, backtracking over methods and bindings.
The state lives as facts in the domain's module (see
midca/logic/pl/state.pl), changed and restored by change/3.

The planner knows no domain.  Two limits keep it from hanging: a number of
search nodes and a wall-clock deadline; an unsolvable problem ends in an
impasse that names the deepest task that could not be accomplished.
*/

%!  htn_plan(+Module, +Tasks, +Options, -Result) is det.
%
%   Plan for the list of Tasks (terms or texts) in Module's current state.
%   Options are max_nodes(N) (default 1,000,000) and max_seconds(S)
%   (default 60).  Result is a dict: status plan, with actions (texts) and
%   cost, or status impasse with a reason (text) and timed_out (true when
%   a limit of Options stopped the search, which says nothing of whether a
%   plan exists); both with nodes, the number of search nodes.  Module's
%   state is the plan's final state after.

htn_plan(M, Tasks, Options, Result) :-
    must_be(list, Tasks),
    must_be(list, Options),
    in_worker(plan(M, Tasks, Options, Result)).

plan(M, Tasks0, Options, Result) :-
    option(max_nodes(MaxNodes), Options, 1000000),
    option(max_seconds(MaxSeconds), Options, 60),
    get_time(T0),
    Deadline is T0 + MaxSeconds,
    Search = search(0, MaxNodes, Deadline, none),
    catch(( maplist(text_term, Tasks0, Tasks),      % tasks come from Python as text
            (   seek(Tasks, M, Search, 0, Plan, 0, Cost)
            ->  maplist(term_text, Plan, Texts),
                Result0 = _{status:plan, actions:Texts, cost:Cost}
            ;   arg(4, Search, Failure),
                failure_text(Failure, Reason),
                Result0 = _{status:impasse, reason:Reason, timed_out:false}
            ) ),
          Error,
          error_result(Error, Result0)),
    arg(1, Search, Nodes),
    Result = Result0.put(nodes, Nodes).

error_result(Error, _{status:impasse, reason:Reason, timed_out:Limit}) :-
    error_reason(Error, Reason),
    ( Error = midca_limit(_, _) -> Limit = true ; Limit = false ).

error_reason(midca_limit(What, N), Reason) :-
    !,
    format(string(Reason), "search limit reached: ~w (~w)", [What, N]).
error_reason(error(resource_error(R), _), Reason) :-
    !,
    format(string(Reason), "out of resources: ~w", [R]).
error_reason(error(syntax_error(What), _), Reason) :-
    !,
    format(string(Reason), "a task cannot be read: syntax error: ~w", [What]).
error_reason(Error, Reason) :-
    message_text(Error, Text),
    format(string(Reason), "a precondition raised an error: ~w", [Text]).


%   seek(+Tasks, +M, +Search, +Depth, -Plan, +Cost0, -Cost)

seek([], _, _, _, [], Cost, Cost).
seek([T|Ts], M, Search, Depth, Plan, C0, C) :-
    tick(Search),
    (   \+ \+ clause(M:'$op'(T, _, _), _)      % T is primitive
    ->  (   M:'$op'(T, Del, Add)
        ->  change(M, Del, Add),
            action_cost(M, T, AC),
            C1 is C0 + AC,
            Plan = [T|Plan1],
            D1 is Depth + 1,
            seek(Ts, M, Search, D1, Plan1, C1, C)
        ;   failed(Search, Depth, precondition(T)),
            fail
        )
    ;   (   M:'$method'(T, _Name, Subtasks)
        *-> append(Subtasks, Ts, Ts1),
            seek(Ts1, M, Search, Depth, Plan, C0, C)
        ;   failed(Search, Depth, no_method(T, M)),
            fail
        )
    ).

action_cost(M, A, C) :-
    (   current_predicate(M:cost/2), M:cost(A, C0), number(C0) -> C = C0 ; C = 1 ).

%   tick(+Search): count a node; every 1024 nodes compare with the deadline.

tick(Search) :-
    arg(1, Search, N0),
    N is N0 + 1,
    nb_setarg(1, Search, N),
    arg(2, Search, Max),
    (   N > Max
    ->  throw(midca_limit("search nodes", Max))
    ;   N /\ 1023 =:= 0
    ->  get_time(Now),
        arg(3, Search, Deadline),
        (   Now > Deadline
        ->  throw(midca_limit("wall time", "deadline passed"))
        ;   true
        )
    ;   true
    ).

%   failed(+Search, +Depth, +Why): remember the failure that came furthest
%   (most actions applied), which is the most telling reason for an impasse.

failed(Search, Depth, Why) :-
    arg(4, Search, Old),
    (   Old = failure(D0, _), D0 >= Depth
    ->  true
    ;   nb_setarg(4, Search, failure(Depth, Why))
    ).

failure_text(none, "no plan exists for the tasks").
failure_text(failure(Depth, precondition(T)), Reason) :-
    term_text(T, TT),
    format(string(Reason), "operator ~w is not applicable after ~w actions", [TT, Depth]).
failure_text(failure(Depth, no_method(T, M)), Reason) :-
    term_text(T, TT),
    (   known_task(M, T)
    ->  format(string(Reason), "no applicable method for task ~w after ~w actions", [TT, Depth])
    ;   functor(T, N, A),
        format(string(Reason), "unknown task ~w/~w: no operator or method defines it", [N, A])
    ).

known_task(M, T) :-
    functor(T, N, A),
    functor(G, N, A),
    catch(clause(M:'$method'(G, _, _), _), _, fail),
    !.

:- module(midca_htn,
          [ htn_plan/4                          % +Module, +Tasks, +Options, -Result
          ]).
:- use_module(library(aggregate), [aggregate_all/3]).
:- use_module(library(assoc), [get_assoc/3, list_to_assoc/2]).
:- use_module(library(apply), [maplist/2, maplist/3, exclude/3]).
:- use_module(library(yall)).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [append/3, member/2, selectchk/3]).
:- use_module(library(pairs), [pairs_keys/2]).
:- use_module(library(option), [option/3]).
:- use_module(midca_pl(state), [fluent/2]).
:- use_module(midca_pl(store), [with_store/3, store_change/4, store_hash/1]).
:- use_module(midca_pl(gamma), [remember_actions/3]).
:- use_module(midca_pl(source), [source/5]).
:- use_module(midca_pl(compile), [method_clause/5, domain_action/6, method_key/3]).
:- use_module(midca_pl(util), [term_text/2, text_term/2, lines_text/2, in_worker/2, message_text/2, with_lean_stacks/1]).
:- use_module(midca_pl(limits), [with_time_limit/3, where_text/2, seconds_text/2]).
:- set_prolog_flag(optimise, true).      % arithmetic compiled inline (this file only)

/** <module> A SHOP2-style HTN planner over a domain module

Total-order forward decomposition: the first task of the list is expanded
in the current state; a primitive task is applied with its operator, a
compound task is replaced by the subtasks of the first method (in file
order) whose precondition holds, backtracking over methods and bindings.
The state is set as facts in the domain's module (see
midca/logic/pl/state.pl); during the search the facts that operators
change live in a store (midca/logic/pl/store.pl) changed with setarg/3,
which backtracking restores without a choice point an action, so that a
search that decomposes deterministically keeps no frame behind it.  The
engine adds none of its own: a method whose precondition held
deterministically leaves no choice point for later methods that do not
apply in the same state (method/4).

The planner knows no domain.  Three limits keep it from hanging: a number
of search nodes, the search's Prolog stacks and a wall-clock deadline, an
alarm (midca/logic/pl/limits.pl) that stops the whole call wherever it is,
in the engine or in a domain's axiom that never ends; an unsolvable problem
ends in an impasse that names the deepest task that could not be
accomplished, a limit in one that names the limit (and the domain's rule
that was running when time ran out).
*/

%!  htn_plan(+Module, +Tasks, +Options, -Result) is det.
%
%   Plan for the list of Tasks (terms or texts) in Module's current state.
%   Options:
%
%     - max_nodes(N) (default 1,000,000) and max_seconds(S) (default 60):
%       S covers the whole call, axioms and the final goal check included;
%       limit_seconds(L) (default S) is the figure an impasse names (the
%       caller's limit, of which S may be what is left);
%     - max_stack(Bytes) (default 1 GB): the search's Prolog stacks; a
%       search that needs more ends in an impasse (a limit, like the others);
%     - goal(Literals): the state at the end must satisfy Literals (an HDDL
%       problem's `:goal`); a decomposition that misses it is backtracked over;
%     - follow(Actions): only decompositions whose actions are exactly
%       Actions (texts), in order: is a given plan a decomposition of Tasks?
%     - tree(Roots, Steps): with follow/1, check this decomposition of the
%       plan (IPC 2020's, read by midca/lang/ipc.py): Roots are the ids of
%       Tasks, Steps lists [Id, a, Action] and [Id, m, Task, Method, Children];
%       each task must be done as its step says;
%     - keep_state(Bool) (default true): with false, Module's state is left
%       as it was before planning, rather than made the plan's final state;
%     - decomposition(true): Result also has `roots`, the ids of Tasks, and
%       `steps`, one dict per task in the order it was done: an action
%       (`id`, `action`) or a method application (`id`, `task`, `method`,
%       `children`, the ids of its subtasks), for IPC 2020's plan format.
%
%   Result is a dict: status plan, with actions (one text, an action a line,
%   each followed by a newline) and cost, or status
%   impasse with a reason (text) and timed_out (true when a limit of
%   Options stopped the search, which says nothing of whether a plan
%   exists); both with nodes, the number of search nodes.  Module's state
%   is the plan's final state after (see keep_state/1).  The text of the
%   plan is remembered for kb_apply/4, which need not read it again.
%
%   A compound task met again in the same state, before any action that
%   changes the state was applied since it was first decomposed, is not
%   decomposed again: it is a loop (as a left-recursive method makes, `get_to(L) -> get_to(L2),
%   drive(L2, L)`), which could only repeat itself.  And a compound task
%   whose every decomposition failed is not tried again in the same state
%   with the same tasks after it, as another order of the same actions
%   reaches it (see Dead ends below).  Neither applies when following a plan.

htn_plan(M, Tasks, Options, Result) :-
    must_be(list, Tasks),
    must_be(list, Options),
    option(max_stack(Bytes), Options, 1073741824),
    in_worker(plan(M, Tasks, Options, Result), Bytes).

plan(M, Tasks0, Options, Result) :-
    option(max_nodes(MaxNodes), Options, 1000000),
    option(max_seconds(MaxSeconds), Options, 60),
    option(goal(Goal0), Options, []),
    option(follow(Follow0), Options, free),
    option(decomposition(Decompose), Options, false),
    option(tree(TreeRoots, TreeSteps), Options, none),
    get_time(T0),
    Deadline is T0 + MaxSeconds,
    (   Follow0 == free, TreeRoots == none -> Memo = memo(0, []) ; Memo = none ),
    (   current_predicate(M:cost/2) -> Costs = true ; Costs = false ),
    (   Decompose == true -> Record = steps ; Record = actions ),
    option(keep_state(Keep), Options, true),
    Search = search(0, MaxNodes, Deadline, none, 0, Goal, Tree, Memo, M, Costs, Record),
    retractall(dead(_, _)),
    remember_methods(M),
    catch(with_time_limit(
              MaxSeconds, M,
              ( maplist(text_term, Tasks0, Tasks),      % tasks come from Python as text
                maplist(text_term, Goal0, Goal),
                given_tree(TreeRoots, TreeSteps, Tree),
                subtasks(Search, root, Tasks, [], Agenda, Roots),
                (   Follow0 == free
                ->  Follow = free
                ;   maplist(text_term, Follow0, Actions),
                    room_for(follow(Actions, 0), Tasks, Follow, Search, 0)
                ->  true
                ;   Follow = follow([], 1)              % more tasks than actions: nothing fits
                ),
                search(Agenda, Search, Follow, Roots, Keep, Result0) )),
          Error,
          error_result(Error, Options, Result0)),
    arg(1, Search, Nodes),
    Result = Result0.put(nodes, Nodes).

%   search(+Agenda, +Search, +Follow, +Roots, +Keep, -Result): no choice
%   point comes between the store's making and the search (see
%   with_store/3).

search(Agenda, Search, Follow, Roots, Keep, Result) :-
    arg(9, Search, M),
    (   with_lean_stacks(with_store(M, ( seek(Agenda, Search, 0, open(0, [], none), Follow, Steps, 0, Cost),
                                         plan_result(Steps, Search, Roots, Cost, Result) ),
                                    Keep))
    ->  true
    ;   arg(4, Search, Failure),
        failure_text(Failure, Reason),
        Result = _{status:impasse, reason:Reason, timed_out:false}
    ).

%   plan_result(+Steps, +Search, +Roots, +Cost, -Result): the actions go
%   back as one text, a line each (quoted atoms never hold a newline), which
%   Python splits: one text per action made and converted costs more than
%   planning them.

plan_result(Steps, Search, Roots, Cost, Result) :-
    arg(11, Search, Record),
    (   Record == steps
    ->  findall(A, member(a(_, A), Steps), Actions)
    ;   Actions = Steps
    ),
    lines_text(Actions, Text),
    arg(9, Search, M),
    remember_actions(M, Text, Actions),
    Result0 = _{status:plan, actions:Text, cost:Cost},
    (   Record == steps
    ->  maplist(step_dict, Steps, Dicts),
        Result = Result0.put(_{roots:Roots, steps:Dicts})
    ;   Result = Result0
    ).

step_dict(a(Id, A), _{id:Id, action:Text}) :-
    term_text(A, Text).
step_dict(m(Id, T, Name, Children), _{id:Id, task:Text, method:NameText, children:Children}) :-
    term_text(T, Text),
    term_text(Name, NameText).

error_result(error(resource_error(_), _), Options, _{status:impasse, reason:Reason, timed_out:true}) :-
    !,                                  % the stacks' limit: max_stack(Bytes)
    option(max_stack(Bytes), Options, 1073741824),
    GB is Bytes / 2**30,
    format(string(Reason), "search limit reached: memory (~4g GB of Prolog stacks)", [GB]).
error_result(midca_limit(time(_), Where), Options, _{status:impasse, reason:Reason, timed_out:true}) :-
    !,                                  % the alarm of max_seconds(S), or the deadline passed
    option(max_seconds(S), Options, 60),
    option(limit_seconds(Shown), Options, S),
    seconds_text(Shown, ST),
    where_text(Where, At),
    format(string(Reason), "search limit reached: wall time (~w s)~w", [ST, At]).
error_result(Error, _, _{status:impasse, reason:Reason, timed_out:Limit}) :-
    error_reason(Error, Reason),
    ( Error = midca_limit(_, _) -> Limit = true ; Limit = false ).

error_reason(midca_limit(What, N), Reason) :-
    !,
    format(string(Reason), "search limit reached: ~w (~w)", [What, N]).
error_reason(error(syntax_error(What), _), Reason) :-
    !,
    format(string(Reason), "a task cannot be read: syntax error: ~w", [What]).
error_reason(Error, Reason) :-
    message_text(Error, Text),
    format(string(Reason), "a precondition raised an error: ~w", [Text]).

%   subtasks(+Search, +Parent, +Tasks, +Rest, -Agenda, -Ids): Agenda is
%   each task as t(Id, Task, Key) followed by Rest.  Id is an id no other
%   task of the search has when the decomposition is recorded (else 0), or,
%   checking a given tree, the id the tree gives that child of Parent
%   (root: the roots').  Key is the agenda's key from that task on (see
%   Dead ends), none unless dead ends are remembered.

subtasks(Search, Parent, Tasks, Rest, Agenda, Ids) :-
    arg(7, Search, Tree),
    arg(8, Search, Memo),
    (   Memo == none -> RK = none ; agenda_key(Rest, RK) ),
    (   Tree \== none
    ->  Tree = tree(Roots, Steps),
        (   Parent == root -> Ids = Roots ; get_assoc(Parent, Steps, m(_, _, Ids)) ),
        (   length(Tasks, N), length(Ids, N)
        ->  given_ids(Ids, Tasks, Rest, RK, Agenda, _)
        ;   length(Tasks, N), length(Ids, K),
            failed(Search, 0, tree_children(Parent, N, K)),
            fail
        )
    ;   arg(11, Search, steps)
    ->  numbered(Tasks, Search, Ids),
        given_ids(Ids, Tasks, Rest, RK, Agenda, _)
    ;   unnumbered(Tasks, Rest, RK, Agenda, _)
    ).

given_ids([], [], Rest, K, Rest, K).
given_ids([Id|Ids], [T|Ts], Rest, RK, [t(Id, T, K)|Agenda], K) :-
    given_ids(Ids, Ts, Rest, RK, Agenda, K1),
    link_key(K1, T, K).

unnumbered([], Rest, K, Rest, K).
unnumbered([T|Ts], Rest, RK, [t(0, T, K)|Agenda], K) :-
    unnumbered(Ts, Rest, RK, Agenda, K1),
    link_key(K1, T, K).

%   given_tree(+Roots, +Steps, -Tree): none, or tree(Roots, Assoc) of the
%   steps by id: a(Action) or m(Task, Method, Children), as terms.

given_tree(none, _, none) :- !.
given_tree(Roots, Steps, tree(Roots, Assoc)) :-
    maplist(given_pair, Steps, Pairs),
    list_to_assoc(Pairs, Assoc).

given_pair([Id, a, Text], Id-a(A)) :- !,
    text_term(Text, A).
given_pair([Id, m, TaskText, MethodText, Children], Id-m(T, Method, Children)) :-
    text_term(TaskText, T),
    text_term(MethodText, Method).

%   given_step(+Search, +Id, ?Task, -Method): with a given tree, Task is what
%   the tree's step Id decomposes, by Method; without one, true.

given_step(Search, Id, T, Method) :-
    arg(7, Search, Tree),
    (   Tree == none
    ->  true
    ;   Tree = tree(_, Steps),
        (   get_assoc(Id, Steps, m(T0, Method0, _))
        ->  (   T = T0, Method = Method0
            ->  true
            ;   failed(Search, 0, tree_task(Id, T, T0)), fail
            )
        ;   failed(Search, 0, tree_missing(Id, T)), fail
        )
    ).

%   given_action(+Search, +Id, ?Action): with a given tree, its step Id is
%   Action; without one, true.

given_action(Search, Id, A) :-
    arg(7, Search, Tree),
    (   Tree == none
    ->  true
    ;   Tree = tree(_, Steps),
        (   get_assoc(Id, Steps, a(A0)), A = A0
        ->  true
        ;   failed(Search, 0, tree_missing(Id, A)), fail
        )
    ).

%   numbered(+Tasks, +Search, -Ids): an id for each task that no other task
%   of the search has.

numbered([], _, []).
numbered([_|Ts], Search, [Id|Ids]) :-
    arg(5, Search, Id),
    Next is Id + 1,
    nb_setarg(5, Search, Next),
    numbered(Ts, Search, Ids).

%   seek(+Agenda, +Search, +Depth, +Open, +Follow, -Steps, +Cost0, -Cost)
%
%   Depth counts the actions applied.  Search holds what the whole search
%   shares (search/11 in plan/4: counters, limits, the module).  Open holds
%   the ground compound tasks being decomposed (see open_push/3), each as
%   Task-Hash with Opened: Hash is the hash of the state it was decomposed
%   in and Opened the node count then; its end marker '$end'(_) is on the
%   agenda after its subtasks, and pops it.  Follow is `free`
%   (planning) or follow(Actions, Pending): the actions still to match and
%   how many primitive tasks the agenda holds.  Steps are the actions done,
%   or, when the decomposition is recorded, a(Id, Action) and m(Id, Task,
%   Method, ChildIds) in the order they were done.
%
%   When planning, a task met again, inside its own decomposition, in the
%   same state, is a loop and is not decomposed again.  When following a
%   plan no loop is cut, since a valid decomposition may go round one;
%   instead, as every primitive task of the agenda takes one of the actions,
%   an agenda with more of them than actions are left is a dead end.  That
%   bounds a left recursion by the plan's length.
%
%   The state is the store of midca/logic/pl/store.pl: an action changes it
%   with setarg/3, so that backtracking undoes it without a choice point,
%   and the frames of a deterministic stretch of search are reclaimed.

seek([], Search, Depth, _, Follow, [], Cost, Cost) :-
    (   Follow == free -> true
    ;   Follow = follow([], _) -> true
    ;   Follow = follow([Next|_], _), failed(Search, Depth, follow_longer(Next)), fail
    ),
    arg(6, Search, Goal),
    (   Goal == []
    ->  true
    ;   arg(9, Search, M),
        (   unmet(M, Goal, []) -> true
        ;   unmet(M, Goal, Unmet), failed(Search, Depth, goal(Unmet)), fail
        )
    ).
seek(['$end'(_)|Ts], Search, Depth, Open0, Follow, Steps, C0, C) :-
    !,
    open_pop(Open0, Open),
    seek(Ts, Search, Depth, Open, Follow, Steps, C0, C).
seek([t(Id, T, K)|Ts], Search, Depth, Open, Follow, Steps, C0, C) :-
    tick(Search),
    (   \+ \+ operator_head(T)
    ->  act(Id, T, Ts, Search, Depth, Open, Follow, Steps, C0, C)
    ;   Follow == free, over_objects(T)
    ->  store_hash(H),
        Key = T-H,
        (   open_get(Key, Open, Opened)
        ->  depends_on_open(Search, [Key-Opened]),
            failed(Search, Depth, loop(T)),
            fail
        ;   integer(K)
        ->  Node is (K * 0x9E3779B97F4A7C15 + H) /\ 0xffffffffffffff,
            arg(1, Search, Serial),
            (   dead(Node, Keys),
                still_open(Keys, Open, Refs)
            ->  depends_on_open(Search, Refs),
                failed(Search, Depth, dead_end(T)),
                fail
            ;   enter_node(Search, Outer),
                (   decompose(Id, T, Ts, Search, Depth, Open, Key, Follow, Steps, C0, C)
                ;   leave_dead(Search, Outer, Serial, Node),    % every decomposition failed
                    fail
                )
            )
        ;   decompose(Id, T, Ts, Search, Depth, Open, Key, Follow, Steps, C0, C)
        )
    ;   decompose(Id, T, Ts, Search, Depth, Open, none, Follow, Steps, C0, C)
    ).

%   open(Depth, Stack, Index): the open tasks, a stack of Key-Opened (the
%   end markers pop them in that order), innermost first.  A tail-recursive
%   task keeps every task above it open, so the stack may grow as long as
%   the plan: beyond 32 tasks a hash table indexes it by Key, so that the
%   loop check does not cost the stack's length (Index is none below 16,
%   where a list is the faster).  The table is changed with setarg/3, so
%   that backtracking restores it: index(Count, Buckets), each bucket the
%   list of the Key-Opened whose key hashes to it.

open_push(Key-Opened, open(D0, Stack, Index0), open(D, [Key-Opened|Stack], Index)) :-
    D is D0 + 1,
    (   Index0 \== none
    ->  Index = Index0,
        index_add(Index, Key-Opened)
    ;   D > 32
    ->  new_index([Key-Opened|Stack], Index)
    ;   Index = none
    ).

open_pop(open(D0, [Key-Opened|Stack], Index0), open(D, Stack, Index)) :-
    D is D0 - 1,
    (   Index0 == none -> Index = none
    ;   D < 16 -> Index = none
    ;   Index = Index0,
        index_del(Index, Key-Opened)
    ).

open_get(Key, open(_, Stack, Index), Opened) :-
    (   Index == none
    ->  memberchk(Key-Opened, Stack)
    ;   bucket(Index, Key, I),
        arg(2, Index, Buckets),
        arg(I, Buckets, B),
        memberchk(Key-Opened, B)
    ).

new_index(Pairs, Index) :-
    length(Pairs, N),
    Size is max(256, 4 * N),
    length(Empty, Size),
    maplist(=([]), Empty),
    Buckets =.. [b|Empty],
    Index = index(0, Buckets),
    maplist(index_add(Index), Pairs).

bucket(index(_, Buckets), T-H, I) :-
    term_hash(T, X),
    functor(Buckets, _, Size),
    I is ((X xor H) mod Size) + 1.

index_add(Index, Key-Opened) :-
    bucket(Index, Key, I),
    arg(2, Index, Buckets),
    arg(I, Buckets, B),
    setarg(I, Buckets, [Key-Opened|B]),
    arg(1, Index, N0),
    N is N0 + 1,
    setarg(1, Index, N),
    functor(Buckets, _, Size),
    (   N > 2 * Size                        % grow: the same pairs, four times the buckets
    ->  functor(Buckets, _, Size),
        findall(P, ( between(1, Size, J), arg(J, Buckets, BJ), member(P, BJ) ), Pairs),
        new_index(Pairs, index(_, Bigger)),
        setarg(2, Index, Bigger)
    ;   true
    ).

index_del(Index, Key-Opened) :-
    bucket(Index, Key, I),
    arg(2, Index, Buckets),
    arg(I, Buckets, B),
    selectchk(Key-Opened, B, B1),
    setarg(I, Buckets, B1),
    arg(1, Index, N0),
    N is N0 - 1,
    setarg(1, Index, N).

%   act(+Id, +Action, +Agenda, ...): apply a primitive task with its operator.

act(Id, T, Ts, Search, Depth, Open, Follow, Steps, C0, C) :-
    (   given_action(Search, Id, T), next_action(Follow, T, Follow1)
    ->  arg(9, Search, M),
        (   M:'$op'(T, Del, Add)
        ->  store_change(Del, Add, Removed, _),
            goal_still_reachable(M, Search, Depth, Removed, Ts),
            action_cost(Search, M, T, C0, C1),
            (   arg(11, Search, actions)
            ->  Steps = [T|Steps1]
            ;   Steps = [a(Id, T)|Steps1]
            ),
            D1 is Depth + 1,
            seek(Ts, Search, D1, Open, Follow1, Steps1, C1, C)
        ;   failed(Search, Depth, precondition(T)),
            fail
        )
    ;   failed(Search, Depth, follow(T, Follow)),
        fail
    ).

%   decompose(+Id, +Task, +Agenda, +Search, +Depth, +Open, +Key, ...): the
%   methods of Task, in order; Key is Task-Hash when Task is to be open
%   while its subtasks are done (see seek/8), else none.

decompose(Id, T, Ts, Search, Depth, Open, Key, Follow, Steps, C0, C) :-
    arg(9, Search, M),
    (   given_step(Search, Id, T, Name),
        method(M, T, Name, Subtasks)
    *-> room_for(Follow, Subtasks, Follow1, Search, Depth),
        (   Key == none
        ->  Open1 = Open,
            Rest = Ts
        ;   arg(1, Search, Opened),                  % when: see Dead ends
            open_push(Key-Opened, Open, Open1),
            agenda_key(Ts, RK),
            Rest = ['$end'(RK)|Ts]
        ),
        subtasks(Search, Id, Subtasks, Rest, Ts1, Ids),
        (   arg(11, Search, actions)
        ->  Steps1 = Steps
        ;   Steps = [m(Id, T, Name, Ids)|Steps1]
        ),
        seek(Ts1, Search, Depth, Open1, Follow1, Steps1, C0, C)
    ;   failed(Search, Depth, no_method(T, M)),
        fail
    ).

%   method(+M, +Task, ?Name, -Subtasks) is nondet.
%
%   The methods of Task in file order, as M:'$method'/3 gives them, but
%   with no choice point left for the methods after one whose precondition
%   held deterministically when none of them applies in this state: they
%   would fail when backtracked into, as the state is then the same, and
%   the choice point would keep every frame of the search below it alive
%   (a planner that decomposes deterministically would grow with its plan).
%   A later method whose precondition raises an error counts as applying.

method(M, T, Name, Subtasks) :-
    functor(T, F, A),
    method_names(F, A, Methods),
    (   nonvar(Name)
    ->  memberchk(Key-Name, Methods),
        M:'$method_key'(Key, T, Subtasks)
    ;   alternatives(Methods, M, T, Name, Subtasks)
    ).

alternatives([Key-N], M, T, N, Subtasks) :-
    !,
    M:'$method_key'(Key, T, Subtasks).
alternatives([Key-N|Ms], M, T, Name, Subtasks) :-
    copy_term(T, T0),                       % the task before the method binds it
    (   prolog_current_choice(Or),
        M:'$method_key'(Key, T, Subtasks),
        prolog_current_choice(After),
        (   After == Or,                    % the method has no other solution to give
            \+ later_applies(Ms, M, T0)
        ->  prolog_choice_attribute(Or, parent, Below),
            prolog_cut_to(Below)            % so the disjunction's choice point goes
        ;   true                            % (what came before it may be gone by now)
        ),
        Name = N
    ;   alternatives(Ms, M, T, Name, Subtasks)
    ).

later_applies(Ms, M, T) :-
    member(Key-_, Ms),
    catch(\+ \+ M:'$method_key'(Key, T, _), _, true),
    !.

%   method_names(?Name, ?Arity, ?Methods): the methods of the tasks
%   Name/Arity, in file order, each Key-Method with Key its method_key/3;
%   operator_head(?Head): Head is the head of an operator: a task that
%   unifies with one is primitive.  Both of the module planned in, set by
%   plan/4 from methods_/3 and operators_/2, which keep them for each
%   module planned in (its code fixes them) until it is unloaded.

:- thread_local method_names/3, operator_head/1, planning_in/1.
:- dynamic methods_/3, operators_/2.

remember_methods(M) :-
    (   planning_in(M)
    ->  true
    ;   retractall(planning_in(_)),
        retractall(method_names(_, _, _)),
        retractall(operator_head(_)),
        (   operators_(M, _)
        ->  true
        ;   module_methods(M)
        ),
        forall(methods_(M, F/A, Methods), assertz(method_names(F, A, Methods))),
        operators_(M, Heads),
        forall(member(H, Heads), assertz(operator_head(H))),
        assertz(planning_in(M))
    ).

module_methods(M) :-
    findall(F/A-(Key-Name),
            ( clause(M:'$method'(H, Name, _), _), functor(H, F, A), method_key(F/A, Name, Key) ),
            Pairs),
    forall(( member(F/A-_, Pairs), \+ methods_(M, F/A, _) ),
           ( findall(KN, member(F/A-KN, Pairs), Methods),
             assertz(methods_(M, F/A, Methods)) )),
    findall(H, clause(M:'$op'(H, _, _), _), Heads),
    assertz(operators_(M, Heads)).

:- multifile midca_load:unloading/1.
midca_load:unloading(M) :-
    retractall(methods_(M, _, _)),
    retractall(operators_(M, _)).

%   Dead ends.  When planning, a compound task whose every decomposition
%   failed is remembered with the state and the tasks after it: met again
%   there, by another path to the same state (two actions done in either
%   order), it is not searched again.  The key of an agenda is a hash of
%   its ground tasks from that one to the end (ids and end markers aside),
%   kept with each entry so that adding subtasks costs only theirs; `none`
%   where a task is not ground.  At most 4,000,000 dead ends are kept.
%
%   A failure may owe something to the path that led to the task: a loop
%   cut against a task decomposed before it (an open task outside its own
%   search).  Each open task is kept with the node count at which it was
%   opened, so such a cut is known; the dead end is remembered with the
%   open tasks it depended on, and it holds again only where they are all
%   open again (else the task is searched anew).  The second argument of
%   memo/2 collects the open tasks (Key-Opened) that the cuts and dead
%   ends met since the current node was entered depended on.

:- thread_local dead/2.

depends_on_open(Search, Refs) :-
    arg(8, Search, Memo),
    (   Memo == none
    ->  true
    ;   arg(2, Memo, Deps0),
        new_refs(Refs, Deps0, New),
        (   New == []
        ->  true                            % known already: nothing to copy
        ;   append(New, Deps0, Deps),
            nb_setarg(2, Memo, Deps)
        )
    ).

new_refs([], _, []).
new_refs([R|Rs], Known, New) :-
    (   memberchk(R, Known)
    ->  New = New1
    ;   New = [R|New1]
    ),
    new_refs(Rs, Known, New1).

still_open([], _, []).
still_open([Key|Keys], Open, [Key-Opened|Refs]) :-
    open_get(Key, Open, Opened),
    still_open(Keys, Open, Refs).

enter_node(Search, Outer) :-
    arg(8, Search, Memo),
    arg(2, Memo, Outer),
    nb_setarg(2, Memo, []).

%   leave_dead(+Search, +Outer, +Serial, +Node): the node entered at count
%   Serial failed; remember it with the open tasks from before it that its
%   search depended on, and hand those on to the nodes around it.

leave_dead(Search, Outer, Serial, Node) :-
    arg(8, Search, Memo),
    arg(2, Memo, Inner),
    findall(Key-Opened, ( member(Key-Opened, Inner), Opened < Serial ), Refs0),
    sort(Refs0, Refs),
    pairs_keys(Refs, Keys),
    arg(1, Memo, N),
    (   N < 4000000
    ->  assertz(dead(Node, Keys)),
        N1 is N + 1,
        nb_setarg(1, Memo, N1)
    ;   true
    ),
    new_refs(Refs, Outer, New),
    append(New, Outer, Deps),
    nb_setarg(2, Memo, Deps).

%   link_key(+Key0, +Task, -Key): the key of an agenda that is Task before an
%   agenda whose key is Key0.

link_key(K1, T, K) :-
    (   integer(K1), over_objects(T)
    ->  term_hash(T, X),
        K is ((K1 xor X) * 0x100000001B3) /\ 0xffffffffffffff
    ;   K = none
    ).

%   over_objects(+Task): every argument of Task is atomic, as an HDDL task's
%   objects are.  Only such tasks are checked for loops and remembered as
%   dead ends: a task that carries data (a list, an assoc, as procedural
%   methods pass from one step to the next) would cost its size to hash at
%   every node, and such methods seldom go round a loop.

over_objects(T) :-
    atom(T), !.
over_objects(T) :-
    compound(T),
    \+ ( arg(_, T, A), \+ atomic(A) ).

agenda_key([], 0).
agenda_key([t(_, _, K)|_], K).
agenda_key(['$end'(K)|_], K).

%   goal_still_reachable(+M, +Search, +Depth, +Removed, +Agenda): no atom of
%   the goal that the last action removed is out of reach of every task
%   left on the agenda.  What a task may add is over-approximated from the
%   domain's methods and operators (task_adds/3), so a dead end found here
%   is certain: the decomposition could only end with the goal unmet.

goal_still_reachable(M, Search, Depth, Removed, Agenda) :-
    arg(6, Search, Goal),
    (   Goal \== [],
        member(A, Removed),
        memberchk_eq(A, Goal),
        \+ ( member(t(_, T, _), Agenda), may_add(M, T, A) )
    ->  failed(Search, Depth, goal_lost(A)),
        fail
    ;   true
    ).

may_add(M, T, A) :-
    callable(T),
    functor(T, N, Ar),
    functor(G, N, Ar),
    \+ \+ ( task_adds(M, G, A0), G = T, A0 = A ).

%!  task_adds(+M, ?Task, ?Atom) is nondet.
%
%   Doing Task, in any of its decompositions, may add Atom.  Tabled, so a
%   recursive method is a fixpoint; a subtask's compound arguments are
%   generalised in the calls, so that the tables stay finite.

:- table task_adds/3.

task_adds(M, T, A) :-
    domain_action(M, operator, T, _, _, Add),
    member(A, Add).
task_adds(M, T, A) :-
    source(M, C, _, _, _),
    method_clause(C, T, _, _, Subs),
    is_list(Subs),
    member(S, Subs),
    callable(S),
    general_call(S, G),
    task_adds(M, G, A0),
    G = S,
    A0 = A.

general_call(S, G) :-
    S =.. [N|As],
    maplist([X, Y]>>( compound(X) -> true ; Y = X ), As, Bs),
    G =.. [N|Bs].

%   room_for(+Follow0, +M, +Subtasks, -Follow): the agenda, with Subtasks
%   added, still has no more primitive tasks than actions left to follow.

room_for(free, _, free, _, _).
room_for(follow(As, P0), Subtasks, follow(As, P), Search, Depth) :-
    aggregate_all(count, ( member(S, Subtasks), \+ \+ operator_head(S) ), N),
    P is P0 + N,
    length(As, Left),
    (   P =< Left
    ->  true
    ;   Total is Depth + Left,
        failed(Search, Depth, too_short(Total)),
        fail
    ).

next_action(free, _, free).
next_action(follow([A|As], P0), A, follow(As, P)) :-
    P is P0 - 1.

memberchk_eq(X, [Y|Ys]) :-
    (   X == Y -> true ; memberchk_eq(X, Ys) ).

%   unmet(+M, +Goal, -Unmet): the literals of Goal that do not hold now.

unmet(M, Goal, Unmet) :-
    exclude(holds(M), Goal, Unmet).

holds(M, not(A)) :- !, \+ M:A.
holds(M, A) :- M:A, !.

action_cost(Search, M, A, C0, C) :-
    (   arg(10, Search, true), M:cost(A, AC), number(AC) -> C is C0 + AC ; C is C0 + 1 ).

%   tick(+Search): count a node; every 1024 nodes compare with the deadline
%   (which the alarm of with_time_limit/3 enforces anyway, within a call of
%   the domain's too).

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
        ->  throw(midca_limit(time(Deadline), none))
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
failure_text(failure(Depth, goal(Unmet)), Reason) :-
    maplist(term_text, Unmet, Texts),
    atomic_list_concat(Texts, ', ', Text),
    format(string(Reason), "every decomposition tried ends with the goal unmet (after ~w actions: ~w)",
           [Depth, Text]).
failure_text(failure(Depth, dead_end(T)), Reason) :-
    term_text(T, TT),
    format(string(Reason), "task ~w fails, as it did when reached before in the same state with the same tasks after it (after ~w actions)",
           [TT, Depth]).
failure_text(failure(Depth, loop(T)), Reason) :-
    term_text(T, TT),
    format(string(Reason), "task ~w only leads back to itself after ~w actions (a loop, not decomposed again)",
           [TT, Depth]).
failure_text(failure(Depth, follow(T, Follow)), Reason) :-
    term_text(T, TT),
    (   Follow = follow([], _)
    ->  format(string(Reason), "every decomposition needs more actions than the plan's ~w (next: ~w)", [Depth, TT])
    ;   Follow = follow([A|_], _), term_text(A, AT),
        Step is Depth + 1,
        format(string(Reason), "step ~w, ~w, is no decomposition's next action (one would do ~w)", [Step, AT, TT])
    ).
failure_text(failure(_, tree_children(Parent, N, K)), Reason) :-
    format(string(Reason), "the decomposition gives step ~w ~w children where its method has ~w subtasks",
           [Parent, K, N]).
failure_text(failure(_, tree_task(Id, T, T0)), Reason) :-
    term_text(T, TT), term_text(T0, TT0),
    format(string(Reason), "the decomposition's step ~w decomposes ~w where the task there is ~w",
           [Id, TT0, TT]).
failure_text(failure(_, tree_missing(Id, T)), Reason) :-
    term_text(T, TT),
    format(string(Reason), "the decomposition has no step ~w (for task ~w)", [Id, TT]).
failure_text(failure(Depth, goal_lost(A)), Reason) :-
    term_text(A, AT),
    format(string(Reason), "every decomposition tried loses the goal's ~w for good (after ~w actions, no task left can add it)",
           [AT, Depth]).
failure_text(failure(_, too_short(N)), Reason) :-
    format(string(Reason), "every decomposition needs more actions than the plan's ~w", [N]).
failure_text(failure(Depth, follow_longer(A)), Reason) :-
    term_text(A, AT),
    Step is Depth + 1,
    format(string(Reason), "the tasks are done after ~w actions, but the plan goes on with step ~w, ~w",
           [Depth, Step, AT]).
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

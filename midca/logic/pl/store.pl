:- module(midca_store,
          [ with_store/3,                       % +Module, :Goal, +Keep
            with_store/4,                       % +Module, :Goal, +Keep, +Options
            store_change/4,                     % +Deletes, +Adds, -Removed, -Added
            store_apply/2,                      % +Deletes, +Adds
            store_hash/1                        % -Hash
          ]).
:- use_module(library(apply), [foldl/4, foldl/5, include/3, maplist/3]).
:- use_module(library(error), [must_be/2, permission_error/3, instantiation_error/1]).
:- use_module(library(lists), [append/2, append/3, member/2, reverse/2]).
:- use_module(library(option), [option/3]).
:- use_module(midca_pl(compile), [domain_action/6]).
:- use_module(midca_pl(state), [forget_state_text/1]).
:- set_prolog_flag(optimise, true).      % arithmetic compiled inline (this file only)

/** <module> A domain's changing facts in terms that backtracking restores

A planner that searches over a state kept as dynamic facts must undo each
action on backtracking: retract and assert back, from a choice point that
every action leaves.  Those choice points keep every frame of the search
alive, and the erased clauses pile up under them, so that even a call of a
0-arity fact slows down.  Here, while a goal runs (with_store/3), the facts
of the predicates that operators change live instead in Prolog terms that
are changed with setarg/3: backtracking restores them from the trail by
itself, and an action leaves no choice point.

The domain sees no difference: each such predicate gets a first clause
that answers from the store while one is open in the calling thread
(holds/2 and its kin), so preconditions and axioms call on(X, Y) as
before.  A fact is found through its first argument: each first argument
(an object) is given a slot once, in a dynamic table (hashed in C), and a
predicate keeps, per slot, the list of its facts with that first argument,
oldest first.  A call with the first argument unbound walks a log of the
predicate's facts in the order they were added, the order a dynamic
predicate answers in; the log is made when first asked for and dropped
when left unused.  The store also keeps the exclusive or of a 48-bit hash
of every fact, which a planner uses to know a state seen before.

setarg/3 is trailed, and the value it replaces kept, whenever a choice
point is younger than the term it changes.  So the store is made after the
last choice point before the goal, and it is changed only where no choice
point of its own is pending (never inside the condition of an
if-then-else): a search that leaves no choice point leaves no trail.

The module's own facts are not touched while the store is open (the
routing clauses hide them), so that other threads, and an error, leave
them as they were; when the goal succeeds and Keep is true they are made
the store's, in its order.

```
?- with_store(M, ( store_change([handempty], [holding(a)], R, A), M:holding(X) ), false).
R = [handempty], A = [holding(a)], X = a.
```
*/

%   The store of a thread is in the global variable '$midca_store', as
%   box('$store'(Hash, Module, Id, Slots, Seq, P1, ..., Pn)): Hash the hash of
%   the state; Slots the number of slots given so far (not restored by
%   backtracking, as '$key'/3 is not); Seq the number the next fact added
%   gets; Pi one term per predicate stored (the box: see new_store/5):
%
%     - f0(Name, Entry) for an atom: Entry is its entry, or none;
%     - f(Name, Arity, Id, Slots, Log, Use, Index) for a compound: Slots has as
%       argument I the entries of the facts whose first argument has slot
%       I, oldest first; Log is none or log(List, tail(Tail)), each entry
%       added since it was made (Tail unbound), the deleted ones marked; Use
%       is use(Changes, Size, Dead), counts kept across backtracking that
%       say when to compact or drop the log; Index is none or the index of
%       the second argument (by_second/3).
%
%   An entry is e(Fact, Alive, Seq, Hash, Ref): Alive is 1 until the fact
%   is deleted while a log holds it (0), Seq orders entries by when they
%   were added, Ref is the module's clause it came from (none for a fact
%   added since).

:- dynamic
    '$key'/3,                           % Key, StoreId, Slot
    '$stored'/4.                        % Name, Arity, Module, Argument of '$store'

:- meta_predicate with_store(+, 0, +), with_store(+, 0, +, +).

%!  with_store(+Module, :Goal, +Keep) is semidet.
%
%   Run Goal once with the facts of Module's changing predicates (those
%   some operator adds or deletes) in a store of this thread; when Goal
%   succeeds and Keep is true, make the store's facts Module's, else leave
%   Module's facts as they were.  Inside Goal, change them with
%   store_change/4 or store_apply/2, never assert/retract.  Other threads
%   see Module's facts as they were before Goal.  One store at a time is
%   open in a thread.
%
%   For a search over the state to leave nothing behind it, Goal should be
%   the search itself, not wrapped in an if-then-else (see above).
%
%   @error permission_error(open, store, Module) if a store is open already.

with_store(M, Goal, Keep) :-
    with_store(M, Goal, Keep, []).

%!  with_store(+Module, :Goal, +Keep, +Options) is semidet.
%
%   As with_store/3.  Options: hash(false) keeps no hash of the state
%   (store_hash/1 gives none), for a caller that never asks for it.

with_store(M, Goal, Keep, Options) :-
    must_be(boolean, Keep),
    option(hash(Hashed), Options, true),
    (   b_getval('$midca_store', box(S0)), functor(S0, '$store', _)
    ->  permission_error(open, store, M)
    ;   true
    ),
    flag('$midca_store_id', Id, Id + 1),
    routing(M, PIs, Clauses),
    setup_call_cleanup(foldl(route(M), Clauses, [], Refs),
                       once(( new_store(M, Id, PIs, Hashed, S), Goal, close_store(Keep, S) )),
                       unroute(Id, Refs)).

                 /*******************************
                 *            OPENING           *
                 *******************************/

%   changing_predicates(+M, -PIs): Name/Arity of every predicate an operator
%   of M adds or deletes, sorted; each is made dynamic.

changing_predicates(M, PIs) :-
    changing_(M, PIs0),
    !,
    PIs = PIs0.
changing_predicates(M, PIs) :-
    findall(N/A, ( domain_action(M, operator, _, _, Del, Add),
                   ( member(F, Del) ; member(F, Add) ),
                   callable(F),
                   functor(F, N, A) ),
            PIs0),
    sort(PIs0, PIs),
    forall(member(PI, PIs), catch(M:dynamic(PI), _, true)),
    assertz(changing_(M, PIs)).

%   changing_(Module, PIs): changing_predicates/2 of a module, which its
%   operators fix once it is loaded (forgotten when it is unloaded).
:- dynamic changing_/2.

:- multifile midca_load:unloading/1.
midca_load:unloading(M) :-
    retractall(changing_(M, _)),
    retractall(routing_(M, _, _)),
    retractall('$stored'(_, _, M, _)).

%   routing(+M, -PIs, -Clauses): PIs are M's changing predicates, and
%   Clauses the first clause each gets while a store is open, which answers
%   from the store of the calling thread while it is M's (else it falls
%   through to the module's own facts); the store keeps the I-th of them
%   as its argument I + 5.  Made once a module: each store asserts the
%   clauses and erases them when it closes, so that outside a store a call
%   costs no more than a dynamic fact's (a wrapper that stayed,
%   wrap_predicate/4, made every call of the state three times slower).

:- dynamic routing_/3.

routing(M, PIs, Clauses) :-
    routing_(M, PIs0, Clauses0),
    !,
    PIs = PIs0,
    Clauses = Clauses0.
routing(M, PIs, Clauses) :-
    with_mutex(midca_store_route,
               (   routing_(M, PIs, Clauses)
               ->  true
               ;   changing_predicates(M, PIs),
                   foldl(routing_clause(M), PIs, Clauses, 6, _),
                   assertz(routing_(M, PIs, Clauses))
               )).

routing_clause(M, N/A, (H :- b_getval('$midca_store', B), arg(1, B, St), arg(2, St, M), !,
                             arg(I, St, P), Call), I, I1) :-
    I1 is I + 1,
    assertz('$stored'(N, A, M, I)),
    functor(H, N, A),
    routed_call(A, H, P, Call).

route(M, Clause, Refs, [Ref|Refs]) :-
    asserta(M:Clause, Ref).

%   routed_call(+Arity, +Head, ?P, -Call): how the routing clause asks the store P
%   keeps the predicate in; for atoms and the commonest arities, without
%   making the goal a term, and with a bound first argument (the commonest
%   call of all) looked up right there.

routed_call(0, _, P, midca_store:holds0(P)) :- !.
routed_call(1, H, P, ( atomic(X)
                      -> arg(3, P, Id), arg(4, P, Slots), midca_store:'$key'(X, Id, Slot),
                         arg(Slot, Slots, L), L \== []
                      ;  midca_store:holds1(P, X)
                      )) :- !,
    arg(1, H, X).
routed_call(2, H, P, ( atomic(X)
                      -> arg(3, P, Id), arg(4, P, Slots), midca_store:'$key'(X, Id, Slot),
                         arg(Slot, Slots, L),
                         (   L = [E] -> arg(1, E, F), arg(2, F, Y) ; midca_store:second(L, Y) )
                      ;  midca_store:holds2(P, X, Y)
                      )) :- !,
    arg(1, H, X),
    arg(2, H, Y).
routed_call(_, H, P, midca_store:holds(P, H)).

%   unroute(+Id, +Refs): the module answers from its own facts again.

unroute(Id, Refs) :-
    forall(member(Ref, Refs), catch(erase(Ref), _, true)),
    retractall('$key'(_, Id, _)),
    no_store(Box),
    nb_setval('$midca_store', Box).

%   new_store(+M, +Id, +PIs, +Hashed, -S): the store of PIs, the current store of
%   this thread.  It is made here, inside once/1 of with_store/3, after
%   every choice point that comes before the goal, and after the global
%   variable is set: b_setval/2 freezes the stack below it, so that setarg/3
%   on a term made before it is always trailed.  The variable holds a box,
%   box(S), given S once S is made.

new_store(M, Id, PIs, Hashed, S) :-
    no_store(Box),
    b_setval('$midca_store', Box),
    maplist(stored_facts(M), PIs, Factss),
    length(PIs, NP),
    Arity is NP + 5,
    functor(S, '$store', Arity),
    setarg(2, S, M),
    setarg(3, S, Id),
    foldl(give_slots(Id), Factss, 0, NSlots),
    setarg(4, S, NSlots),
    Cap is NSlots + NSlots // 4 + 64,
    foldl(load_predicate(S, Id, Cap), PIs, Factss, 6-(0-0), _-(Seq-Hash)),
    ( Hashed == true -> setarg(1, S, Hash) ; setarg(1, S, none) ),
    setarg(5, S, Seq),
    setarg(1, Box, S).

%   no_store(-Box): the box of a thread with no store open: a routed call
%   falls through to the module's facts (no module is called none).  A
%   thread that never had a store gets it on its first routed call, from
%   the hook below: routed calls use b_getval/2, as nb_current/2 would
%   freeze the stack at each call (see new_store/5).

no_store(box(none(none, none))).

:- multifile user:exception/3.

user:exception(undefined_global_variable, '$midca_store', retry) :-
    no_store(Box),
    nb_setval('$midca_store', Box).

%   stored_facts(+M, +PI, -Facts): the facts of PI in M, as Fact-Ref, in
%   the order the module has them.

stored_facts(M, N/A, Facts) :-
    functor(H, N, A),
    findall(H-Ref, clause(M:H, true, Ref), Facts),
    (   member(F-_, Facts), \+ ground(F)
    ->  throw(error(instantiation_error, context(with_store/3, 'a fact of the state is not ground')))
    ;   true
    ).

give_slots(Id, Facts, N0, N) :-
    foldl(give_slot(Id), Facts, N0, N).

give_slot(Id, F-_, N0, N) :-
    (   compound(F)
    ->  arg(1, F, K),
        (   '$key'(K, Id, _)
        ->  N = N0
        ;   N is N0 + 1,
            assertz('$key'(K, Id, N))
        )
    ;   N = N0
    ).

load_predicate(S, Id, Cap, N/A, Facts, I-(Seq0-H0), I1-(Seq-H)) :-
    I1 is I + 1,
    foldl(entry(Id), Facts, Entries, Seq0-H0, Seq-H),
    (   A =:= 0
    ->  ( Entries = [E|_] -> true ; E = none ),
        setarg(I, S, f0(N, E))
    ;   empty_slots(Cap, Slots),
        reverse(Entries, Backwards),            % each put before the later ones
        foldl(slot_push(Id), Backwards, Slots, _),
        setarg(I, S, f(N, A, Id, Slots, none, use(0, 0, 0), none))
    ).

entry(Id, F-Ref, e(F, 1, Seq0, X, Ref), Seq0-H0, Seq-H) :-
    Seq is Seq0 + 1,
    (   compound(F) -> arg(1, F, K), '$key'(K, Id, Slot) ; Slot = 0 ),
    fact_hash(F, Slot, X),
    H is H0 xor X.

slot_push(Id, E, Slots, Slots) :-           % (setarg/3 in a fold: forall/2 would undo it)
    arg(1, E, F),
    arg(1, F, K),
    '$key'(K, Id, Slot),
    arg(Slot, Slots, L),
    setarg(Slot, Slots, [E|L]).

empty_slots(Cap, Slots) :-
    (   empty_slots_(Cap, Slots0)           % a clause's term comes back a fresh copy
    ->  Slots = Slots0
    ;   length(L, Cap),
        maplist(=([]), L),
        Slots =.. [slots|L],
        (   Cap =< 4096 -> assertz(empty_slots_(Cap, Slots)) ; true )
    ).

%   empty_slots_(Cap, Slots): slots(Cap times []), made once a size (a
%   small domain's store is opened for every plan: filling its slots one
%   by one was a tenth of opening it).
:- dynamic empty_slots_/2.

%   fact_hash(+Fact, +Slot, -X): 48 bits of hash, from two of term_hash/2's
%   24.  (Slot is not used: the slot of the first argument cancels out of
%   the exclusive or of two states that only swap objects, so it adds no
%   bits where they matter; one term_hash/2 alone, 24 bits, made the loop
%   check and the dead-end memo of a search of a million states take
%   different states for the same one.)

fact_hash(F, _, X) :-
    term_hash(F, A),
    term_hash(h(F), B),
    X is A << 24 \/ B.

                 /*******************************
                 *           ANSWERING          *
                 *******************************/

%   holds0(+P), holds1(+P, ?X), holds2(+P, ?X, ?Y), holds(+P, ?Goal): a call
%   of the predicate P stores holds in the store.  The routing clause of
%   the predicate calls the one for its arity.

holds0(f0(_, E)) :-
    E \== none.

holds1(P, X) :-
    (   atomic(X)                       % a fact p(X) at most: the slot says
    ->  arg(3, P, Id),
        '$key'(X, Id, Slot),
        arg(4, P, Slots),
        arg(Slot, Slots, L),
        L \== []
    ;   var(X)
    ->  log_list(P, List),
        log_first(List, X)
    ;   arg(1, P, N),
        G =.. [N, X],
        holds(P, G)
    ).

holds2(P, X, Y) :-
    (   atomic(X)
    ->  arg(3, P, Id),
        '$key'(X, Id, Slot),
        arg(4, P, Slots),
        arg(Slot, Slots, L),
        second(L, Y)
    ;   var(X)
    ->  (   ground(Y)
        ->  by_second(P, Y, L),
            firsts(L, X)
        ;   log_list(P, List),
            log_pair(List, X, Y)
        )
    ;   arg(1, P, N),
        G =.. [N, X, Y],
        holds(P, G)
    ).

firsts([E|Es], X) :-
    (   Es == []
    ->  arg(1, E, F), arg(1, F, X)
    ;   (   arg(1, E, F), arg(1, F, X)
        ;   firsts(Es, X)
        )
    ).

second([E|Es], Y) :-
    (   Es == []                        % one fact with this first argument
    ->  arg(1, E, F),
        arg(2, F, Y)
    ;   ground(Y)
    ->  member(E1, [E|Es]), arg(1, E1, F), arg(2, F, Y0), Y0 == Y, !
    ;   seconds(Es, E, Y)
    ).

seconds([], E, Y) :-
    arg(1, E, F),
    arg(2, F, Y).
seconds([E1|Es], E, Y) :-
    (   arg(1, E, F), arg(2, F, Y)
    ;   seconds(Es, E1, Y)
    ).

%   log_first(+Log, ?X), log_pair(+Log, ?X, ?Y): a live fact of the log,
%   p(X) or p(X, Y), without making the goal a term (as log_member/2).

log_first([E|T], X) :-
    (   nonvar(T)
    ->  (   arg(2, E, 1), arg(1, E, F), arg(1, F, X)
        ;   log_first(T, X)
        )
    ;   arg(2, E, 1), arg(1, E, F), arg(1, F, X)
    ).

log_pair([E|T], X, Y) :-
    (   nonvar(T)
    ->  (   arg(2, E, 1), arg(1, E, F), arg(1, F, X), arg(2, F, Y)
        ;   log_pair(T, X, Y)
        )
    ;   arg(2, E, 1), arg(1, E, F), arg(1, F, X), arg(2, F, Y)
    ).

holds(f0(_, E), _) :-
    E \== none.
holds(P, G) :-
    P = f(_, _, Id, Slots, _, _, _),
    arg(1, G, K),
    (   var(K)
    ->  (   arg(2, G, Y), ground(Y)
        ->  by_second(P, Y, L),
            member(E, L),
            arg(1, E, G)
        ;   scan(P, G)
        )
    ;   ground(K)
    ->  '$key'(K, Id, Slot),
        arg(Slot, Slots, L),
        (   L = [E]
        ->  arg(1, E, G)
        ;   ground(G)
        ->  entry_of(L, G, _)
        ;   key_member(L, G)
        )
    ;   scan(P, G)
    ).

key_member([E|Es], G) :-
    key_member(Es, E, G).

key_member([], E, G) :-
    arg(1, E, G).
key_member([E1|Es], E, G) :-
    (   arg(1, E, G)
    ;   key_member(Es, E1, G)
    ).

%   entry_of(+Entries, +Fact, -Entry): the entry of the ground Fact.

entry_of([E|Es], F, Entry) :-
    (   arg(1, E, F0), F0 == F
    ->  Entry = E
    ;   entry_of(Es, F, Entry)
    ).

%   scan(+P, ?G): walk P's log, made if need be.  Each walk counts as a use,
%   and compacts a log with more deleted entries than live ones.

scan(P, G) :-
    log_list(P, List),
    log_member(List, G).

%   log_list(+P, -List): the log of P, made if need be, compacted when it
%   holds more deleted entries than half the live ones; fails if empty.

log_list(P, List) :-
    arg(5, P, Log),
    arg(6, P, Use),
    (   Log = log(List0, _)
    ->  Use = use(C, Size, Dead),
        (   Dead > Size // 2 + 4            % a walk goes over no more than half again
        ->  compact(P, List)
        ;   List = List0
        ),
        (   C == 0 -> true ; nb_setarg(1, Use, 0) )
    ;   make_log(P, List)
    ),
    nonvar(List).

log_member([E|T], G) :-
    (   nonvar(T)
    ->  (   arg(2, E, 1),
            arg(1, E, G)
        ;   log_member(T, G)
        )
    ;   arg(2, E, 1),                       % the last entry: no choice point left
        arg(1, E, G)
    ).

make_log(P, List) :-
    arg(4, P, Slots),
    Slots =.. [_|Ls],
    append(Ls, Es),
    sort(3, @<, Es, Sorted),
    new_log(P, Sorted, List).

compact(P, List) :-
    arg(5, P, log(List0, _)),
    live_entries(List0, Live),
    new_log(P, Live, List).

live_entries(L, Live) :-
    (   var(L)
    ->  Live = []
    ;   L = [E|T],
        (   arg(2, E, 1) -> Live = [E|Live1] ; Live = Live1 ),
        live_entries(T, Live1)
    ).

new_log(P, Entries, List) :-
    append(Entries, Tail, List),
    setarg(5, P, log(List, tail(Tail))),
    length(Entries, Size),
    arg(6, P, Use),
    nb_setarg(2, Use, Size),
    nb_setarg(3, Use, 0).

                 /*******************************
                 *           CHANGING           *
                 *******************************/

%!  store_change(+Deletes, +Adds, -Removed, -Added) is det.
%
%   Apply a STRIPS effect, (S - Deletes) + Adds, to the store open in this
%   thread; Removed and Added are the facts it really removed and added (a
%   fact deleted that is not there removes nothing, one added that is there
%   adds nothing; a delete that is not ground removes the first fact that
%   unifies, as retract/1 would).  Backtracking undoes it.

store_change(Del, Add, Removed, Added) :-
    b_getval('$midca_store', box(S)),
    arg(1, S, H0),
    arg(5, S, Seq0),
    deletes(Del, S, Removed, H0, H1),
    adds(Add, S, Added, Seq0, Seq, H1, H),
    setarg(1, S, H),
    setarg(5, S, Seq).

%!  store_apply(+Deletes, +Adds) is det.
%
%   As store_change/4, without saying what changed.

store_apply(Del, Add) :-
    store_change(Del, Add, _, _).

%!  store_hash(-Hash) is det.
%
%   Hash identifies the state of the store open in this thread: the
%   exclusive or of its facts' 48-bit hashes (none if it keeps none).

store_hash(H) :-
    b_getval('$midca_store', box(S)),
    arg(1, S, H).

%   Each change is found first (in a condition, changing nothing), then made
%   (committed): see the module's comment.  The commonest case, a fact alone
%   with its first argument (an object), goes the shortest way.  Hash is
%   none in a store that keeps no hash (with_store/4).

deletes([], _, [], H, H).
deletes([D|Ds], S, Rs, H0, H) :-
    stored(S, D, P, Id),
    (   compound(D),
        arg(1, D, K), atomic(K),
        '$key'(K, Id, Slot),
        arg(4, P, Slots),
        arg(Slot, Slots, [E]),
        arg(1, E, F), F == D
    ->  setarg(Slot, Slots, []),
        arg(5, P, Log),
        (   Log == none -> true ; unlog(P, E) ),
        arg(7, P, Ix),
        (   Ix == none -> true ; unindex(P, Id, Ix, E) ),
        arg(4, E, X),
        Rs = [D|Rs1],
        rehash(H0, X, H1)
    ;   found(P, D, Where)
    ->  unfact(P, P, Where, X),
        Rs = [D|Rs1],
        rehash(H0, X, H1)
    ;   Rs = Rs1,
        H1 = H0
    ),
    deletes(Ds, S, Rs1, H1, H).

adds([], _, [], Seq, Seq, H, H).
adds([A|As], S, Rs, Seq0, Seq, H0, H) :-
    (   ground(A) -> true ; instantiation_error(A) ),
    stored(S, A, P, Id),
    (   compound(A),
        arg(1, A, K), atomic(K),
        '$key'(K, Id, Slot),
        arg(4, P, Slots),
        arg(Slot, Slots, [])
    ->  new_entry(H0, A, Slot, Seq0, E, X),
        setarg(Slot, Slots, [E]),
        arg(5, P, Log),
        (   Log == none -> true ; log(P, Log, E) ),
        arg(7, P, Ix),
        (   Ix == none -> true ; index(P, Id, Ix, E) ),
        Rs = [A|Rs1],
        Seq1 is Seq0 + 1,
        rehash(H0, X, H1)
    ;   place(P, S, A, Where)
    ->  put(P, P, Where, A, H0, Seq0, X),
        Rs = [A|Rs1],
        Seq1 is Seq0 + 1,
        rehash(H0, X, H1)
    ;   Rs = Rs1,                           % there already
        Seq1 = Seq0,
        H1 = H0
    ),
    adds(As, S, Rs1, Seq1, Seq, H1, H).

rehash(H0, X, H) :-
    (   H0 == none -> H = none ; H is H0 xor X ).

new_entry(H0, F, Slot, Seq, e(F, 1, Seq, X, none), X) :-
    (   H0 == none -> X = 0 ; fact_hash(F, Slot, X) ).

%   stored(+S, +Fact, -P, -Id): the term of S that stores Fact's predicate.

stored(S, F, P, Id) :-
    functor(F, N, A),
    arg(3, S, Id),
    arg(2, S, M),
    (   '$stored'(N, A, M, I)
    ->  arg(I, S, P)
    ;   permission_error(modify, static_state, M:N/A)   % no operator changes it
    ).

%   found(+P, ?Fact, -Where): Fact is there (bound to the first that unifies
%   when it is not ground): Where says how to delete it.

found(f0(_, E), _, E) :-
    E \== none.
found(f(_, _, Id, Slots, _, _, _), F, in(Slot, L, E)) :-
    arg(1, F, K),
    '$key'(K, Id, Slot),
    arg(Slot, Slots, L),
    (   ground(F)
    ->  entry_of(L, F, E)
    ;   member(E, L), arg(1, E, F)
    ->  true
    ).

unfact(f0(_, _), P, E, X) :-
    arg(4, E, X),
    setarg(2, P, none).
unfact(f(_, _, Id, Slots, Log, _, Ix), P, in(Slot, L, E), X) :-
    arg(4, E, X),
    without(L, E, L1),
    setarg(Slot, Slots, L1),
    (   Log == none -> true ; unlog(P, E) ),
    (   Ix == none -> true ; unindex(P, Id, Ix, E) ).

%   unlog(+P, +E): the log of P holds E, deleted.

unlog(P, E) :-
    setarg(2, E, 0),
    arg(6, P, Use),
    arg(3, Use, Dead), Dead1 is Dead + 1, nb_setarg(3, Use, Dead1),
    log_changed(P, Use).

%   log(+P, +Log, +E): add E at the end of P's log.

log(P, Log, E) :-
    Log = log(_, tail(Tail)),
    Tail = [E|Tail1],
    setarg(2, Log, tail(Tail1)),            % (a variable given to setarg/3 shares its cell)
    arg(6, P, Use),
    log_changed(P, Use).

without([E|Es], X, L) :-
    (   E == X -> L = Es ; L = [E|L1], without(Es, X, L1) ).

%   place(+P, +S, +Fact, -Where): Fact is not there; Where says where it
%   goes.  A new first argument gets its slot here (the table of slots only
%   grows, backtracking or not).

place(f0(_, E), _, _, f0) :-
    E == none.
place(f(_, _, Id, Slots, _, _, _), S, F, in(Slot, L)) :-
    arg(1, F, K),
    slot(K, Id, S, Slot),
    (   arg(Slot, Slots, L)
    ->  \+ ( member(E, L), arg(1, E, F0), F0 == F )
    ;   L = []                              % beyond the slots: grown by put/6
    ).

put(f0(_, _), P, f0, F, H0, Seq, X) :-
    new_entry(H0, F, 0, Seq, E, X),
    setarg(2, P, E).
put(f(_, _, Id, Slots0, Log, _, Ix), P, in(Slot, L), F, H0, Seq, X) :-
    new_entry(H0, F, Slot, Seq, E, X),
    (   arg(Slot, Slots0, _)
    ->  Slots = Slots0
    ;   grow(P, 4, Slot, Slots)
    ),
    append(L, [E], L1),
    setarg(Slot, Slots, L1),
    (   Log == none -> true ; log(P, Log, E) ),
    (   Ix == none -> true ; index(P, Id, Ix, E) ).

slot(K, Id, S, Slot) :-
    (   '$key'(K, Id, Slot0)
    ->  Slot = Slot0
    ;   arg(4, S, N),
        Slot is N + 1,
        nb_setarg(4, S, Slot),
        assertz('$key'(K, Id, Slot))
    ).

grow(T, Arg, Slot, Slots) :-               % the slots of argument Arg of T, longer
    arg(Arg, T, Slots0),
    Slots0 =.. [_|Old],
    length(Old, N),
    Extra is max(N, Slot - N) + 64,
    length(New, Extra),
    maplist(=([]), New),
    append(Old, New, All),
    Slots =.. [slots|All],
    setarg(Arg, T, Slots).

%   log_changed(+P, +Use): a log changed since it was last walked more
%   times than it has entries is not worth keeping up: drop it (a walk
%   makes it again).

log_changed(P, Use) :-
    arg(1, Use, C0),
    C is C0 + 1,
    nb_setarg(1, Use, C),
    arg(2, Use, Size),
    (   C > 2 * Size + 64
    ->  nb_setarg(1, Use, 0),
        setarg(5, P, none)
    ;   true
    ).

%   The second argument's index of a predicate of arity 2 or more, for calls
%   with the first argument unbound and the second bound (the at(T, kitchen)
%   of a domain that generates and tests): ix(Slots, Use), Slots as a
%   predicate's but by the slot of the second argument, Use use(Changes,
%   Size) as a log's, to drop it when the changes it takes outnumber its
%   uses.  Made on the first such call.

by_second(P, Y, L) :-
    arg(3, P, Id),
    arg(7, P, Ix0),
    (   Ix0 == none
    ->  make_index(P, Id, Ix)
    ;   Ix = Ix0,
        arg(2, Ix, Use),
        (   arg(1, Use, 0) -> true ; nb_setarg(1, Use, 0) )
    ),
    '$key'(Y, Id, Slot),
    arg(1, Ix, Slots),
    arg(Slot, Slots, L),
    L \== [].

make_index(P, Id, Ix) :-
    b_getval('$midca_store', box(S)),
    arg(4, S, N),
    Cap is N + N // 4 + 64,
    empty_slots(Cap, Slots),
    Ix = ix(Slots, use(0, Size)),
    setarg(7, P, Ix),
    live(P, Live),
    sort(3, @<, Live, Sorted),
    length(Sorted, Size),
    foldl(index_entry(S, Id, Ix), Sorted, _, _).

index_entry(S, Id, Ix, E, _, _) :-
    arg(1, E, F),
    arg(2, F, Y),
    (   ground(Y)
    ->  slot(Y, Id, S, Slot),
        arg(1, Ix, Slots0),
        (   arg(Slot, Slots0, L) -> Slots = Slots0 ; grow(Ix, 1, Slot, Slots), L = [] ),
        append(L, [E], L1),
        setarg(Slot, Slots, L1)
    ;   true                                % never found by a ground second argument
    ).

%   index(+P, +Id, +Ix, +E), unindex(+P, +Id, +Ix, +E): E was added,
%   deleted; an index changed more times than it has entries since its last
%   use is dropped.

index(P, Id, Ix, E) :-
    b_getval('$midca_store', box(S)),
    index_entry(S, Id, Ix, E, _, _),
    index_changed(P, Ix).

unindex(P, Id, Ix, E) :-
    arg(1, E, F),
    arg(2, F, Y),
    (   ground(Y), '$key'(Y, Id, Slot)
    ->  arg(1, Ix, Slots),
        arg(Slot, Slots, L),
        without(L, E, L1),
        setarg(Slot, Slots, L1)
    ;   true
    ),
    index_changed(P, Ix).

index_changed(P, Ix) :-
    arg(2, Ix, Use),
    arg(1, Use, C0),
    C is C0 + 1,
    nb_setarg(1, Use, C),
    arg(2, Use, Size),
    (   C > 2 * Size + 64
    ->  setarg(7, P, none)
    ;   true
    ).

                 /*******************************
                 *            CLOSING           *
                 *******************************/

%   close_store(+Keep, +S): with Keep true, make the module's facts the
%   store's: erase those gone or moved, add those added, oldest first.

close_store(false, _).
close_store(true, S) :-
    arg(2, S, M),
    functor(S, _, Arity),
    numlist(6, Arity, Is),
    foldl(sync(S, M), Is, []-0, New-Erased),
    (   New == [], Erased =:= 0
    ->  true
    ;   forget_state_text(M)
    ),
    sort(3, @<, New, Sorted),
    forall(member(E, Sorted), ( arg(1, E, F), assertz(M:F) )).

%   sync(+S, +M, +I, +New0-Erased0, -New-Erased): erase the module's facts
%   of predicate I that the store does not hold as they are (counted in
%   Erased); New gets the entries added since the store was opened.

sync(S, M, I, New0-Erased0, New-Erased) :-
    arg(I, S, P),
    pred_head(P, H),
    findall(H-Ref, clause(M:H, true, Ref), Facts),
    foldl(erase_gone(P), Facts, Erased0, Erased),
    live(P, Live),
    include(added_since, Live, Added),
    append(Added, New0, New).

pred_head(f0(N, _), N).
pred_head(f(N, A, _, _, _, _, _), H) :-
    functor(H, N, A).

erase_gone(P, F-Ref, N0, N) :-
    (   kept(P, F, Ref)
    ->  N = N0
    ;   erase(Ref),
        N is N0 + 1
    ).

%   kept(+P, +Fact, +Ref): the store holds Fact as the module's clause Ref.

kept(f0(_, E), _, Ref) :-
    E \== none,
    arg(5, E, Ref0),
    Ref0 == Ref.
kept(f(_, _, Id, Slots, _, _, _), F, Ref) :-
    arg(1, F, K),
    '$key'(K, Id, Slot),
    arg(Slot, Slots, L),
    member(E, L),
    arg(5, E, Ref0),
    Ref0 == Ref,
    !.

added_since(E) :-
    arg(5, E, none).

live(f0(_, E), Live) :-
    ( E == none -> Live = [] ; Live = [E] ).
live(f(_, _, _, Slots, _, _, _), Live) :-
    Slots =.. [_|Ls],
    append(Ls, Live).

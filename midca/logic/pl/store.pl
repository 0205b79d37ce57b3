:- module(midca_store,
          [ with_store/3,                       % +Module, :Goal, +Keep
            store_change/4,                     % +Deletes, +Adds, -Removed, -Added
            store_apply/2,                      % +Deletes, +Adds
            store_hash/1                        % -Hash
          ]).
:- use_module(library(apply), [foldl/4, foldl/5, maplist/2, maplist/3]).
:- use_module(library(error), [must_be/2, permission_error/3, instantiation_error/1]).
:- use_module(library(lists), [append/2, append/3, member/2, reverse/2]).
:- use_module(midca_pl(compile), [domain_action/6]).
:- use_module(midca_pl(state), [forget_state_text/1]).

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
(routed/3), so preconditions and axioms call on(X, Y) as before.  A fact
is found through its first argument: each first argument (an object) is
given a slot once, in a dynamic table (hashed in C), and a predicate
keeps, per slot, the list of its facts with that first argument, oldest
first.  A call with the first argument unbound walks a log of the
predicate's facts in the order they were added, the order a dynamic
predicate would answer in; the log is made when first asked for and
dropped when left unused.  The store also keeps the exclusive or of a
48-bit hash of every fact, which a planner uses to know a state seen
before.

The module's own facts are not touched while the store is open (the
routing clauses hide them), so that other threads, and an error, leave
them as they were; when the goal succeeds and Keep is true they are made
the store's, in its order.

```
?- with_store(M, ( store_change([handempty], [holding(a)], R, A), M:holding(X) ), false).
R = [handempty], A = [holding(a)], X = a.
```
*/

%   The store of a thread is the global variable '$midca_store':
%   '$store'(Now, Module, Id, Slots, Routes, P1, ..., Pn).  Now is
%   now(Hash, Seq): the hash of the state and the number the next fact added
%   gets; Slots the number of slots given so far (not restored by
%   backtracking, as '$key'/3 is not); Routes the routing clauses; Pi one
%   term per predicate stored:
%
%     - f0(Name, Entry, Initial) for an atom: Entry is its entry or none;
%     - f(Name, Arity, Id, Slots, Log, Use, Initial) for a compound: Slots
%       has as argument I the entries of the facts whose first argument has
%       slot I, oldest first; Log is none or log(List, tail(Tail)), each entry
%       added since it was made (Tail unbound), deleted ones marked; Use is
%       use(Changes, Size, Dead), counts kept across backtracking that say
%       when to compact or drop the log.
%
%   Initial lists the entries the store was opened with.  An entry is
%   e(Fact, Alive, Seq, Hash, Ref): Alive is 1 until the fact is deleted
%   while a log holds it (0), Seq orders entries by when they were added,
%   Ref is the module's clause it came from (none for a fact added since).

:- dynamic
    '$key'/3,                           % Key, StoreId, Slot
    '$stored'/4.                        % Name, Arity, StoreId, Argument of '$store'

:- meta_predicate with_store(+, 0, +).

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
%   @error permission_error(open, store, Module) if a store is open already.

with_store(M, Goal, Keep) :-
    must_be(boolean, Keep),
    (   nb_current('$midca_store', _)
    ->  permission_error(open, store, M)
    ;   true
    ),
    setup_call_cleanup(open_store(M, S),
                       once(( Goal, close_store(Keep, S) )),
                       unroute(S)).

                 /*******************************
                 *            OPENING           *
                 *******************************/

open_store(M, S) :-
    flag('$midca_store_id', Id, Id + 1),
    changing_predicates(M, PIs),
    maplist(stored_facts(M), PIs, Factss),
    length(PIs, NP),
    Arity is NP + 5,
    functor(S, '$store', Arity),
    setarg(2, S, M),
    setarg(3, S, Id),
    setarg(5, S, []),
    foldl(give_slots(Id), Factss, 0, NSlots),
    setarg(4, S, NSlots),
    Cap is NSlots + NSlots // 4 + 64,
    foldl(load_predicate(S, Id, Cap), PIs, Factss, 6-(0-0), _-(Seq-Hash)),
    setarg(1, S, now(Hash, Seq)),
    foldl(route(M, S), PIs, 6, _),
    b_setval('$midca_store', S).

%   changing_predicates(+M, -PIs): Name/Arity of every predicate an operator
%   of M adds or deletes, sorted; each is made dynamic.

changing_predicates(M, PIs) :-
    findall(N/A, ( domain_action(M, operator, _, _, Del, Add),
                   ( member(F, Del) ; member(F, Add) ),
                   callable(F),
                   functor(F, N, A) ),
            PIs0),
    sort(PIs0, PIs),
    forall(member(PI, PIs), catch(M:dynamic(PI), _, true)).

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
    assertz('$stored'(N, A, Id, I)),
    foldl(entry, Facts, Entries, Seq0-H0, Seq-H),
    (   A =:= 0
    ->  ( Entries = [E|_] -> true ; E = none ),
        setarg(I, S, f0(N, E, E))
    ;   empty_slots(Cap, Slots),
        reverse(Entries, Backwards),           % each put before the later ones
        maplist(slot_push(Id, Slots), Backwards),   % (setarg/3: no forall/2)
        setarg(I, S, f(N, A, Id, Slots, none, use(0, 0, 0), Entries))
    ).

entry(F-Ref, e(F, 1, Seq0, X, Ref), Seq0-H0, Seq-H) :-
    Seq is Seq0 + 1,
    fact_hash(F, X),
    H is H0 xor X.

slot_push(Id, Slots, E) :-
    arg(1, E, F),
    arg(1, F, K),
    '$key'(K, Id, Slot),
    arg(Slot, Slots, L),
    setarg(Slot, Slots, [E|L]).

empty_slots(Cap, Slots) :-
    length(L, Cap),
    maplist(=([]), L),
    Slots =.. [slots|L].

%   fact_hash(+Fact, -X): 48 bits of hash, from two of term_hash/2's 24.

fact_hash(F, X) :-
    term_hash(F, A),
    term_hash(h(F), B),
    X is A << 24 \/ B.

%   route(+M, +S, +PI, +I0, -I): give PI a first clause that answers from the
%   store of the calling thread, if it is M's (else it falls through to the
%   module's own facts).

route(M, S, N/A, I, I1) :-
    I1 is I + 1,
    functor(H, N, A),
    asserta(M:(H :- nb_current('$midca_store', St), arg(2, St, M), !, midca_store:routed(St, I, H)), Ref),
    arg(5, S, Refs),
    setarg(5, S, [Ref|Refs]).

%   unroute(+S): the module answers from its own facts again.

unroute(S) :-
    arg(5, S, Refs),
    forall(member(Ref, Refs), catch(erase(Ref), _, true)),
    arg(3, S, Id),
    retractall('$key'(_, Id, _)),
    retractall('$stored'(_, _, Id, _)),
    nb_delete('$midca_store').

                 /*******************************
                 *           ANSWERING          *
                 *******************************/

%   routed(+S, +I, ?Goal): Goal, a call of the predicate stored as argument
%   I of S, holds in the store.

routed(S, I, G) :-
    arg(I, S, P),
    holds(P, G).

holds(f0(_, E, _), _) :-
    E \== none.
holds(P, G) :-
    P = f(_, _, Id, Slots, _, _, _),
    arg(1, G, K),
    (   var(K)
    ->  scan(P, G)
    ;   ground(K)
    ->  '$key'(K, Id, Slot),
        arg(Slot, Slots, L),
        (   L = [E]                     % one fact with this first argument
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
    arg(5, P, Log),
    arg(6, P, Use),
    (   Log = log(List0, _)
    ->  Use = use(_, Size, Dead),
        (   Dead > Size + 32
        ->  compact(P, List)
        ;   List = List0
        )
    ;   make_log(P, List)
    ),
    nb_setarg(1, Use, 0),
    log_member(List, G).

log_member(L, G) :-
    nonvar(L),
    L = [E|T],
    (   arg(2, E, 1),
        arg(1, E, G)
    ;   log_member(T, G)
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
%   adds nothing).  Backtracking undoes it.

store_change(Del, Add, Removed, Added) :-
    b_getval('$midca_store', S),
    arg(1, S, now(H0, Seq0)),
    deletes(Del, S, Removed, H0, H1),
    adds(Add, S, Added, Seq0, Seq, H1, H),
    setarg(1, S, now(H, Seq)).

%!  store_apply(+Deletes, +Adds) is det.
%
%   As store_change/4, without saying what changed.

store_apply(Del, Add) :-
    store_change(Del, Add, _, _).

%!  store_hash(-Hash) is det.
%
%   Hash identifies the state of the store open in this thread: the
%   exclusive or of its facts' 48-bit hashes.

store_hash(H) :-
    b_getval('$midca_store', S),
    arg(1, S, now(H, _)).

deletes([], _, [], H, H).
deletes([D|Ds], S, Rs, H0, H) :-
    stored(S, D, P),
    (   \+ ground(D)                    % as retract/1: the first fact that unifies
    ->  (   holds(P, D) -> delete(P, D, X) ; fail )
    ;   delete(P, D, X)
    ),
    !,
    Rs = [D|Rs1],
    H1 is H0 xor X,
    deletes(Ds, S, Rs1, H1, H).
deletes([_|Ds], S, Rs, H0, H) :-
    deletes(Ds, S, Rs, H0, H).

adds([], _, [], Seq, Seq, H, H).
adds([A|As], S, Rs, Seq0, Seq, H0, H) :-
    (   ground(A) -> true ; instantiation_error(A) ),
    stored(S, A, P),
    (   holds(P, A)
    ->  Rs = Rs1, Seq1 = Seq0, H1 = H0
    ;   Rs = [A|Rs1],
        Seq1 is Seq0 + 1,
        fact_hash(A, X),
        H1 is H0 xor X,
        add(P, S, e(A, 1, Seq0, X, none))
    ),
    adds(As, S, Rs1, Seq1, Seq, H1, H).

%   stored(+S, +Fact, -P): the term of S that stores Fact's predicate.

stored(S, F, P) :-
    functor(F, N, A),
    arg(3, S, Id),
    (   '$stored'(N, A, Id, I)
    ->  arg(I, S, P)
    ;   arg(2, S, M),
        permission_error(modify, static_state, M:N/A)   % no operator changes it
    ).

%   delete(+P, +Fact, -Hash): remove the ground Fact, there; Hash is its.

delete(P, _, X) :-
    P = f0(_, E, _),
    !,
    E \== none,
    arg(4, E, X),
    setarg(2, P, none).
delete(P, F, X) :-
    P = f(_, _, Id, Slots, Log, Use, _),
    arg(1, F, K),
    '$key'(K, Id, Slot),
    arg(Slot, Slots, L),
    entry_of(L, F, E),
    arg(4, E, X),
    without(L, E, L1),
    setarg(Slot, Slots, L1),
    (   Log == none
    ->  true
    ;   setarg(2, E, 0),
        arg(3, Use, Dead), Dead1 is Dead + 1, nb_setarg(3, Use, Dead1),
        log_changed(P, Use)
    ).

without([E|Es], X, L) :-
    (   E == X -> L = Es ; L = [E|L1], without(Es, X, L1) ).

%   add(+P, +S, +Entry): add Entry's fact, not there.

add(P, _, E) :-
    P = f0(_, _, _),
    !,
    setarg(2, P, E).
add(P, S, E) :-
    P = f(_, _, Id, _, Log, Use, _),
    arg(1, E, F),
    arg(1, F, K),
    slot(K, Id, S, Slot),
    arg(4, P, Slots0),
    (   arg(Slot, Slots0, L)
    ->  Slots = Slots0
    ;   grow(P, Slot, Slots),
        L = []
    ),
    append(L, [E], L1),
    setarg(Slot, Slots, L1),
    (   Log == none
    ->  true
    ;   Log = log(_, tail(Tail)),
        Tail = [E|Tail1],
        setarg(2, Log, tail(Tail1)),        % (a variable given to setarg/3 shares its cell)
        log_changed(P, Use)
    ).

slot(K, Id, S, Slot) :-
    (   '$key'(K, Id, Slot0)
    ->  Slot = Slot0
    ;   arg(4, S, N),
        Slot is N + 1,
        nb_setarg(4, S, Slot),
        assertz('$key'(K, Id, Slot))
    ).

grow(P, Slot, Slots) :-
    arg(4, P, Slots0),
    Slots0 =.. [_|Old],
    length(Old, N),
    Extra is max(N, Slot - N) + 64,
    length(New, Extra),
    maplist(=([]), New),
    append(Old, New, All),
    Slots =.. [slots|All],
    setarg(4, P, Slots).

%   log_changed(+P, +Use): a log changed since it was last walked more
%   times than it has entries is not worth keeping up: drop it (a walk
%   makes it again).

log_changed(P, Use) :-
    arg(1, Use, C0),
    C is C0 + 1,
    nb_setarg(1, Use, C),
    arg(2, Use, Size),
    (   C > 2 * Size + 64
    ->  setarg(5, P, none),
        nb_setarg(1, Use, 0)
    ;   true
    ).

                 /*******************************
                 *            CLOSING           *
                 *******************************/

%   close_store(+Keep, +S): with Keep true, make the module's facts the
%   store's: erase those deleted, add those added, oldest first.

close_store(false, _).
close_store(true, S) :-
    arg(2, S, M),
    functor(S, _, Arity),
    numlist(6, Arity, Is),
    foldl(sync(S), Is, []-0, New-Erased),
    (   New == [], Erased =:= 0
    ->  true
    ;   forget_state_text(M)
    ),
    sort(3, @<, New, Sorted),
    forall(member(E, Sorted), ( arg(1, E, F), assertz(M:F) )).

%   sync(+S, +I, +New0-Erased0, -New-Erased): erase the initial facts of
%   predicate I that are gone (counted in Erased); New has the live entries
%   added since the store was opened.

sync(S, I, New0-Erased0, New-Erased) :-
    arg(I, S, P),
    live(P, Live),
    maplist(keep, Live),
    initial(P, Initial),
    foldl(erase_gone, Initial, Erased0, Erased),
    foldl(new_entry, Live, New0, New).

keep(E) :-
    setarg(2, E, keep).

erase_gone(E, N0, N) :-
    (   arg(2, E, keep)
    ->  N = N0
    ;   arg(5, E, Ref),
        erase(Ref),
        N is N0 + 1
    ).

new_entry(E, New0, New) :-
    (   arg(5, E, none) -> New = [E|New0] ; New = New0 ).

live(f0(_, E, _), Live) :-
    ( E == none -> Live = [] ; Live = [E] ).
live(f(_, _, _, Slots, _, _, _), Live) :-
    Slots =.. [_|Ls],
    append(Ls, Live).

initial(f0(_, _, E), Initial) :-
    ( E == none -> Initial = [] ; Initial = [E] ).
initial(f(_, _, _, _, _, _, Initial), Initial).

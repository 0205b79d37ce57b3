:- module(midca_state,
          [                                     % Declarations
            fluent/2,                           % ?Module, ?Name/Arity
            declare_state/1,                    % +Module
            known_predicates/2,                 % +Module, -Text
            kb_untyped/2,                       % +Module, -Missing
                                                % The state and the goal
            kb_set_state/3,                     % +Module, +Atoms, -Errors
            kb_set_state/4,                     % +Module, +Text, +Count, -Errors
            kb_check_atoms/3,                   % +Module, +Literals, -Errors
            kb_state/2,                         % +Module, -Atoms
            kb_set_goal/3,                      % +Module, +Goal, -Errors
            kb_set_goal/4,                      % +Module, +Text, +Count, -Errors
            kb_stacks/3,                        % +Module, +State, -Stacks
            kb_picture/4,                       % +Module, +State, -Lines, -Rest
                                                % Changing the state
            change/3,                           % +Module, +Deletes, +Adds
            change/5,                           % +Module, +Deletes, +Adds, -Removed, -Added
            apply_effects/3,                    % +Module, +Deletes, +Adds
            clear_state/1,                      % +Module
            forget_state_text/1,                % +Module
            forget_state/1                      % +Module
          ]).
:- use_module(library(apply), [maplist/3, exclude/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2, append/3]).
:- use_module(midca_pl(util), [term_text/2, terms_texts/2, text_term/2, pi_list/2, message_text/2, release_stacks/0]).
:- use_module(midca_pl(limits), [call_rule/3]).

/** <module> A domain's state: the facts of its declared predicates

The state of the world is held as dynamic facts of the domain's declared
predicates (predicate/1, and the types of type/1) inside the domain's
module: preconditions are then plain Prolog goals and axioms plain Prolog
clauses over the state.  Atoms come from Python as text (or as terms) and
are checked against the declarations before they become facts; what is
not a ground atom of a declared predicate is answered as Text-Reason, for
Python to report.

```
?- kb_set_state(M, ["ontable(a)", "ontabel(b)"], Errors).
Errors = ["ontabel(b)"-"unknown predicate ontabel/1 (declared: block/1, ...)"].
```
*/

                 /*******************************
                 *          DECLARATIONS        *
                 *******************************/

%!  fluent(?Module, ?PI) is nondet.
%
%   PI is Name/Arity of a predicate whose facts make up Module's state: one
%   declared with predicate/1, or a type declared with type/1,2.

fluent(M, N/A) :-
    atom(M),
    declared_(M),
    !,
    fluent_(M, N, A).
fluent(M, PI) :-
    declared_fluent(M, PI).

declared_fluent(M, N/A) :-
    current_predicate(M:predicate/1),
    M:predicate(P),
    callable(P),
    functor(P, N, A).
declared_fluent(M, T/1) :-
    current_predicate(M:type/1),
    M:type(T),
    atom(T).
declared_fluent(M, T/1) :-
    current_predicate(M:type/2),
    M:type(T, _),
    atom(T).

%   declared_(Module), fluent_(Module, Name, Arity): Module's fluents, in
%   the order of its declarations, remembered when it is loaded
%   (declare_state/1): every state set and every atom checked asks them,
%   and the declarations do not change once loaded.
:- dynamic declared_/1, fluent_/3.

%!  declare_state(+Module) is det.
%
%   Make every fluent of Module dynamic, so that a state without any of
%   its facts answers false rather than raising an existence error, and
%   remember them until forget_state/1.

declare_state(M) :-
    forget_state(M),
    forall(declared_fluent(M, N/A),
           ( catch(M:dynamic(N/A), _, true),
             assertz(fluent_(M, N, A)) )),
    assertz(declared_(M)).

%!  forget_state(+Module) is det.
%
%   Forget what this module remembers of Module: its fluents and its
%   state's text (when Module is unloaded).

forget_state(M) :-
    retractall(declared_(M)),
    retractall(fluent_(M, _, _)),
    retractall(read_(M, _, _, _, _)),
    retractall(read_count_(M, _)),
    forget_state_text(M).

%!  known_predicates(+Module, -Text) is det.
%
%   Text lists Module's fluents, `a/1, b/2`: what a message about an
%   unknown predicate says is known.

known_predicates(M, Text) :-
    findall(PI, fluent(M, PI), PIs),
    pi_list(PIs, Text).

%!  kb_untyped(+Module, -Missing) is det.
%
%   Missing lists the objects of Module's state that an atom uses where its
%   predicate declares a type (`predicate(on(block, block))`) but that have
%   no fact of any type in the state, one text each: `b7 (on(b7,b5)) has
%   no type fact, such as block(b7)`; at most 5, then how many more.  A
%   problem without its type facts would otherwise be planned for and then
%   refused.  (Types are for the reader: an object of another type in a
%   typed place is a domain's own business, as a pyramid on a block is.)

kb_untyped(M, Missing) :-
    findall(T, ( current_predicate(M:type/1), M:type(T), atom(T) ), Types0),
    findall(T, ( current_predicate(M:type/2), M:type(T, _), atom(T) ), Types1),
    append(Types0, Types1, Types2),
    sort(Types2, Types),
    findall(X-(T-F), ( typed_argument(M, N/A, I, T), functor(F, N, A), M:F, arg(I, F, X) ), Uses),
    sort(1, @<, Uses, Objects),                 % each object once, with its first use
    findall(Text, ( member(X-(T-F), Objects), \+ has_type(M, Types, X),
                    term_text(F, FT), format(string(Text), "~w (~w) has no type fact, such as ~w(~w)", [X, FT, T, X]) ),
            All),
    length(All, Count),
    (   Count > 5
    ->  length(First, 5), append(First, _, All),
        More is Count - 5,
        format(string(Tail), "and ~D more", [More]),
        append(First, [Tail], Missing)
    ;   Missing = All
    ).

has_type(M, Types, X) :-
    member(T, Types),
    G =.. [T, X],
    M:G,
    !.

typed_argument(M, N/A, I, T) :-
    current_predicate(M:predicate/1),
    M:predicate(P),
    compound(P),
    functor(P, N, A),
    arg(I, P, T),
    atom(T),
    fluent(M, T/1),
    T \== N.

                 /*******************************
                 *     THE STATE AND THE GOAL   *
                 *******************************/

%!  kb_set_state(+Module, +Atoms, -Errors) is det.
%
%   Make Atoms (a list of texts or terms, or one text of a Prolog list of
%   atoms, which is read faster) the state of Module.  Errors lists the
%   texts that are not ground atoms of a declared predicate, each as
%   Text-Reason.  Facts are stored in the standard order of terms, whatever
%   the order of Atoms, so that what enumerates them is deterministic.

kb_set_state(M, Atoms, []) :-
    text(Atoms),
    known_state(M, Atoms, _),
    !.
kb_set_state(M, Atoms, Errors) :-
    (   text(Atoms)                   % the whole state as one text "[a,b]": one parse
    ->  (   catch(term_string(List, Atoms), _, fail), is_list(List)
        ->  set_state(M, Atoms, List, Errors)
        ;   set_state(M, none, [], _),
            Errors = [Atoms-"the state cannot be read"]
        )
    ;   must_be(list, Atoms),
        set_state(M, none, Atoms, Errors)
    ).

%   set_state(+M, +Text, +Atoms, -Errors): Atoms (texts or terms) become M's
%   state, remembered as Text unless it is none or an atom is bad.

set_state(M, Text, Atoms, Errors) :-
    checked_list(Atoms, M, atom, Terms, Errors),
    sort(Terms, Sorted),
    (   Text \== none, Errors == []
    ->  length(Atoms, Count),
        remember_read(M, Text, Count, Sorted),
        set_facts(M, Text, Sorted)
    ;   set_facts(M, none, Sorted)
    ).

%   known_state(+M, +Text, ?Count): Text is M's state already, or was read
%   before (as a list of Count atoms): M's state is made it without reading
%   it again.

known_state(M, Text, _) :-
    state_text_(M, Text0), Text0 == Text,     % already the state: nothing to redo
    !.
known_state(M, Text, Count) :-
    read_before(M, Text, Count, Sorted),
    set_facts(M, Text, Sorted).

%   set_facts(+M, +Text, +Sorted): the sorted facts are M's state, whose
%   text is Text (none: not known).

set_facts(M, Text, Sorted) :-
    clear_state(M),
    forall(member(T, Sorted), assertz(M:T)),
    (   Text \== none -> assertz(state_text_(M, Text)) ; true ).

%!  clear_state(+Module) is det.
%
%   Module's state is empty: no fact of any of its fluents.

clear_state(M) :-
    forget_state_text(M),
    forall(fluent(M, N/A), ( functor(H, N, A), retractall(M:H) )).

%   read_(Module, Hash, Text, Count, Sorted): Text, read and checked
%   before as a list of Count atoms, is the state of the sorted facts
%   Sorted.  A cycle sets again and again
%   states it set before (the phases ask about the world and about what
%   a plan would do to it, the runs of an experiment go through the same
%   states): reading and checking the atoms is half of setting a state.
%   At most 1,000 texts a module, of at most 20,000 characters each, are
%   kept; then all are forgotten (deterministic, as the order of sets is).
:- dynamic read_/5, read_count_/2.

read_before(M, Text, Count, Sorted) :-
    term_hash(Text, H),
    read_(M, H, Text0, Count, Sorted),
    Text0 == Text,
    !.

remember_read(M, Text, Count, Sorted) :-
    (   string_length(Text, L), L =< 20000
    ->  (   retract(read_count_(M, N0)) -> true ; N0 = 0 ),
        (   N0 >= 1000
        ->  retractall(read_(M, _, _, _, _)), N = 1
        ;   N is N0 + 1
        ),
        assertz(read_count_(M, N)),
        term_hash(Text, H),
        assertz(read_(M, H, Text, Count, Sorted))
    ;   true
    ).

%!  kb_set_state(+Module, +Text, +Count, -Errors) is det.
%
%   As kb_set_state/3 for Text, a Prolog list of Count atoms (their texts
%   joined by commas), read in one go and remembered.  A text that does not
%   read as a list of Count ground atoms of declared predicates is an error
%   of the whole text, for the caller to set the atoms one by one and learn
%   which are bad (an atom `p(X), q` would read as two).

kb_set_state(M, Text, Count, Errors) :-
    must_be(nonneg, Count),
    (   known_state(M, Text, Count)
    ->  Errors = []
    ;   joined_list(Text, Count, Atoms),
        set_state(M, Text, Atoms, [])
    ->  Errors = [],
        release_stacks
    ;   Errors = [Text-"the state does not read as one list of its atoms"]
    ).

joined_list(Text, Count, List) :-
    catch(term_string(List, Text), _, fail),
    is_list(List),
    length(List, Count),
    ground(List).

%   state_text_(Module, Text): Module's state is what Text says, as it was
%   last set; every change of the state forgets it (forget_state_text/1),
%   so that setting the same state again, as the cycle's phases do one
%   after the other, costs a comparison instead of a parse.
:- dynamic state_text_/2.

%!  forget_state_text(+Module) is det.
%
%   Module's state is about to change by other means than kb_set_state/3.

forget_state_text(M) :-
    retractall(state_text_(M, _)).

text(T) :- atom(T), T \== [], !.
text(T) :- string(T).

%   checked_list(+Texts, +M, +Kind, -Terms, -Errors): the terms of the Texts
%   that are good literals of Kind, and Text-Reason for the others.

checked_list([], _, _, [], []).
checked_list([Text|Xs], M, Kind, Ts, Es) :-
    checked(Kind, M, Text, Result),
    (   Result = ok(T)
    ->  Ts = [T|Ts1], Es = Es1
    ;   Result = bad(Why),
        Ts = Ts1, Es = [Text-Why|Es1]
    ),
    checked_list(Xs, M, Kind, Ts1, Es1).

%!  kb_check_atoms(+Module, +Literals, -Errors) is det.
%
%   Errors lists, as Text-Reason, the literals (atoms, or not(Atom)) that
%   are not ground atoms of a declared predicate; the state is untouched.

kb_check_atoms(M, Literals, Errors) :-
    must_be(list, Literals),
    checked_list(Literals, M, literal, _, Errors).

%   checked(+Kind, +M, +Text, -Result): Result is ok(Term) when Text denotes
%   a ground atom of a declared predicate (Kind atom) or also the negation
%   not(Atom) of one (Kind literal), else bad(Reason).

checked(Kind, M, Text, Result) :-
    catch(text_term(Text, T), E, true),
    (   nonvar(E)
    ->  message_text(E, Why0),
        format(string(Why), "cannot be read: ~w", [Why0]),
        Result = bad(Why)
    ;   ( Kind == literal, T = not(A) -> true ; A = T ),
        (   atom_problem(M, A, Why)
        ->  Result = bad(Why)
        ;   Result = ok(T)
        )
    ).

%   atom_problem(+M, +T, -Why): T is not a ground atom of a declared predicate.

atom_problem(_, T, "not an atom") :- \+ callable(T), !.
atom_problem(_, T, "not an atom (a name with empty brackets)") :- compound(T), compound_name_arity(T, _, 0), !.
atom_problem(_, T, "not ground") :- \+ ground(T), !.
atom_problem(M, T, Why) :-
    functor(T, N, A),
    \+ fluent(M, N/A),
    known_predicates(M, Known),
    format(string(Why), "unknown predicate ~w/~w (declared: ~w)", [N, A, Known]).

%!  kb_state(+Module, -Atoms) is det.
%
%   Atoms are the texts of the facts that make up Module's state, sorted.

kb_state(M, Atoms) :-
    findall(H, ( fluent(M, N/A), functor(H, N, A), M:H ), Facts),
    terms_texts(Facts, Atoms0),
    sort(Atoms0, Atoms).

%!  kb_set_goal(+Module, +Goal, -Errors) is det.
%
%   Make Goal (a list of literals: atoms, `not(Atom)` allowed) the goal/1
%   facts of Module, which methods and axioms may consult during planning.
%   Errors as for kb_check_atoms/3; those literals are left out.

kb_set_goal(M, Goal, Errors) :-
    must_be(list, Goal),
    retractall(M:goal(_)),
    checked_list(Goal, M, literal, Literals, Errors),
    forall(member(L, Literals), assertz(M:goal(L))).

%!  kb_set_goal(+Module, +Text, +Count, -Errors) is det.
%
%   As kb_set_goal/3 for Text, a Prolog list of Count literals read in one
%   go; a text that does not read so is an error of the whole text, as for
%   kb_set_state/4.

kb_set_goal(M, Text, Count, Errors) :-
    must_be(nonneg, Count),
    (   joined_list(Text, Count, Goal),
        kb_set_goal(M, Goal, [])
    ->  Errors = []
    ;   Errors = [Text-"the goal does not read as one list of its literals"]
    ).

%!  kb_stacks(+Module, +State, -Stacks) is semidet.
%
%   Stacks (lists of texts, bottom first) that the domain's stacks/1 draws
%   State as; fails when the domain has no stacks/1.  The domain's rules
%   here, as those of kb_picture/4, are bounded by call_rule/3.

kb_stacks(M, State, Stacks) :-
    current_predicate(M:stacks/1),
    kb_set_state(M, State, _),
    call_rule(M, stacks/1, stacks(Stacks0)),
    !,
    maplist(maplist(term_text), Stacks0, Stacks).

%!  kb_picture(+Module, +State, -Lines, -Rest) is det.
%
%   Lines (texts) draw State as the domain's picture/1 does, [] without
%   one; Rest are the atoms of State that the domain's pictured/1 does not
%   claim (with neither picture/1 nor stacks/1, all of them).

kb_picture(M, State, Lines, Rest) :-
    kb_set_state(M, State, _),
    (   current_predicate(M:picture/1), call_rule(M, picture/1, picture(Lines0))
    ->  maplist(term_text_or_string, Lines0, Lines)
    ;   Lines = []
    ),
    (   current_predicate(M:pictured/1)
    ->  exclude(pictured(M), State, Rest)
    ;   Rest = State
    ).

pictured(M, Text) :-
    text_term(Text, A),
    call_rule(M, pictured/1, pictured(A)),
    !.

term_text_or_string(L, S) :-
    (   string(L) -> S = L ; atom(L) -> atom_string(L, S) ; term_text(L, S) ).

                 /*******************************
                 *       CHANGING THE STATE     *
                 *******************************/

%!  change(+Module, +Deletes, +Adds) is nondet.
%
%   Apply a STRIPS effect, (S - Deletes) + Adds, to Module's state.  On
%   backtracking the state is restored (and change/3 fails), which lets a
%   planner search over a state held as facts.

change(M, Del, Add) :-
    change(M, Del, Add, _, _).

%!  change(+Module, +Deletes, +Adds, -Removed, -Added) is nondet.
%
%   As change/3; Removed and Added are the facts it really removed and added
%   (a delete of a fact that is not there removes nothing).

change(M, Del, Add, Removed, Added) :-
    effects(M, Del, Add, Removed, Added),
    (   true
    ;   undo(M, Removed, Added),
        fail
    ).

%!  apply_effects(+Module, +Deletes, +Adds) is det.
%
%   Apply a STRIPS effect, (S - Deletes) + Adds, to Module's state for good.

apply_effects(M, Del, Add) :-
    effects(M, Del, Add, _, _).

%   effects(+M, +Del, +Add, -Removed, -Added): the facts that applying the
%   effect really removed and added, for undo/3.

effects(M, Del, Add, Removed, Added) :-
    forget_state_text(M),
    removed(Del, M, Removed),
    added(Add, M, Added).

removed([], _, []).
removed([D|Ds], M, Rs) :-
    (   retract(M:D) -> Rs = [D|Rs1] ; Rs = Rs1 ),
    removed(Ds, M, Rs1).

added([], _, []).
added([A|As], M, Rs) :-
    (   M:A -> Rs = Rs1 ; assertz(M:A), Rs = [A|Rs1] ),
    added(As, M, Rs1).

undo(M, Removed, Added) :-
    forget_state_text(M),
    forall(member(A, Added), retract(M:A)),
    forall(member(R, Removed), assertz(M:R)).

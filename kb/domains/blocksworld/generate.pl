/** <module> Uniformly random blocks-world problems

generate(+N, -Init, -Goal) draws two states of N blocks (b1 ... bN)
uniformly at random from all states (Slaney and Thiébaux, "Blocks World
revisited", 2001): Init is the first, Goal the on/ontable atoms of the
second.  The caller seeds the random generator.

A state is a set of towers.  The number of states of N blocks with K towers
is the Lah number L(N,K) = C(N-1,K-1) N!/K!, so K is drawn with that weight;
a uniformly random permutation cut at K-1 uniformly chosen places then gives
each K-tower state with equal chance.  The weights are taken relative to the
largest one, in floating point: L(N,K) has hundreds of thousands of digits
at 100,000 blocks, while the weights that are not below 1e-300 of the
largest all lie within a few thousand of it.
*/
:- use_module(library(random)).

%!  generate(+N, -Init, -Goal) is det.
generate(N, Init, Goal) :-
    must_be(positive_integer, N),
    numlist(1, N, Is),
    maplist([I, B]>>atom_concat(b, I, B), Is, Blocks),
    random_state(Blocks, Towers0),
    random_state(Blocks, Towers1),
    foldl(tower_atoms, Towers0, Init0, [handempty]),
    maplist([B, block(B)]>>true, Blocks, Types),
    append(Types, Init0, Init),
    foldl(tower_goal, Towers1, Goal, []).

%!  random_state(+Blocks, -Towers) is det.
%   Towers lists each tower bottom first.
random_state(Blocks, Towers) :-
    length(Blocks, N),
    lah_weights(N, Weights),
    sum_list(Weights, Total),
    R is random_float * Total,
    pick(Weights, 1, R, K),
    random_permutation(Blocks, Perm),
    K1 is K - 1, N1 is N - 1,
    (   K1 =:= 0 -> Cuts = [] ; randset(K1, N1, Cuts) ),
    cut(Perm, 0, Cuts, Towers).

%   lah_weights(+N, -Ws): [L(N,1), ..., L(N,N)] divided by their largest,
%   from L(N,K+1) = L(N,K) (N-K) / (K (K+1)): the ratio falls with K, so
%   the largest is where it drops below 1.  Logarithms keep every weight
%   in range; those below 1e-300 of the largest are 0.
lah_weights(N, Ws) :-
    lah_logs(1, N, 0.0, Logs),
    max_list(Logs, Max),
    maplist(relative_weight(Max), Logs, Ws).

%   relative_weight(+Max, +Log, -W): exp(Log - Max), 0 below 1e-300.  A
%   predicate, not a lambda: the lambda shared Max with its clause, which
%   holds only where yall's goal expansion compiled it; called as a copy, it
%   lost Max (tests/test_planners.py, run whole, failed on it).
relative_weight(Max, L, W) :-
    D is L - Max,
    (   D < -690 -> W = 0.0 ; W is exp(D) ).

lah_logs(K, N, Log, [Log|Logs]) :-
    (   K =:= N
    ->  Logs = []
    ;   Log1 is Log + log(N - K) - log(K * (K + 1)),
        K1 is K + 1,
        lah_logs(K1, N, Log1, Logs)
    ).

pick([W|Ws], K, R, Pick) :-
    (   ( R < W ; Ws == [] ) -> Pick = K ; R1 is R - W, K1 is K + 1, pick(Ws, K1, R1, Pick) ).

%   cut(+List, +Pos, +Cuts, -Pieces): split List after the positions in Cuts.
cut(List, _, [], [List]) :- !.
cut(List, Pos, [C|Cs], [Piece|Pieces]) :-
    Len is C - Pos,
    length(Piece, Len),
    append(Piece, Rest, List),
    cut(Rest, C, Cs, Pieces).

tower_atoms([Bottom|Up], Atoms0, Atoms) :-
    Atoms0 = [ontable(Bottom)|Atoms1],
    stacked(Up, Bottom, Atoms1, Atoms).

stacked([], Top, [clear(Top)|As], As).
stacked([B|Bs], Below, [on(B, Below)|As0], As) :-
    stacked(Bs, B, As0, As).

tower_goal([Bottom|Up], [ontable(Bottom)|Gs0], Gs) :-
    foldl([B, Below-G0, B-G]>>(G0 = [on(B, Below)|G]), Up, Bottom-Gs0, _-Gs).

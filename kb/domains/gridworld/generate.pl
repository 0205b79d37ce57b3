/** <module> Grids of a given size, with quicksand where the seed says

generate(+N, -Init, -Goal) draws an N by N grid: its cells c(X, Y), the
adjacency of each to its neighbours north, south, east and west, about one
cell in eight of quicksand (never a corner), and the walker in c(1, 1).  The
goal is to reach the far corner.  The caller seeds the random generator.
*/
:- use_module(library(random)).

%!  generate(+N, -Init, -Goal) is det.
generate(N, Init, [at(c(N, N))]) :-
    must_be(positive_integer, N),
    numlist(1, N, Is),
    findall(cell(c(X, Y)), ( member(X, Is), member(Y, Is) ), Cells),
    findall(adjacent(c(X, Y), c(X1, Y1), D),
            ( member(X, Is), member(Y, Is), step(D, DX, DY),
              X1 is X + DX, Y1 is Y + DY, between(1, N, X1), between(1, N, Y1) ), Adjacent),
    findall(quicksand(c(X, Y)),
            ( member(X, Is), member(Y, Is), \+ corner(N, X, Y), random(R), R < 0.125 ), Sand),
    Directions = [direction(north), direction(south), direction(east), direction(west)],
    append([Cells, Directions, Adjacent, Sand, [at(c(1, 1))]], Init).

step(north, 0, 1).
step(south, 0, -1).
step(east, 1, 0).
step(west, -1, 0).

corner(N, X, Y) :- memberchk(X, [1, N]), memberchk(Y, [1, N]).

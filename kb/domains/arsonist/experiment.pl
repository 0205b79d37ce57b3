/** <module> The arsonist experiment of MIDCA 1.3 (Figure 4): goals, fires, score

What the simulated world and the scorer need to know about the experiment,
kept with the domain rather than in Python:

  - tower_goal(N, Goal): the exogenous tower goals, given in turn;
  - chance(Cycle, Probability, Events): each cycle the world draws, with
    Probability, one of Events (the arsonist sets a block on fire from
    cycle 10 on, while free);
  - points(Goal, Points): what achieving a goal is worth in the state now,
    and tower(Goal), whether it finishes a house;
  - achieved_effects(Goal, Del, Add): what the world does when a goal is
    achieved (a finished tower: every fire is put out).

fire_probability/1 is set by the scenario (midca run --fire-prob).
*/

:- dynamic fire_probability/1.

tower_goal(1, [on(c, b)]).
tower_goal(2, [on(d, c)]).
tower_goal(3, [on(d, b)]).

chance(Cycle, P, Events) :-
    Cycle >= 10,
    fire_probability(P), P > 0,
    arsonist(A), free(A),
    findall(lightonfire(A, X), ( piece(X), \+ onfire(X) ), Events),
    Events \== [].

%!  points(+Goal, -Points) is det.
%   A tower goal achieved with a pyramid on top scores one point for each
%   piece of that tower that is not on fire; any other goal scores nothing.
points(Goal, Points) :-
    (   tower(Goal, Top)
    ->  tower_below(Top, Pieces),
        exclude(onfire, Pieces, Unburnt),
        length(Unburnt, Points)
    ;   Points = 0
    ).

%!  tower(+Goal) is semidet.
%   Goal finishes a house: it puts a pyramid on top.
tower(Goal) :-
    tower(Goal, _).

tower(Goal, Top) :-
    member(on(Top, _), Goal), pyramid(Top), !.

tower_below(X, [X|Below]) :-
    (   on(X, Y) -> tower_below(Y, Below) ; Below = [] ).

achieved_effects(Goal, Fires, []) :-
    tower(Goal), !,
    findall(onfire(X), onfire(X), Fires).
achieved_effects(_, [], []).

%!  goal_priority(+Goal, -Priority) is det.
%   The order the agent pursues its goals in: the arsonist first, then the
%   fires, then the towers.
goal_priority(Goal, 3) :- memberchk(not(free(_)), Goal), !.
goal_priority(Goal, 2) :- memberchk(not(onfire(_)), Goal), !.
goal_priority(_, 1).

piece(X) :- block(X).
piece(X) :- pyramid(X).

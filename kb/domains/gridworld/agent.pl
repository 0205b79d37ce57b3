/** <module> The windy grid as the agent lives in it

The walker is given the grid's corners to visit in turn, for ever; each
visit is worth a point.  From the first cycle on, the wind blows with
probability wind_probability a cycle, pushing the walker one cell on in a
random direction, and a walker on quicksand sinks with probability
quicksand_probability a cycle.  A run counts the visits, the gusts and the
times the walker sank.
*/

% --- parameters ---------------------------------------------------------------
parameter(wind_probability, between(0.0, 1.0), 0.3,
          "each cycle, the probability of a gust that pushes the walker one cell on").
parameter(quicksand_probability, between(0.0, 1.0), 0.3,
          "each cycle, the probability that a walker on quicksand sinks").

% --- goals: the corners, in turn, for ever ----------------------------------------
scheduled_goal(N, [at(C)]) :- corner(N, C).
schedule(repeat).

corner(1, c(6, 6)).
corner(2, c(1, 6)).
corner(3, c(6, 1)).
corner(4, c(1, 1)).

%!  goal_priority(+Goal, -Priority) is det.
%   Getting out of the quicksand comes before walking on.
goal_priority(Goal, 2) :- memberchk(not(trapped), Goal), !.
goal_priority(_, 1).

% --- the world: wind and quicksand -------------------------------------------------
chance(_, P, Sinks) :-
    param(quicksand_probability, P), P > 0,
    findall(sink(C), ( at(C), quicksand(C), \+ trapped ), Sinks),
    Sinks \== [].
chance(_, P, Gusts) :-
    param(wind_probability, P), P > 0,
    findall(gust(From, To), ( at(From), \+ trapped, adjacent(From, To, _) ), Gusts),
    Gusts \== [].

% --- evaluation -----------------------------------------------------------------------
goal_value([at(_)], 1).

tally(visits, achieved([at(_)])).
tally(gusts, event(gust(_, _))).
tally(sinkings, event(sink(_))).

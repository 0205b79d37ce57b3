/** <module> The arsonist world as the agent lives in it (MIDCA 1.3, Figure 4)

What the agent and its world need beyond the operators (kb/README.md,
"Running your own domain as an agent"): the goals the agent is given, when
the arsonist sets fires, what a finished house is worth and what the world
then does, the order of urgency, and what a run counts.  The experiment of
Figure 4 is experiments/fire.pl.
*/

% --- parameters: parameter(Name, Type, Default, Doc); param(Name, Value) reads one --
parameter(fire_probability, between(0.0, 1.0), 0.3,
          "each cycle from cycle 10 on, the probability that the free arsonist sets a piece on fire").

% --- goals: the tower goals, given in turn, for ever ------------------------------------
scheduled_goal(1, [on(c, b)]).
scheduled_goal(2, [on(d, c)]).
scheduled_goal(3, [on(d, b)]).
schedule(repeat).

%!  goal_priority(+Goal, -Priority) is det.
%   The order the agent pursues its goals in: the arsonist first, then the
%   fires, then the towers.
goal_priority(Goal, 3) :- memberchk(not(free(_)), Goal), !.
goal_priority(Goal, 2) :- memberchk(not(onfire(_)), Goal), !.
goal_priority(_, 1).

% --- the world: fires --------------------------------------------------------------------
%   chance(Cycle, P, Events): from cycle 10 on, while free, the arsonist sets
%   one of the pieces not yet burning on fire, with probability P each cycle.
chance(Cycle, P, Events) :-
    Cycle >= 10,
    param(fire_probability, P), P > 0,
    arsonist(A), free(A),
    findall(lightonfire(A, X), ( piece(X), \+ onfire(X) ), Events),
    Events \== [].

%   achieved_effects(Goal, Del, Add): when a house is finished every fire is put out.
achieved_effects(Goal, Fires, []) :-
    tower(Goal), !,
    findall(onfire(X), onfire(X), Fires).

% --- evaluation --------------------------------------------------------------------------
%!  goal_value(+Goal, -Points) is det.
%   A tower goal achieved with a pyramid on top scores one point for each
%   piece of that tower that is not on fire; any other goal scores nothing.
goal_value(Goal, Points) :-
    (   tower(Goal, Top)
    ->  tower_below(Top, Pieces),
        exclude(onfire, Pieces, Unburnt),
        length(Unburnt, Points)
    ;   Points = 0
    ).

%   tally(Name, What): the summary counts the towers finished and the fires set.
tally(towers, achieved(Goal)) :- tower(Goal).
tally(fires, event(lightonfire(_, _))).
tally(fires, event(catchfire(_))).

%!  tower(+Goal) is semidet.
%   Goal finishes a house: it puts a pyramid on top.
tower(Goal) :-
    tower(Goal, _).

tower(Goal, Top) :-
    member(on(Top, _), Goal), pyramid(Top), !.

tower_below(X, [X|Below]) :-
    (   on(X, Y) -> tower_below(Y, Below) ; Below = [] ).

piece(X) :- block(X).
piece(X) :- pyramid(X).

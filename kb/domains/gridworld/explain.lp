% Explanation patterns of the windy grid.
%
% Input: the engine's event/1 facts, one for each ground gust and sink of
% the grid (domain.pl).
% Output: abducible/2 and counter/3 facts (kb/README.md).
%
% A walker found elsewhere than it went was blown there; one found trapped
% sank.  Both are cheap and common, and each has one cause: the events.

% --- abducibles: events, each time they happen -----------------------------------
abducible(gust(From,To), 1) :- event(gust(From,To)).
abducible(sink(C), 1) :- event(sink(C)).

% --- the world's constraints: the walker is in one cell -----------------------------
incompatible(at(X), at(Y)) :- cell(X), cell(Y), X < Y.

% --- goals: counter(Goal, Literal, Priority) ------------------------------------------
counter(neg(trapped), trapped, 2) :- event(sink(_)).   % climb out

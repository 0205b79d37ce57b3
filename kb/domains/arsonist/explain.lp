% Explanation patterns of the arsonist world (MIDCA 1.3, Table 1, left column).
%
% Input: the engine's event/1 facts, one for each ground instance of the
% domain's events (catchfire(X), lightonfire(P,X): domain.pl), and the static
% facts of the state (arsonist/1, ...).
% Output: abducible/2, requires/2 and counter/3 facts (kb/README.md).
%
% What causes what is the domain's events: a fire is the effect of catchfire
% (an accident) or of lightonfire (arson).  These patterns only say what may
% be assumed, at what cost, and what would stop it.  An accident costs 2 each
% time; an arsonist at work costs 3 once, for the whole history, and makes
% each of their fires free: one fire is best explained by an accident, two
% or more by the arsonist.

% --- abducibles: events, each time they happen -----------------------------------
abducible(catchfire(X), 2) :- event(catchfire(X)).            % an accident
abducible(lightonfire(P,X), 0) :- event(lightonfire(P,X)).    % arson ...
requires(lightonfire(P,X), at_work(P)) :- event(lightonfire(P,X)).  % ... by an arsonist at work

% --- abducibles: hidden causes, once for the whole history ------------------------
abducible(at_work(P), 3) :- arsonist(P).                      % an arsonist is setting fires

% --- goals: counter(Goal, Literal, Priority), Goal blocks Literal ------------------
counter(neg(onfire(X)), onfire(X), 2) :- event(catchfire(X)).  % put the fire out
counter(neg(free(P)), at_work(P), 3) :- arsonist(P).           % apprehend the arsonist

/** <module> Methods of the arsonist world

A goal is achieved in the order of its urgency: first the arsonist is
apprehended (no more fires), then the fires are put out, then the towers
are built with the blocks world's methods (towers.pl).  The arsonist is
caught by searching the hiding places in order until the one where they
hide has been searched.
*/

method(achieve(Goal), arsonist_first,
       [member(not(free(P)), Goal), free(P)],
       [catch(P), achieve(Goal)]).
method(achieve(Goal), fires_next,
       [member(not(onfire(X)), Goal), onfire(X)],
       [putoutfire(X), achieve(Goal)]).

method(catch(P), search,
       [free(P), hides(P, L), searched(P, L)],
       [apprehend(P)]).
method(catch(P), search,
       [free(P), location(L), \+ searched(P, L)],
       [searchfor(P, L), catch(P)]).

/** <module> Methods of the arsonist world

Towers are built with the blocks world's methods (included below); the
arsonist is caught by searching the hiding places in order until the one
where they hide has been searched.
*/

method(catch(P), search,
       [free(P), hides(P, L), searched(P, L)],
       [apprehend(P)]).
method(catch(P), search,
       [free(P), location(L), \+ searched(P, L)],
       [searchfor(P, L), catch(P)]).

:- include(kb('domains/blocksworld/methods.pl')).

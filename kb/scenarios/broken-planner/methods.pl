/** <module> Methods of the broken-planner scenario

The arsonist world's own methods for fires and the arsonist, and, instead
of its tower methods, one that never applies: its precondition asks for a
block that is nowhere (the bug the meta level has to work around).
*/

:- include(kb('domains/arsonist/methods.pl')).

method(achieve(_), towers,
       [block(nowhere)],                      % the bug
       []).

% The arsonist experiment's start state.
:- include(kb('domains/arsonist/problems/start.pl')).

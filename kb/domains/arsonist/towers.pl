/** <module> Towers in the arsonist world: the blocks world's methods, unchanged */
:- include(kb('domains/blocksworld/methods.pl')).

% Written by `midca learn` from trapped.pl; edits are lost when it runs again.
% learned_goal(Goal): in this state, formulate Goal (the statistical strategy).

learned_goal(not(trapped)) :-
    trapped.

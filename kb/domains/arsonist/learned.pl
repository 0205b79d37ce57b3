% Written by `midca learn` from fires.pl; edits are lost when it runs again.
% learned_goal(Goal): in this state, formulate Goal (the statistical strategy).

learned_goal(not(onfire(A))) :-
    onfire(A).

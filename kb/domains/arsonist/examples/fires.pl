% Labelled example states for the statistical condition: should the agent
% formulate the goal?  example(Label, Goal, State), Label pos or neg.
% Four examples, as the original's fire tree was learned from.
example(pos, not(onfire(a)), [block(a), block(b), ontable(a), on(b, a), clear(b), onfire(a)]).
example(pos, not(onfire(c)), [block(c), pyramid(d), ontable(c), on(d, c), clear(d), onfire(c)]).
example(neg, not(onfire(b)), [block(a), block(b), ontable(a), on(b, a), clear(b), onfire(a)]).
example(neg, not(onfire(c)), [block(c), ontable(c), clear(c)]).

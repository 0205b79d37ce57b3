% Labelled example states for the statistical strategy: should the walker
% formulate the goal?  example(Label, Goal, State), Label pos or neg.
example(pos, not(trapped), [at(c(2, 3)), quicksand(c(2, 3)), trapped]).
example(pos, not(trapped), [at(c(5, 1)), quicksand(c(5, 1)), trapped]).
example(neg, not(trapped), [at(c(2, 3)), quicksand(c(2, 3))]).
example(neg, not(trapped), [at(c(4, 4))]).

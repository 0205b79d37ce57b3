% The start state of the arsonist experiment (MIDCA 1.3, Figure 4): blocks
% a, b, c and the pyramid d; a and c on the table, b on a, d on b.  The goal
% is the first tower goal of the experiment.
init([ block(a), block(b), block(c), pyramid(d),
       ontable(a), on(b, a), on(d, b), ontable(c),
       clear(d), clear(c), handempty,
       arsonist(arsonist),
       location(attic), location(barn), location(cellar), location(shed),
       free(arsonist), hides(arsonist, shed)
     ]).

goal([on(c, b)]).

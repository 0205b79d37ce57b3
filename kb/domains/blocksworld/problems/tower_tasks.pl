% A problem given as HTN tasks rather than a goal: move b onto a, then c onto b.
init([ block(a), block(b), block(c),
       ontable(a), ontable(b), ontable(c),
       clear(a), clear(b), clear(c), handempty
     ]).

tasks([move(b, a), move(c, b)]).

% The Sussman anomaly: c sits on a; build the tower a-b-c (c at the bottom).
init([ block(a), block(b), block(c),
       ontable(a), on(c, a), ontable(b),
       clear(c), clear(b), handempty
     ]).

goal([on(a, b), on(b, c)]).

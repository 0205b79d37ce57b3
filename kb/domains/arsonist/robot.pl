/** <module> The arsonist world on a robot: what poses mean, which skills do an action

  - perceived(+Poses, +Held, -Atoms): the state atoms the robot's view gives,
    from pose(Name, X, Y, Z) terms (metres) and the names of held pieces;
  - robot_skills(+Action, -Skills): the robot commands that carry an action
    out, each [Name, Args]; an action with none is done without the robot.
*/

% A piece sits on another when it is right above it, one piece higher.
perceived(Poses, Held, Atoms) :-
    findall(A, perceived_atom(Poses, Held, A), Atoms0),
    sort(Atoms0, Atoms).

perceived_atom(_, Held, holding(X)) :-
    member(X, Held).
perceived_atom(_, [], handempty).
perceived_atom(Poses, Held, on(X, Y)) :-
    member(pose(X, XX, XY, XZ), Poses), \+ memberchk(X, Held),
    member(pose(Y, YX, YY, YZ), Poses), X \== Y,
    abs(XX - YX) < 0.03, abs(XY - YY) < 0.03,
    D is XZ - YZ, D > 0.02, D < 0.08.
perceived_atom(Poses, Held, ontable(X)) :-
    member(pose(X, _, _, Z), Poses), \+ memberchk(X, Held),
    Z < -0.06.                                   % the table top is at -0.10
perceived_atom(Poses, Held, clear(X)) :-
    member(pose(X, _, _, _), Poses), \+ memberchk(X, Held),
    \+ perceived_atom(Poses, Held, on(_, X)).

robot_skills(pickup(X), [[pickup, [X]]]).
robot_skills(unstack(X, _), [[pickup, [X]]]).
robot_skills(putdown(_), [[putdown, []]]).
robot_skills(stack(_, Y), [[stack, [Y]]]).

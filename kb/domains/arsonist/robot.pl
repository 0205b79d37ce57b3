/** <module> The arsonist world on a robot: what poses mean, which skills do an action

  - perceived(+Poses, +Held, -Atoms): the state atoms the robot's view gives,
    from pose(Name, X, Y, Z) terms (metres) and the names of held pieces;
  - robot_skills(+Action, -Skills): the robot commands that carry an action
    out, each [Name, Args]; an action with none is done without the robot;
  - robot_piece(?Name, -Shape, -Width, -Height, -Colour): how a piece of the
    state looks on the robot's table;
  - perceivable(?Atom): the atoms a view of the robot decides; the others
    (fires, the arsonist) are kept as the agent believed them.
*/

perceivable(on(_, _)).
perceivable(ontable(_)).
perceivable(clear(_)).
perceivable(holding(_)).
perceivable(handempty).

%!  robot_piece(?Name, -Shape, -Width, -Height, -Colour) is nondet.
%
%   Shape is block, or roof (a post with a point on top); Width and Height
%   are in metres; Colour is a colour name (as matplotlib knows them).  A
%   pyramid is a roof on the robot's table.  3.5 cm pieces fit both grippers:
%   the electric gripper of the full Baxter model opens to 4.6 cm.
robot_piece(X, roof, 0.035, 0.045, Colour) :-
    pyramid(X),
    piece_colour(X, Colour).
robot_piece(X, block, 0.035, 0.035, Colour) :-
    block(X),
    piece_colour(X, Colour).

piece_colour(X, Colour) :-
    (   colour(X, C)
    ->  Colour = C
    ;   Colour = grey
    ).

colour(a, red).
colour(b, royalblue).
colour(c, forestgreen).
colour(d, gold).

%!  perceived(+Poses, +Held, -Atoms) is det.
%
%   A piece is on another when it is right above it, resting on its top; on
%   the table when its bottom is at the table top (z = -0.10).  Heights come
%   from robot_piece/5; 1.2 cm of slack absorbs settling and camera noise.
perceived(Poses, Held, Atoms) :-
    findall(A, perceived_atom(Poses, Held, A), Atoms0),
    sort(Atoms0, Atoms).

perceived_atom(_, Held, holding(X)) :-
    member(X, Held).
perceived_atom(_, [], handempty).
perceived_atom(Poses, Held, on(X, Y)) :-
    member(pose(X, XX, XY, XZ), Poses), \+ memberchk(X, Held),
    member(pose(Y, YX, YY, YZ), Poses), X \== Y,
    abs(XX - YX) < 0.02, abs(XY - YY) < 0.02,
    height(X, HX), height(Y, HY),
    abs(XZ - YZ - (HX + HY) / 2) < 0.012.
perceived_atom(Poses, Held, ontable(X)) :-
    member(pose(X, _, _, Z), Poses), \+ memberchk(X, Held),
    height(X, H), table_top(T),
    abs(Z - H / 2 - T) < 0.012.
perceived_atom(Poses, Held, clear(X)) :-
    member(pose(X, _, _, _), Poses), \+ memberchk(X, Held),
    \+ perceived_atom(Poses, Held, on(_, X)).

height(X, H) :-
    robot_piece(X, _, _, H, _).

table_top(-0.10).

%!  robot_skills(+Action, -Skills) is semidet.
%
%   The robot skills that carry out a block action, each [Name, Args], sent
%   one by one; Args name objects, or `table`.  The robot node chooses the
%   hand and, for the table, a free spot.  Taking a piece is reach above it,
%   reach down around it, grasp, raise; putting it down is reach above the
%   place, reach down, release, raise the hand, and home (out of the other
%   hand's way).
robot_skills(pickup(X), Skills) :-
    take(X, Skills).
robot_skills(unstack(X, _), Skills) :-
    take(X, Skills).
robot_skills(putdown(_), Skills) :-
    put(table, Skills).
robot_skills(stack(_, Y), Skills) :-
    put(Y, Skills).

take(X, [[reach_above, [X]], [reach, [X]], [grasp, [X]], [raise, []]]).

put(Place, [[reach_above, [Place]], [reach, [Place]], [release, []], [raise, []], [home, []]]).

/** <module> The blocks world: four operators over blocks on a table

The classical domain of Gupta and Nau: a single hand picks a block up from
the table or unstacks it from another block, and puts it down on the table
or stacks it on a clear block.  Problems name their blocks with block/1:
only a block can have something stacked on it, which lets a world that
includes this one (the arsonist's) add pieces that cannot.
*/

% --- types and predicates -----------------------------------------------
type(block).

predicate(on(block, block)).     % the first block sits on the second
predicate(ontable(block)).
predicate(clear(block)).         % nothing is on the block
predicate(holding(block)).       % the hand holds the block
predicate(handempty).

% --- operators: operator(Head, Preconditions, Deletes, Adds) -------------
operator(pickup(X),
         [clear(X), ontable(X), handempty],
         [clear(X), ontable(X), handempty],
         [holding(X)]).
operator(putdown(X),
         [holding(X)],
         [holding(X)],
         [ontable(X), clear(X), handempty]).
operator(stack(X, Y),
         [holding(X), clear(Y), block(Y), X \== Y],
         [holding(X), clear(Y)],
         [on(X, Y), clear(X), handempty]).
operator(unstack(X, Y),
         [on(X, Y), clear(X), handempty],
         [on(X, Y), clear(X), handempty],
         [holding(X), clear(Y)]).

% --- display -------------------------------------------------------------

%!  stacks(-Stacks) is det.
%   The state as stacks of blocks, each a list bottom first; midca draws it.
stacks(Stacks) :-
    findall(Stack, ( ontable(B), stack_from(B, Stack) ), Stacks).

stack_from(B, [B|Up]) :-
    (   on(X, B) -> stack_from(X, Up) ; Up = [] ).

%!  pictured(+Atom) is semidet.
%   The atoms the drawing of the stacks shows.
pictured(on(_, _)).
pictured(ontable(_)).
pictured(clear(_)).

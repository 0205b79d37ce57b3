:- module(midca_source,
          [                                     % Findings
            collect_findings/2,                 % :Goal, -Findings
            note/5,                             % +Severity, +File, +Line, +Format, +Args
            note_read_error/2,                  % +File, +Error
            read_error_ends/4,                  % +File, +Stream, +Error, -Term
                                                % The source store
            add_source/5,                       % +Module, +Term, +File, +Line, +VarNames
            source/5,                           % ?Module, ?Term, ?File, ?Line, ?VarNames
            forget_sources/1,                   % +Module
                                                % Trust
            trust/1,                            % +Module
            trusted/1,                          % +Module
                                                % Included files
            included_file/4,                    % +Spec, +File, +Line, -Path
            with_include_roots/2                % +Folders, :Goal
          ]).
:- use_module(midca_pl(util), [message_text/2]).

/** <module> A user's files: what was read from them and what is wrong in them

Everything that reads or checks a user's files (the loader, the compiler,
the linter and the problem reader) notes what it finds here, and the loader
keeps here each term it read with its file and line, so that what is found
later (by the compiler and the linter) still points at the user's line.

Findings are returned to Python as a list of dicts (severity, file, line,
message) rather than thrown: a file with three mistakes should report all
three, so reading goes on after each.  That is a deliberate exception to
midca's use of library(error) for everything else.
*/

:- dynamic source_/5.                   % Module, Term, File, Line, VarNames
:- dynamic trusted_/1.                  % Module
:- thread_local finding_/4.             % Severity, File, Line, Message

                 /*******************************
                 *           FINDINGS           *
                 *******************************/

:- meta_predicate collect_findings(0, -).

%!  collect_findings(:Goal, -Findings) is semidet.
%
%   Run Goal once and collect what it noted (note/5), in order, as dicts
%   with keys severity (error or warning), file, line and message.  Fails
%   if Goal fails (a reader of files should not: it notes what it cannot
%   read and goes on).

collect_findings(Goal, Findings) :-
    retractall(finding_(_, _, _, _)),
    once(Goal),
    findall(_{severity:S, file:F, line:L, message:Msg},
            retract(finding_(S, F, L, Msg)), Findings).

%!  note(+Severity, +File, +Line, +Format, +Args) is det.
%
%   Note a finding: Severity is error or warning, Line 0 when unknown, and
%   the message is Format with Args, as for format/2.

note(Severity, File, Line, Format, Args) :-
    format(string(Msg), Format, Args),
    assertz(finding_(Severity, File, Line, Msg)).

%!  note_read_error(+File, +Error) is det.
%
%   Note Error, raised while reading File, as an error finding: a syntax
%   error at its line, as `syntax error: operator expected`.

note_read_error(File, error(syntax_error(What), Context)) :-
    !,
    (   Context = stream(_, Line, _, _) -> true
    ;   Context = file(_, Line, _, _) -> true
    ;   Line = 0
    ),
    (   atom(What)
    ->  atomic_list_concat(Words, '_', What),
        atomic_list_concat(Words, ' ', Text)
    ;   term_string(What, Text)
    ),
    note(error, File, Line, "syntax error: ~w", [Text]).
note_read_error(File, E) :-
    message_text(E, Text),
    note(error, File, 0, "~w", [Text]).

%!  read_error_ends(+File, +Stream, +Error, -Term) is det.
%
%   Note Error, raised reading a term of File from Stream: after a syntax
%   error reading goes on with the next term (Term is '$skip'); after any
%   other (a term nested too deep for the C stack, no memory) the rest of
%   the file cannot be trusted, so Term is end_of_file, and the finding is
%   at the line where the term began.

read_error_ends(File, _, E, '$skip') :-
    E = error(syntax_error(_), _),
    !,
    note_read_error(File, E).
read_error_ends(File, S, E, end_of_file) :-
    (   E = error(resource_error(c_stack), _)
    ->  Text = "a term nested too deep to read (the C stack's limit); reading stops here"
    ;   message_text(E, Text0),
        format(string(Text), "~w; reading stops here", [Text0])
    ),
    (   catch(stream_property(S, position(P)), _, fail), stream_position_data(line_count, P, Line)
    ->  true
    ;   Line = 0
    ),
    note(error, File, Line, "~w", [Text]).

                 /*******************************
                 *         SOURCE STORE         *
                 *******************************/

%!  add_source(+Module, +Term, +File, +Line, +VarNames) is det.
%
%   Remember that Term, loaded into Module, was read at File:Line with the
%   variable names VarNames (as read_term/3 gives them).

add_source(M, T, File, Line, Vs) :-
    assertz(source_(M, T, File, Line, Vs)).

%!  source(?Module, ?Term, ?File, ?Line, ?VarNames) is nondet.
%
%   Term was loaded into Module from File:Line; in the order read.

source(M, T, File, Line, Vs) :-
    source_(M, T, File, Line, Vs).

%!  forget_sources(+Module) is det.
%
%   Forget what was loaded into Module.

forget_sources(M) :-
    retractall(source_(M, _, _, _, _)),
    retractall(trusted_(M)).

                 /*******************************
                 *             TRUST            *
                 *******************************/

%!  trust(+Module) is det.
%
%   The user trusts the author of the domain loaded into Module: its
%   directives are run and its rules may call anything (`midca --trust`).

trust(M) :-
    assertz(trusted_(M)).

%!  trusted(+Module) is semidet.
%
%   The user trusts the domain of Module.  An untrusted domain runs no code
%   when it is loaded and is refused calls that reach outside midca.

trusted(M) :-
    trusted_(M).

                 /*******************************
                 *        INCLUDED FILES        *
                 *******************************/

%!  included_file(+Spec, +File, +Line, -Path) is semidet.
%
%   Path is the absolute path of the file that `:- include(Spec)` at
%   File:Line names: a plain name is relative to File's folder, and kb(Rel)
%   relative to midca's own kb/ folder (the file search path midca_kb, set
%   by midca.prolog); `.pl` is added to a name without an extension.  While
%   with_include_roots/2 runs, Path must lie (its links followed) under one
%   of its folders or midca's kb/: a shared domain or problem reads no file
%   elsewhere on the machine.  When Spec is neither, names no file, or lies
%   outside, an error is noted and it fails.

included_file(Spec, File, Line, Path) :-
    (   include_file(Spec, File, Path0)
    ->  (   \+ exists_file(Path0)
        ->  note(error, File, Line, "include: no such file ~w", [Path0]),
            fail
        ;   outside_roots(Path0, Roots)
        ->  atomic_list_concat(Roots, ', ', Folders),
            note(error, File, Line, "include: ~w is outside the folders a file may include from (~w); run `midca --trust ...` if you trust the author", [Path0, Folders]),
            fail
        ;   Path = Path0
        )
    ;   note(error, File, Line, "include/1 takes a file name relative to the including file, or kb(Path), not ~q", [Spec]),
        fail
    ).

:- thread_local include_root_/1.        % Folder

:- meta_predicate with_include_roots(+, 0).

%!  with_include_roots(+Folders, :Goal) is semidet.
%
%   Run Goal once, with includes confined to Folders (absolute) and midca's
%   kb/ folder; Folders = any leaves them free (a trusted author's files).

with_include_roots(any, Goal) :-
    !,
    setup_call_cleanup(retractall(include_root_(_)), once(Goal), retractall(include_root_(_))).
with_include_roots(Folders, Goal) :-
    absolute_file_name(midca_kb('.'), Kb, [file_type(directory), solutions(first)]),
    setup_call_cleanup(forall(member(F, [Kb|Folders]), assertz(include_root_(F))),
                       once(Goal),
                       retractall(include_root_(_))).

outside_roots(Path0, Roots) :-
    findall(R, include_root_(R), Roots),
    Roots \== [],
    ( read_link(Path0, _, Path) -> true ; Path = Path0 ),
    \+ ( member(R, Roots), atom_concat(R, Rest, Path), sub_atom(Rest, 0, 1, _, '/') ).

include_file(kb(Rel), _, Path) :-
    !,
    with_extension(Rel, Rel1),
    absolute_file_name(midca_kb(Rel1), Path, [solutions(first)]).
include_file(Rel, File, Path) :-
    ( atom(Rel) ; string(Rel) ),
    !,
    with_extension(Rel, Rel1),
    file_directory_name(File, Dir),
    absolute_file_name(Rel1, Path, [relative_to(Dir)]).

with_extension(Rel0, Rel) :-
    format(atom(Rel1), '~w', [Rel0]),
    (   file_name_extension(_, '', Rel1)
    ->  file_name_extension(Rel1, pl, Rel)
    ;   Rel = Rel1
    ).

:- module(midca_agent,
          [ % Goals
            agent_schedule/3,        % +Module, -Goals, -Repeats
            agent_exogenous/4,       % +Module, +State, +Cycle, -Goals
            agent_learned/3,         % +Module, +State, -Goals
            agent_priority/4,        % +Module, +State, +Goal, -Priority
            agent_weaker/4,          % +Module, +State, +Goal, -Weaker
            agent_strategies/3,      % +Module, -Strategies, -Default
                                     % Evaluation
            agent_value/4,           % +Module, +State, +Goal, -Value
            agent_achieved_effects/5, % +Module, +State, +Goal, -Deletes, -Adds
            agent_tallies/2,         % +Module, -Names
            agent_counted/5,         % +Module, +State, +Kind, +Subject, -Names
                                     % Parameters
            agent_init_parameters/1, % +Module
            agent_parameters/2,      % +Module, -Parameters
            agent_set_parameter/3,   % +Module, +Name, +Value
            agent_reads_begin/1,     % +Module
            agent_reads_end/3,       % +Module, +Stop, -Names
                                     % The world
            agent_chances/4,         % +Module, +State, +Cycle, -Chances
                                     % Experiments
            agent_read_experiment/2, % +File, -Experiment
                                     % On a robot
            robot_unseen/3,          % +Module, +State, -Kept
            robot_perceived/5,       % +Module, +State, +Poses, +Held, -Atoms
            robot_skills_of/4,       % +Module, +State, +Action, -Skills
            robot_pieces/3,          % +Module, +State, -Pieces
                                     % Checks
            agent_lint/2             % +Module, -Findings
          ]).
:- use_module(library(apply)).
:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(yall)).
:- use_module(midca_pl(source), [collect_findings/2, note/5, source/5]).
:- use_module(midca_pl(state), [kb_set_state/3]).
:- use_module(midca_pl(util), [term_text/2, text_term/2, message_text/2]).
:- use_module(midca_pl(limits), [call_rule/3, rule_place/3]).

/** <module> The agent's vocabulary: goals, evaluation and parameters, with defaults

What the dual cycle needs to know about a domain, asked through one
predicate each, so that the engine names no domain's predicate.  Every
clause a domain may give is optional; the default is documented with each
predicate here and in kb/README.md ("Running your own domain as an agent").

Goals and literals cross from Python as texts (`on(c,b)`, `not(free(x))`)
and go back as texts.  The state is set first, so that a domain's rules see
the state they are about.  An error raised inside a domain's own rule is
rethrown as `error(midca_rule(Pred, Place, Message), _)`, whose message
names the rule and its file and line, so that no raw Prolog error reaches
a user; so are an answer of the wrong kind (answer/4) and a rule that does
not end (limits.pl's call_rule/3).
*/

%   What a domain's rule did wrong, named with the rule and where it is.
:- multifile prolog:message//1.
prolog:message(error(midca_answer(PI, Place, Value, Type), _)) -->
    { answer_text(Value, Text), expected(Type, Expected) },
    [ '~w~w answered ~w where ~w was expected'-[PI, Place, Text, Expected] ].

%   answer(+M, +PI, +Value, +Type): Value, a domain's rule's answer, is of
%   Type (library(error)'s types), else an error names the rule.
answer(M, PI, Value, Type) :-
    (   is_of_type(Type, Value)
    ->  true
    ;   rule_place(M, PI, Place),
        throw(error(midca_answer(PI, Place, Value, Type), _))
    ).

answer_text(Value, Text) :-
    format(string(Text0), "~W", [Value, [quoted(true), max_depth(8)]]),
    (   string_length(Text0, L), L > 200
    ->  sub_string(Text0, 0, 200, _, Head), string_concat(Head, "...", Text)
    ;   Text = Text0
    ).

expected(list(callable), "a list of literals") :- !.
expected(between(L, H), Text) :- !, format(string(Text), "a number from ~w to ~w", [L, H]).
expected(integer, "an integer") :- !.
expected(number, "a number") :- !.
expected(Type, Text) :- format(string(Text), "~w", [Type]).

defines(M, Name/Arity) :-
    current_predicate(M:Name/Arity).

%   atom_of(+Text, -Atom): a name that may come from Python as a string.
atom_of(Text, Atom) :-
    (   string(Text) -> atom_string(Atom, Text) ; Atom = Text ).

texts(Terms, Texts) :-
    maplist(term_text, Terms, Texts).

goal_terms(Texts, Terms) :-
    maplist(text_term, Texts, Terms).

                 /*******************************
                 *             GOALS            *
                 *******************************/

%!  agent_schedule(+Module, -Goals, -Repeats) is det.
%
%   Goals are the exogenous goals of the domain's scheduled_goal(N, Goal),
%   in the order of N, each a list of literal texts; Repeats is true when
%   the domain declares schedule(repeat) (after the last goal the first
%   comes again), else false.  Without scheduled_goal/2, Goals is [].

agent_schedule(M, Goals, Repeats) :-
    (   defines(M, scheduled_goal/2)
    ->  findall(N-G, call_rule(M, scheduled_goal/2, scheduled_goal(N, G)), Pairs0),
        keysort(Pairs0, Pairs),
        pairs_values_checked(M, Pairs, Goals0),
        maplist(texts, Goals0, Goals)
    ;   Goals = []
    ),
    (   defines(M, schedule/1), call_rule(M, schedule/1, schedule(repeat)) -> Repeats = true
    ;   Repeats = false
    ).

pairs_values_checked(_, [], []).
pairs_values_checked(M, [_-G|Ps], [G|Gs]) :-
    answer(M, scheduled_goal/2, G, list(callable)),
    pairs_values_checked(M, Ps, Gs).

%!  agent_exogenous(+Module, +State, +Cycle, -Goals) is det.
%
%   Goals are the goals the domain's exogenous_goal(Cycle, Goal) gives in
%   State at Cycle; [] without exogenous_goal/2.

agent_exogenous(M, State, Cycle, Goals) :-
    (   defines(M, exogenous_goal/2)
    ->  kb_set_state(M, State, _),
        findall(Texts, ( call_rule(M, exogenous_goal/2, exogenous_goal(Cycle, G)),
                         answer(M, exogenous_goal/2, G, list(callable)), texts(G, Texts) ), Goals0),
        list_to_set(Goals0, Goals)
    ;   Goals = []
    ).

%!  agent_learned(+Module, +State, -Goals) is det.
%
%   Goals are the one-literal goals [G] that the learned rules
%   learned_goal(G) give in State; [] without learned_goal/1.

agent_learned(M, State, Goals) :-
    (   defines(M, learned_goal/1)
    ->  kb_set_state(M, State, _),
        findall([T], ( call_rule(M, learned_goal/1, learned_goal(G)), term_text(G, T) ), Goals0),
        list_to_set(Goals0, Goals)
    ;   Goals = []
    ).

%!  agent_priority(+Module, +State, +Goal, -Priority) is det.
%
%   Priority is the domain's goal_priority(Goal, P) in State (the first
%   answer), else 1.  Higher goals are pursued first.

agent_priority(M, State, Goal, Priority) :-
    goal_function(M, State, Goal, goal_priority, integer, 1, Priority).

%   goal_function(+M, +State, +Goal, +Name, +Type, +Default, -Value): the first
%   answer of the domain's Name(Goal, V) in State, which must be of Type;
%   Default without one.
goal_function(M, State, Goal, Name, Type, Default, Value) :-
    Head =.. [Name, G, V],
    (   defines(M, Name/2)
    ->  kb_set_state(M, State, _),
        goal_terms(Goal, G),
        (   call_rule(M, Name/2, Head) -> answer(M, Name/2, V, Type), Value = V ; Value = Default )
    ;   Value = Default
    ).

%!  agent_weaker(+Module, +State, +Goal, -Weaker) is semidet.
%
%   Weaker is the goal the domain's weaker_goal(Goal, Weaker) offers in
%   place of Goal, when the meta level judges Goal out of reach.

agent_weaker(M, State, Goal, Weaker) :-
    defines(M, weaker_goal/2),
    kb_set_state(M, State, _),
    goal_terms(Goal, G),
    call_rule(M, weaker_goal/2, weaker_goal(G, W)),
    !,
    answer(M, weaker_goal/2, W, list(callable)),
    texts(W, Weaker).

%!  agent_strategies(+Module, -Strategies, -Default) is det.
%
%   Strategies are Name-Sources pairs: the built-in strategies exogenous
%   ([exogenous]), statistical ([exogenous, learned]) and gda ([exogenous,
%   explanation]), then those the domain's strategy(Name, Sources) adds or
%   redefines.  Default is the domain's default_strategy(Name), else gda.

agent_strategies(M, Strategies, Default) :-
    findall(N-S, builtin_strategy(N, S), Builtin),
    (   defines(M, strategy/2)
    ->  findall(N-S, call_rule(M, strategy/2, strategy(N, S)), Own)
    ;   Own = []
    ),
    exclude(redefined(Own), Builtin, Kept),
    append(Kept, Own, Strategies),
    (   defines(M, default_strategy/1), call_rule(M, default_strategy/1, default_strategy(D))
    ->  Default = D
    ;   Default = gda
    ).

redefined(Own, Name-_) :-
    memberchk(Name-_, Own).

builtin_strategy(exogenous, [exogenous]).
builtin_strategy(statistical, [exogenous, learned]).
builtin_strategy(gda, [exogenous, explanation]).

                 /*******************************
                 *           EVALUATION         *
                 *******************************/

%!  agent_value(+Module, +State, +Goal, -Value) is det.
%
%   Value is what achieving Goal is worth in State, the state in which it
%   was just achieved: the domain's goal_value(Goal, V), else 0.

agent_value(M, State, Goal, Value) :-
    goal_function(M, State, Goal, goal_value, number, 0, Value).

%!  agent_achieved_effects(+Module, +State, +Goal, -Deletes, -Adds) is det.
%
%   What the world does when the agent achieves Goal in State: the
%   domain's achieved_effects(Goal, Del, Add) (texts), else nothing.

agent_achieved_effects(M, State, Goal, Deletes, Adds) :-
    (   defines(M, achieved_effects/3)
    ->  kb_set_state(M, State, _),
        goal_terms(Goal, G),
        (   call_rule(M, achieved_effects/3, achieved_effects(G, D, A))
        ->  answer(M, achieved_effects/3, D, list(callable)),
            answer(M, achieved_effects/3, A, list(callable)),
            texts(D, Deletes), texts(A, Adds)
        ;   Deletes = [], Adds = []
        )
    ;   Deletes = [], Adds = []
    ).

%!  agent_tallies(+Module, -Names) is det.
%
%   Names are the counters the domain's tally(Name, What) clauses declare,
%   in the order of their first clause: what a run's summary reports
%   besides the score.

agent_tallies(M, Names) :-
    (   defines(M, tally/2)
    ->  findall(N, ( clause(M:tally(N, _), _), atom(N) ), Names0),
        list_to_set(Names0, Names)
    ;   Names = []
    ).

%!  agent_counted(+Module, +State, +Kind, +Subject, -Names) is det.
%
%   Names are the tallies that count Subject in State: with Kind achieved,
%   Subject is a goal just achieved (a list of literal texts) and a tally
%   counts it when tally(Name, achieved(Goal)) holds; with Kind event,
%   Subject is an event of the world (a text), counted by
%   tally(Name, event(Event)).

agent_counted(M, State, Kind0, Subject, Names) :-
    atom_of(Kind0, Kind),
    must_be(oneof([achieved, event]), Kind),
    (   defines(M, tally/2)
    ->  kb_set_state(M, State, _),
        (   Kind == achieved -> goal_terms(Subject, S) ; text_term(Subject, S) ),
        What =.. [Kind, S],
        findall(N, call_rule(M, tally/2, tally(N, What)), Names0),
        list_to_set(Names0, Names)
    ;   Names = []
    ).

                 /*******************************
                 *           PARAMETERS         *
                 *******************************/

%!  agent_init_parameters(+Module) is det.
%
%   Give every parameter of Module its default: param(Name, Default) for
%   each parameter(Name, Type, Default, Doc).  Done when a domain is loaded,
%   so that its rules can read their parameters outside a run too.

agent_init_parameters(M) :-
    retractall(M:param(_, _)),
    (   defines(M, parameter/4)
    ->  forall(clause(M:parameter(N, _, D, _), true), assertz(M:param(N, D)))
    ;   true
    ),
    (   current_predicate_wrapper(M:param(_, _), midca_reads, _, _)
    ->  true
    ;   wrap_predicate(M:param(Name, _), midca_reads, Own, ( noted(M, Name), Own ))
    ).

%!  agent_reads_begin(+Module) is det.
%!  agent_reads_end(+Module, +Stop, -Names) is det.
%
%   Names are the parameters Module's rules read (param/2) since
%   agent_reads_begin/1, in any thread, `*` among them for a rule that
%   asked for any parameter (param(X, V)); with Stop true, noting ends.
%   An answer midca remembers (midca/logic/domain.py, Domain.recall)
%   depends on the values of those parameters only, not on those the rules
%   it ran never read (a plan does not change with the chance of an event).

:- dynamic reading_/1, read_/2.

agent_reads_begin(M) :-
    retractall(read_(M, _)),
    (   reading_(M) -> true ; assertz(reading_(M)) ).

agent_reads_end(M, Stop, Names) :-
    findall(N, read_(M, N), Names),
    (   Stop == true
    ->  retractall(reading_(M)),
        retractall(read_(M, _))
    ;   true
    ).

:- multifile midca_load:unloading/1.
midca_load:unloading(M) :-
    retractall(reading_(M)),
    retractall(read_(M, _)).

noted(M, Name) :-
    (   reading_(M)
    ->  ( atom(Name) -> N = Name ; N = '*' ),
        (   read_(M, N) -> true ; assertz(read_(M, N)) )
    ;   true
    ).

%!  agent_parameters(+Module, -Parameters) is det.
%
%   Parameters lists the domain's parameter(Name, Type, Default, Doc) as
%   dicts with keys name, type (text), default, doc and value (what
%   param(Name, Value) says now).

agent_parameters(M, Parameters) :-
    (   defines(M, parameter/4)
    ->  findall(_{name:N, type:TT, default:D, doc:Doc, value:V},
                ( clause(M:parameter(N, T, D, Doc0), true),
                  term_text(T, TT), text_doc(Doc0, Doc),
                  ( catch(M:param(N, V0), _, fail) -> V = V0 ; V = D ) ),
                Parameters)
    ;   Parameters = []
    ).

text_doc(Doc, Text) :-
    (   string(Doc) -> Text = Doc ; term_text(Doc, Text) ).

%!  agent_set_parameter(+Module, +Name, +Value) is det.
%
%   Make Value (a number, or a text read as a Prolog term) what
%   param(Name, V) says in Module.  Throws existence_error for a name the
%   domain does not declare and type_error or domain_error for a value
%   its type refuses.

agent_set_parameter(M, Name0, Value0) :-
    atom_of(Name0, Name),
    (   clause(M:parameter(Name, Type, _, _), true)
    ->  true
    ;   existence_error(parameter, Name)
    ),
    text_term(Value0, Value1),
    must_be(Type, Value1),
    coerce(Type, Value1, Value),
    retractall(M:param(Name, _)),
    assertz(M:param(Name, Value)).

%   coerce(+Type, +Value0, -Value): an integer where a float is wanted.
coerce(between(L, _), V0, V) :- float(L), integer(V0), !, V is float(V0).
coerce(float, V0, V) :- integer(V0), !, V is float(V0).
coerce(_, V, V).

                 /*******************************
                 *           THE WORLD          *
                 *******************************/

%!  agent_chances(+Module, +State, +Cycle, -Chances) is det.
%
%   Chances are P-Events pairs, one for each answer of the domain's
%   chance(Cycle, P, Events) in State: this cycle, with probability P, one
%   of Events (event/4 heads, as texts) happens.  [] without chance/3.

agent_chances(M, State, Cycle, Chances) :-
    (   defines(M, chance/3)
    ->  kb_set_state(M, State, _),
        findall(P-Texts, ( call_rule(M, chance/3, chance(Cycle, P, Es)),
                           answer(M, chance/3, P, between(0.0, 1.0)),
                           answer(M, chance/3, Es, list(callable)), texts(Es, Texts) ), Chances)
    ;   Chances = []
    ).

                 /*******************************
                 *          EXPERIMENTS         *
                 *******************************/

%!  agent_read_experiment(+File, -Experiment) is det.
%
%   Read an experiment file (a domain's experiments/Name.pl) as data: its
%   facts become the keys of the dict Experiment (title, vary, strategies,
%   seeds, cycles, metric, x_label, y_label, figure), texts as strings and
%   lists of terms as lists of texts or numbers.  Nothing in the file is
%   run.  Problems are the dict's findings (as kb_load/4's).

agent_read_experiment(File, Experiment) :-
    setup_call_cleanup(open(File, read, S), read_facts(S, File, Facts, Findings), close(S)),
    dict_pairs(Experiment0, experiment, Facts),
    Experiment = Experiment0.put(findings, Findings).

read_facts(S, File, Facts, Findings) :-
    catch(read_term(S, T, [term_position(P), syntax_errors(error)]), E, true),
    (   nonvar(E)
    ->  syntax_line(E, Line),
        message_text(E, Msg),
        Findings = [_{severity:error, file:File, line:Line, message:Msg}|Findings1],
        read_facts(S, File, Facts, Findings1)
    ;   T == end_of_file
    ->  Facts = [], Findings = []
    ;   stream_position_data(line_count, P, Line),
        (   experiment_fact(T, Key, Value)
        ->  Facts = [Key-Value|Facts1], Findings = Findings1
        ;   format(string(Msg), "not a fact of an experiment file: ~q (known: ~w)",
                   [T, "title/1, vary/2, strategies/1, seeds/1, cycles/1, metric/1, x_label/1, y_label/1, figure/1"]),
            Facts = Facts1,
            Findings = [_{severity:error, file:File, line:Line, message:Msg}|Findings1]
        ),
        read_facts(S, File, Facts1, Findings1)
    ).

syntax_line(error(_, stream(_, Line, _, _)), Line) :- !.
syntax_line(error(_, file(_, Line, _, _)), Line) :- !.
syntax_line(_, 0).

experiment_fact(title(T), title, S) :- text_string(T, S).
experiment_fact(x_label(T), x_label, S) :- text_string(T, S).
experiment_fact(y_label(T), y_label, S) :- text_string(T, S).
experiment_fact(figure(T), figure, S) :- text_string(T, S).
experiment_fact(metric(M), metric, S) :- atom(M), atom_string(M, S).
experiment_fact(seeds(N), seeds, N) :- integer(N).
experiment_fact(cycles(N), cycles, N) :- integer(N).
experiment_fact(strategies(L), strategies, Ss) :- is_list(L), maplist(text_string, L, Ss).
experiment_fact(vary(Name, Values), vary, [S, Values]) :-
    atom(Name), atom_string(Name, S), is_list(Values), maplist(number, Values).

text_string(T, S) :-
    (   string(T) -> S = T ; atom(T) -> atom_string(T, S) ).

                 /*******************************
                 *           ON A ROBOT         *
                 *******************************/

%!  robot_unseen(+Module, +State, -Kept) is det.
%
%   Kept are the atoms of State that the domain's perceivable/1 does not
%   claim: what a view of the robot cannot tell, kept as believed.  Without
%   perceivable/1 the robot is taken to see nothing of the state.

robot_unseen(M, State, Kept) :-
    (   defines(M, perceivable/1)
    ->  include(unseen(M), State, Kept)
    ;   Kept = State
    ).

unseen(M, Text) :-
    text_term(Text, A),
    \+ call_rule(M, perceivable/1, perceivable(A)).

%!  robot_perceived(+Module, +State, +Poses, +Held, -Atoms) is det.
%
%   Atoms (texts) are what the domain's perceived(Poses, Held, Atoms) makes
%   of a view in State (what the robot cannot see, such as the types):
%   Poses a list of [Name, X, Y, Z] (metres), Held the names of the pieces
%   held.  Names arrive as texts and are made atoms.

robot_perceived(M, State, Poses0, Held0, Atoms) :-
    kb_set_state(M, State, _),
    maplist([[N0, X, Y, Z], pose(N, X, Y, Z)]>>atom_of(N0, N), Poses0, Poses),
    maplist(atom_of, Held0, Held),
    (   call_rule(M, perceived/3, perceived(Poses, Held, Atoms0)) -> true
    ;   Atoms0 = []
    ),
    texts(Atoms0, Atoms).

%!  robot_skills_of(+Module, +State, +Action, -Skills) is det.
%
%   Skills are the robot skills the domain's robot_skills(Action, Skills)
%   gives for Action in State, each [Name, Args] with names as texts; []
%   when it gives none (the action is done without the robot).

robot_skills_of(M, State, Action, Skills) :-
    (   defines(M, robot_skills/2)
    ->  kb_set_state(M, State, _),
        text_term(Action, A),
        (   call_rule(M, robot_skills/2, robot_skills(A, Skills0))
        ->  maplist([[N, Args0], [NT, Args]]>>(term_text(N, NT), maplist(term_text, Args0, Args)),
                    Skills0, Skills)
        ;   Skills = []
        )
    ;   Skills = []
    ).

%!  robot_pieces(+Module, +State, -Pieces) is det.
%
%   Pieces are [Name, Shape, Width, Height, Colour] for each answer of the
%   domain's robot_piece/5 in State (names, shapes and colours as texts);
%   [] without robot_piece/5.

robot_pieces(M, State, Pieces) :-
    (   defines(M, robot_piece/5)
    ->  kb_set_state(M, State, _),
        findall([NT, ST, W, H, CT],
                ( call_rule(M, robot_piece/5, robot_piece(N, S, W, H, C)),
                  term_text(N, NT), term_text(S, ST), term_text(C, CT) ), Pieces)
    ;   Pieces = []
    ).


                 /*******************************
                 *             CHECKS           *
                 *******************************/

%!  agent_lint(+Module, -Findings) is det.
%
%   Findings (as kb_load/4's) about the agent's clauses of Module that
%   loading cannot see: a parameter whose type or default is wrong, a
%   strategy naming an unknown goal source, a tally that counts neither
%   achieved goals nor events or bears the name of a summary field, a
%   schedule that is neither repeat nor once.  The arities are checked
%   when the domain is loaded.

agent_lint(M, Findings) :-
    collect_findings(forall(source(M, C, File, Line, _), ignore(lint_clause(C, File, Line))),
                     Findings).

lint_clause(parameter(N, T, D, Doc), File, Line) :-
    (   \+ atom(N)
    ->  note(error, File, Line, "parameter/4: the name ~q is not an atom", [N])
    ;   \+ catch(is_of_type(T, D), _, fail)
    ->  (   catch(is_of_type(T, D), E, true), nonvar(E)
        ->  note(error, File, Line, "parameter ~w: ~q is not a type of library(error) (such as between(0.0,1.0), nonneg, positive_integer, atom, boolean, oneof(List))", [N, T])
        ;   note(error, File, Line, "parameter ~w: its default ~q is not of its type ~q", [N, D, T])
        )
    ;   \+ ( string(Doc) ; atom(Doc) )
    ->  note(error, File, Line, "parameter ~w: the documentation (4th argument) must be a string", [N])
    ).
lint_clause(strategy(N, Sources), File, Line) :-
    (   \+ is_list(Sources)
    ->  note(error, File, Line, "strategy ~w: the goal sources must be a list", [N])
    ;   member(S, Sources), \+ memberchk(S, [exogenous, learned, explanation])
    ->  note(error, File, Line, "strategy ~w: unknown goal source ~q (known: exogenous, learned, explanation)", [N, S])
    ).
lint_clause((tally(N, W) :- _), File, Line) :- lint_tally(N, W, File, Line).
lint_clause(tally(N, W), File, Line) :- lint_tally(N, W, File, Line).
lint_clause(schedule(S), File, Line) :-
    \+ memberchk(S, [repeat, once]),
    note(error, File, Line, "schedule/1 is schedule(repeat) or schedule(once), not ~q", [S]).

lint_tally(N, W, File, Line) :-
    (   \+ atom(N)
    ->  note(error, File, Line, "tally/2: the name ~q is not an atom", [N])
    ;   memberchk(N, [domain, score, counters, cycles, strategy, meta, parameters, planner,
                      goals, meta_actions, unexplained, actions, events])
    ->  note(error, File, Line, "tally ~w: a run's summary has a field of that name already; choose another", [N])
    ;   \+ ( nonvar(W), ( W = achieved(_) ; W = event(_) ) )
    ->  copy_term(W, Shown), numbervars(Shown, 0, _, [singletons(true)]),
        note(error, File, Line, "tally ~w: it counts achieved(Goal) or event(Event), not ~W",
             [N, Shown, [quoted(true), numbervars(true)]])
    ).

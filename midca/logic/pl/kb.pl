:- module(midca_kb, []).
:- reexport(midca_pl(load),                     % Loading a domain
            [ kb_load/4,                        % +Name, +Files, -Module, -Findings
              kb_load/5,                        % +Name, +Files, +Options, -Module, -Findings
              kb_unload/1,                      % +Module
              kb_idle/2                         % +Module, -Files
            ]).
:- reexport(midca_pl(problem),                  % Problem files
            [ kb_read_problem/2,                % +File, -Problem
              kb_generate/4                     % +Module, +Size, +Seed, -Result
            ]).
:- reexport(midca_pl(state),                    % The state and the goal
            [ kb_set_state/3,                   % +Module, +Atoms, -Errors
              kb_set_state/4,                   % +Module, +Text, +Count, -Errors
              kb_check_atoms/3,                 % +Module, +Literals, -Errors
              kb_untyped/2,                     % +Module, -Missing
              kb_state/2,                       % +Module, -Atoms
              kb_set_goal/3,                    % +Module, +Goal, -Errors
              kb_set_goal/4,                    % +Module, +Text, +Count, -Errors
              kb_stacks/3,                      % +Module, +State, -Stacks
              kb_picture/4                      % +Module, +State, -Lines, -Rest
            ]).
:- reexport(midca_pl(gamma),                    % γ, and questions about a state
            [ kb_apply/4,                       % +Module, +State, +Actions, -Result
              kb_apply_event/4,                 % +Module, +State, +Event, -Result
              kb_validate/5,                    % +Module, +State, +Actions, +Goal, -Result
              kb_unmet/4,                       % +Module, +State, +Goal, -Unmet
              kb_ask/5                          % +Module, +State, +Query, +Max, -Answers
            ]).
:- reexport(midca_pl(compile),                  % What a domain defines
            [ kb_describe/2,                    % +Module, -Summary
              kb_events/2                       % +Module, -Events
            ]).
:- reexport(midca_pl(ground),                   % Grounding for ASP
            [ ground_actions/2,                 % +Module, -Result
              ground_events/2,                  % +Module, -Result
              ground_events_for/3,              % +Module, +Literals, -Result
              changing_predicates/2,            % +Module, -PIs
              event_predicates/2                % +Module, -PIs
            ]).
:- reexport(midca_pl(agent),                    % The agent's vocabulary, with defaults
            [ agent_schedule/3, agent_exogenous/4, agent_learned/3, agent_priority/4,
              agent_weaker/4, agent_strategies/3, agent_value/4, agent_achieved_effects/5,
              agent_tallies/2, agent_counted/5, agent_init_parameters/1, agent_parameters/2,
              agent_set_parameter/3, agent_reads_begin/1, agent_reads_end/3, agent_chances/4, agent_read_experiment/2,
              robot_unseen/3, robot_perceived/5, robot_skills_of/4, robot_pieces/3,
              agent_lint/2
            ]).
:- reexport(midca_pl(util),                     % Atoms as text
            [ term_text/2                       % ?Term, ?Text
            ]).

/** <module> The knowledge base as Python calls it

midca's Python (midca.domain, the planners, the explainer) calls only the
predicates exported here; midca.prolog loads this one module into `user`.
Each predicate is defined, and documented, in the module named above it:

  - load.pl: a domain's files read into a module of its own;
  - problem.pl: problem files, and the generator's writer;
  - state.pl: the declared predicates, the state and the goal;
  - gamma.pl: γ over the compiled operators, and queries over a state;
  - compile.pl: operators, events and methods compiled for the planners;
  - ground.pl: operators and events grounded for ASP;
  - agent.pl: what the dual cycle asks of a domain (goals, evaluation,
    parameters, the world, experiments, a robot), with defaults;
  - util.pl: atoms as text, the goal walker, errors as text, worker threads.

source.pl (the source store and the findings) and lint.pl serve the
others.  Everything that crosses to Python is plain data (texts, numbers,
lists, dicts); a finding in a user's file is data too, any other error is
thrown (library(error)) and arrives in Python as janus's PrologError.
*/

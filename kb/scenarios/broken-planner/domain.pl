/** <module> The broken-planner scenario of MIDCA 1.3's meta level

The arsonist world whose HTN methods for tower goals are broken: the HTN
planner reaches an impasse on the first tower goal.  The meta level is
expected to notice the impasse, explain it by the planner's flawed
behaviour, and replace the planner by the ASP planner, after which the
agent goes on building towers.
*/
:- include(kb('domains/arsonist/domain.pl')).
:- include(kb('domains/arsonist/agent.pl')).
:- include(kb('domains/arsonist/robot.pl')).           % for --robot sim|ros

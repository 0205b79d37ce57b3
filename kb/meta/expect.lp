% Expectations of the meta level over the trace of the object level.
%
% Input: fact(F) for each trace fact of the object level's last phase
%        (an external; the vocabulary is declared below).
% Output: anomaly(L): a literal observed against expectation, which the
%         meta level explains with explain.lp.

% --- input: the trace facts a phase record may give ---------------------------------
#external fact(phase(P)) : phase_name(P).
#external fact(goal_selected).
#external fact(plan_found).
#external fact(discrepancy).
#external fact(discrepancy_explained).
#external fact(pursued_long).
phase_name(interpret; intend; plan).     % the phases the expectations speak of

% --- expectations ---------------------------------------------------------------------
% A Plan phase with a goal is expected to return a plan.
anomaly(neg(plan_found)) :- fact(phase(plan)), fact(goal_selected), not fact(plan_found).
% A discrepancy is expected to be followed by an explanation.
anomaly(neg(discrepancy_explained)) :- fact(phase(interpret)), fact(discrepancy),
                                       not fact(discrepancy_explained).
% A goal is expected to be achieved within a bounded number of cycles.
anomaly(neg(progress)) :- fact(phase(intend)), fact(pursued_long).

% --- display --------------------------------------------------------------------------
#show anomaly/1.

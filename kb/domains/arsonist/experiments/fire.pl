% The paper's Figure 4: score against fire probability, for each strategy.
% Run it with `midca experiment arsonist fire` (kb/README.md, "Experiments").

title("Performance as a function of fire probability (MIDCA 1.3, Figure 4)").
vary(fire_probability, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]).
strategies([exogenous, statistical, gda]).
seeds(10).
cycles(75).
metric(score).
x_label("probability that a block catches fire, each cycle").
figure("figure4.png").

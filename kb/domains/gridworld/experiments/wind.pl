% Corners visited against the wind, for each strategy.
% Run it with `midca experiment gridworld wind`.

title("Visits to the corners as a function of the wind").
vary(wind_probability, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]).
strategies([exogenous, statistical, gda]).
seeds(5).
cycles(75).
metric(visits).
x_label("probability of a gust, each cycle").
figure("wind.png").

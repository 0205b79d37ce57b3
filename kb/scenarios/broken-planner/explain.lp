% The arsonist world's explanation patterns, unchanged.
#include "../../domains/arsonist/explain.lp".

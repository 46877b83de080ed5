# evosax's simple genetic algorithm (Such et al. 2017): the better half of each generation
# breeds the next by uniform crossover and Gaussian mutation of std_init (optimiser units,
# one unit = a parameter's scale); no elite is carried over unevaluated.
strategy: SimpleGA
std_init: 0.5
params:
  crossover_rate: 0.5
# Told fitness - bound_penalty * (squared distance outside the bounds, optimiser units).
bound_penalty: 1.0

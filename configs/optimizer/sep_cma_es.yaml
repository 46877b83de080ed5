# Separable (diagonal) CMA-ES: cheaper updates for high-dimensional layers.
strategy: Sep_CMA_ES
std_init: 1.0
# Told fitness - bound_penalty * (squared distance outside the bounds, optimiser units):
# keeps the search inside the box, where fitness is flat past a bound (0 turns it off).
bound_penalty: 1.0

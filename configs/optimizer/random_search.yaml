# Uniform random search inside the layer's box (evosax RandomSearch): the baseline every
# learner must beat at equal evaluations.
strategy: RandomSearch
std_init: 1.0            # only where a coordinate is unbounded: normal samples of this std
bound_penalty: 1.0

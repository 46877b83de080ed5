# Batched Nelder-Mead (oll.learners.NelderMead): the population // 4 worst vertices move at
# once, each with its reflection, expansion and two contractions evaluated as one batch;
# initial simplex x0 +- init_step * (box width) per coordinate (Cherubini et al.: 0.2).
# Needs a population >= 4.
strategy: NelderMead
std_init: 1.0            # only where a coordinate is unbounded: counts as 4 * std_init wide
params:
  init_step: 0.2
  reflection: 1.0
  expansion: 2.0
  contraction: 0.5
  shrink: 0.5
bound_penalty: 1.0

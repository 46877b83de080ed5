# Kohl-Stone finite-difference policy gradient (oll.learners.PolicyGradient), Cherubini et
# al.'s settings: perturbations of +-epsilon * (box width) per coordinate, a normalised step
# of eta perturbation units per generation; the population is the number of policies p.
strategy: PolicyGradient
std_init: 1.0            # only where a coordinate is unbounded: counts as 4 * std_init wide
params:
  epsilon: 0.1
  eta: 3.0
bound_penalty: 1.0

# Cherubini et al.'s comparison on the analytic benchmark: GA, Nelder-Mead and policy
# gradient (and CMA-ES) in each layer of the layered curriculum (Sub_A, Sub_B, then Joint
# reopening the seam) against all 50 parameters learned at once, equal budgets of
# 10 evaluations per open parameter and layer (the paper's rule).
#   python scripts/learner_study.py cherubini_synthetic
structures:                     # name: curriculum file (configs/curriculum/<file>.yaml)
  layered: synthetic
  at_once: synthetic_at_once
learners: [simple_ga, nelder_mead, policy_gradient, cma_es]   # configs/optimizer/<name>.yaml
seeds: [0, 1, 2, 3, 4]
evaluations_per_parameter: 10   # Cherubini's budget rule; null keeps the curricula's budgets
population: 16                  # every layer, every learner (equal evaluations per generation)
scenarios: null                 # null keeps the curricula's
heldout_seed: 1

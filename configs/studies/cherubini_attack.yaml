# Cherubini et al.'s study on our Nao (GPU): GA, Nelder-Mead, policy gradient and CMA-ES in
# each layer of the attacking task (approach gait 27, ball approach 7, kick 35 parameters)
# against all 69 learned at once, 10 evaluations per open parameter and layer, 8 scenarios
# per evaluation (Cherubini averaged 3 trials).
#   python scripts/learner_study.py cherubini_attack
structures:
  layered: attack_layered
  at_once: attack_at_once
learners: [simple_ga, nelder_mead, policy_gradient, cma_es]
seeds: [0, 1, 2]
evaluations_per_parameter: 10
population: 16
scenarios: null
heldout_seed: 1
batched: true                   # every layer's learners and seeds in one program (GPU)

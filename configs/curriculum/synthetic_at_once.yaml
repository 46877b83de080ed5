# The analytic benchmark's joint behaviour learned all at once: every parameter of a, b and
# the seam block in one layer on the joint task, with the layered curriculum's total budget
# (150 + 150 + 60 generations). The baseline of the layered-vs-all-at-once comparison
# (Cherubini et al.): `python scripts/learner_study.py cherubini_synthetic`.
name: synthetic_at_once
layer_defaults: {population: 16, scenarios: 2}
blocks:
  a: {size: 24, lower: -5, upper: 5, scale: 0.5}
  b: {size: 24, lower: -5, upper: 5, scale: 0.5}
  seam: {size: 2, lower: -3, upper: 3, scale: 0.5}
layers:
  - {name: All, id: L1.1, task: synthetic_joint, open: [a, b, seam], generations: 360,
     task_options: {blocks: [a, b], target_seeds: [1, 2], seam_block: seam, seam_dims: 3}}

# Analytic layered benchmark (oll.synthetic): two independently learned sub-behaviours a, b,
# then a joint layer that adds coupling parameters and reopens only the seam (CILB + PCLL).
# The variants below give the same joint layer as SLL (freeze all) and CLL (reopen all),
# for equal-budget comparisons: `python scripts/train.py variant=sll`.
name: synthetic
layer_defaults: {population: 16, scenarios: 2}
blocks:
  a: {size: 24, lower: -5, upper: 5, scale: 0.5}
  b: {size: 24, lower: -5, upper: 5, scale: 0.5}
  seam: {size: 2, lower: -3, upper: 3, scale: 0.5}
layers:
  - {name: Sub_A, id: L1.1, task: synthetic_sub, open: [a], generations: 150,
     task_options: {block: a, target_seed: 1}}
  - {name: Sub_B, id: L1.2, task: synthetic_sub, open: [b], generations: 150,
     task_options: {block: b, target_seed: 2}}
  - {name: Joint, id: L2.1, task: synthetic_joint, uses: [Sub_A, Sub_B], generations: 60,
     open: [seam], reopen: ["a[0:3]", "b[0:3]"],
     task_options: {blocks: [a, b], target_seeds: [1, 2], seam_block: seam, seam_dims: 3}}
variants:
  seam: {}
  sll: {Joint: {reopen: []}}
  cll: {Joint: {reopen: [a, b]}}
  # CLL's mask learned from scratch: a and b start from their defaults, not Sub_A's and
  # Sub_B's learned values (Leottau et al.'s baseline; docs/studies.md)
  scratch: {Joint: {reopen: [a, b], fresh: [a, b]}}
  # the seam chosen automatically (oll.seams: sensitivity, then a race of candidate masks)
  # among all of a and b, instead of by the designer
  auto: {Joint: {seam: auto, reopen: [a, b]}}

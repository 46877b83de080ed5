"""Training tasks of the Booster T1 in MJX, declared with ``oll.tasks`` (the T1 curriculum,
configs/curriculum/t1.yaml, names this package in its ``task_packages``).

One module per task family: ``getup`` (t1_getup_front, t1_getup_back: the fall simulated in
the trial, minus the getup time), ``walk`` (t1_walk_to_target: the walk engine with the
learned walk set, progress toward a target with a fall penalty), ``kick`` (t1_kick: from
behind the ball with at least 1.5 cm clearance, the ball's forward travel with fall and miss
penalties). Shared: ``common`` (the MJX world, rollout, measurements, batched evaluation),
``blocks`` (real defaults, bounds and scales of the curriculum's skill and walk blocks).
"""
from envs.booster.tasks import blocks, getup, kick, walk  # noqa: F401  (registers tasks)

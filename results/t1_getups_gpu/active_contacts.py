"""Exploration record (not project code): the T1 getup task's MJX fitness over N scenarios
(key 3) and the most contacts touching (dist < 0) at any cycle's end in any of them, with
the task's own physics (today: self-collision, air, the 48 deepest contacts kept).

    python results/t1_getups_gpu/active_contacts.py Back|Front N library|PARAM_FILE

It wraps ``envs.booster.tasks.common.rollout`` so that every cycle's record also counts the
touching contacts, and prints one line.
"""
import sys

import jax
import jax.numpy as jnp
import numpy as np
from anatomy_c import T1_CURRICULUM  # this folder's tools share it (run as a script here)

from envs.booster.tasks import common
from envs.tasks.build import build_layer

SEEN = []
_ROLLOUT = common.rollout


def counting_rollout(mx, L, d0, policy, ps0, n_cycles, record):
    """common.rollout, recording the touching contacts too (their maximum goes to SEEN)."""
    def rec(d, obs, ps):
        return dict(record(d, obs, ps), n_active=jnp.sum(d._impl.contact.dist < 0))

    out, ps = _ROLLOUT(mx, L, d0, policy, ps0, n_cycles, rec)
    jax.debug.callback(lambda a: SEEN.append(int(np.max(a))), out["n_active"])
    return out, ps


def main():
    face, n, which = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    common.rollout = counting_rollout
    layer = f"T1_GetUp_{face}"
    cur, _, _, task = build_layer(T1_CURRICULUM, layer, scenarios=n)
    theta = np.asarray(cur.registry.defaults, np.float32)
    if which != "library":
        theta = cur.registry.read_param_files([which], theta=theta, strict=False)
    f, _ = jax.jit(task.evaluate)(jnp.asarray(theta, jnp.float32), jax.random.PRNGKey(3))
    jax.block_until_ready(f)
    print(f"{layer} {which} fitness {float(f):.4f} most touching contacts {max(SEEN)}",
          flush=True)


if __name__ == "__main__":
    main()

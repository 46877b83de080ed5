"""Are the getup tasks' after-skill stand gains a lever? CMA-ES (evosax) over the stand's
(crouch deg, ankle lean gain ka, ankle rate gain kr, hip lean gain kh) for one fixed getup
candidate, every candidate scored on the task's MuJoCo C trials (``balance_c.pitch_feedback``
through the task's ``replay_c``), started at the tasks' defaults (20, 1, 0.05, 0); then the
search mean and the defaults held out on another seed's trials.

    python results/t1_getups_gpu/stand_gains_c.py PARAMS [--generations 15] [--population 8]
        [--scenarios 32] [--seed 20261215] [--held-out-seed 20261216]

Prints one JSON line per generation and three at the end. Bounds: crouch [0, 30] deg,
ka [0, 3], kr [0, 0.3], kh [-1.5, 1.5]; candidates outside are scored clipped, minus 10 per
scale unit outside (linear; the layers' `optimizer.bound_penalty` is squared, in the same units).
"""
import functools
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from anatomy_c import build, summary, tool_parser
from balance_c import pitch_feedback

LOWER = np.array([0.0, 0.0, 0.0, -1.5])
UPPER = np.array([30.0, 3.0, 0.3, 1.5])
SCALE = np.array([5.0, 0.5, 0.05, 0.5])
DEFAULT = np.array([20.0, 1.0, 0.05, 0.0])  # T1GetupConfig.after_* (hip 0)


def score(task, theta, x, seed):
    """(C fitness, trials standing at the end) with the stand (crouch, ka, kr, kh) = x."""
    import jax

    g = np.clip(x, LOWER, UPPER)
    after = functools.partial(pitch_feedback, (g[1], g[2], g[3], g[0]))
    out = task.info["replay_c"](theta, jax.random.PRNGKey(seed), trace=True, after=after)
    return float(out["fitness"]), int(summary(out.pop("anatomy"))["standing_at_end"])


def main(argv=None):
    p = tool_parser(__doc__, held_out=True)
    p.add_argument("--generations", type=int, default=15)
    p.add_argument("--population", type=int, default=8)
    a = p.parse_args(argv)
    if a.generations < 1 or a.population < 2:
        raise SystemExit(f"error: need --generations >= 1 and --population >= 2, got "
                         f"{a.generations}, {a.population}")
    import jax
    import jax.numpy as jnp
    from evosax.algorithms import CMA_ES

    cur, _, task = build(a)
    theta = np.asarray(cur.registry.read_param_files([a.params]))
    es = CMA_ES(population_size=a.population, solution=jnp.zeros(4))
    hp = es.default_params.replace(std_init=1.0)
    state = es.init(jax.random.PRNGKey(0), jnp.zeros(4), hp)
    key = jax.random.PRNGKey(1)
    for gen in range(a.generations):
        key, k = jax.random.split(key)
        z, state = es.ask(k, state, hp)
        xs = DEFAULT + np.asarray(z) * SCALE
        t0 = time.time()
        res = [score(task, theta, x, a.seed) for x in xs]
        outside = (np.maximum(0, xs - UPPER) + np.maximum(0, LOWER - xs)) / SCALE
        f = np.array([r[0] for r in res]) - 10.0 * outside.sum(axis=1)
        state, _ = es.tell(k, z, jnp.asarray(-f), state, hp)  # evosax minimises
        i = int(f.argmax())
        print(json.dumps({"generation": gen + 1, "best": round(float(f[i]), 4),
                          "mean": round(float(f.mean()), 4), "best_x": xs[i].round(3).tolist(),
                          "best_standing": res[i][1],
                          "search_mean": (DEFAULT + np.asarray(state.mean) * SCALE).round(3).tolist(),
                          "s": round(time.time() - t0, 1)}), flush=True)
    mean = np.clip(DEFAULT + np.asarray(state.mean) * SCALE, LOWER, UPPER)
    for name, x, seed in (("search_mean", mean, a.seed), ("search_mean", mean, a.held_out_seed),
                          ("defaults", DEFAULT, a.held_out_seed)):
        f, n = score(task, theta, x, seed)
        print(json.dumps({name: x.round(3).tolist(), "seed": seed, "fitness_c": round(f, 4),
                          "standing_at_end": n, "of": a.scenarios}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

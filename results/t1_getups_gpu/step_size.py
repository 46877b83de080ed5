"""How fast a getup's task score falls away from a candidate: the mean MJX task score of
samples drawn around it at several search step sizes (CMA-ES's ``std_init``, in units of
each parameter's ``scale``, clipped to the bounds), on the held-out scenarios.

Why: a search seeded from a good candidate starts with its population spread at
``std_init``; if samples at that spread score far below the seed, the first generations
rank noise and the search mean drifts off the seed (docs/league.md, "Learning on the T1").

    python results/t1_getups_gpu/step_size.py PARAMS [--layer T1_GetUp_Back]
        [--sigmas 0.1,0.3,1.0] [--samples 8] [--scenarios 16] [--seed 20261215]

Prints one JSON line: the seed's score and, per step size, the samples' mean, s.e., best,
and the share of trials standing at the end.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from anatomy_c import add_layer_arguments, build


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("params", help="parameter file of the candidate to sample around")
    p.add_argument("--sigmas", default="0.1,0.3,1.0")
    p.add_argument("--samples", type=int, default=8)
    add_layer_arguments(p, scenarios=16)
    a = p.parse_args(argv)
    sigmas = [float(s) for s in a.sigmas.split(",")]
    if a.samples < 1 or any(not s > 0 for s in sigmas):
        raise SystemExit("error: --samples must be >= 1 and every --sigmas value > 0")
    cur, layer, task = build(a)
    import jax
    import jax.numpy as jnp

    reg = cur.registry
    seed = reg.read_param_files([a.params])
    idx = reg.indices(list(layer.selection))
    rng = np.random.default_rng(a.seed)
    thetas = [seed]
    for s in sigmas:
        for _ in range(a.samples):
            th = seed.copy()
            th[idx] = np.clip(seed[idx] + s * reg.scales[idx] * rng.standard_normal(len(idx)),
                              reg.lower[idx], reg.upper[idx])
            thetas.append(th)
    ev = jax.jit(jax.vmap(task.evaluate, in_axes=(0, None, None)))
    t0 = time.perf_counter()
    f, m = ev(jnp.asarray(np.stack(thetas), jnp.float32), jax.random.PRNGKey(a.seed),
              jnp.asarray(True))
    f, end = np.asarray(f), np.asarray(m["standing_at_end"])
    out = {"params": a.params, "layer": a.layer, "scenarios": a.scenarios, "seed": a.seed,
           "samples": a.samples, "device": str(jax.devices()[0].device_kind),
           "seconds": round(time.perf_counter() - t0, 1),
           "seed_candidate": {"fitness": float(f[0]), "standing_at_end": float(end[0])}}
    for i, s in enumerate(sigmas):
        fs = f[1 + i * a.samples:1 + (i + 1) * a.samples]
        es = end[1 + i * a.samples:1 + (i + 1) * a.samples]
        se = float(fs.std(ddof=1) / np.sqrt(len(fs))) if len(fs) > 1 else None
        out[f"sigma_{s:g}"] = {"mean": float(fs.mean()), "se": se, "best": float(fs.max()),
                               "standing_at_end": float(es.mean())}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Walk engine cost against physics cost in a batched MJX rollout (run it on the GPU).

    python scripts/bench_walk.py --batch 1024 4096 --cycles 100 --out results/bench_walk.json

Three timings per batch size B (type 0 worlds, 20 ms agent cycles, jit + vmap + lax.scan):
  physics   envs.rollout with a constant standing-pose policy: servo law + MJX substeps,
  engine    the walk engine alone, vmapped over B robots and scanned over the cycles, with
            its own commands fed back as sensors (no physics),
  rollout   envs.rollout with the walk engine as the policy (the real thing),
and the engine's share of the rollout (engine / rollout and engine / (engine + physics)).
Compile time is excluded (the first call is discarded); the best of `--repeats` runs counts.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import time

_flags = os.environ.get("XLA_FLAGS", "")
if "xla_cpu_enable_concurrency_optimized_scheduler" not in _flags:
    os.environ["XLA_FLAGS"] = (_flags + " --xla_cpu_enable_concurrency_optimized_scheduler=false"
                               ).strip()

ENGINE = None  # set in main(); the policies below close over it (they must be static)
STAND = None


def walk_policy(params, obs, state):
    wp, cmd = params
    state, q = ENGINE.step(wp, state, cmd, obs)
    return q, state


def hold_policy(params, obs, state):
    return STAND, state


def _mjx():
    with contextlib.redirect_stdout(io.StringIO()):
        from mujoco import mjx  # prints "Failed to import warp" on stdout
    return mjx


def _timed(fn, repeats):
    import jax

    out = fn()
    jax.block_until_ready(out)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        jax.block_until_ready(out)
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench(batch, cycles, repeats, body_type=0):
    import jax
    import jax.numpy as jnp
    import mujoco
    import numpy as np

    global ENGINE, STAND
    from envs import field, walk
    from envs import rollout as R
    from envs.nao.model import build_model

    mjx = _mjx()
    m = build_model(body_type, with_ball=False)
    mm = mjx.put_model(m)
    ENGINE = walk.WalkEngine.from_model(m, body_type)
    params = walk.load_walk_params(body_type)
    # the standing pose the engine commands
    st = ENGINE.init()
    sens = walk.WalkSensors(q=jnp.zeros(ENGINE.n_joints), gyro=jnp.zeros(3),
                            accel=jnp.array([0.0, 0.0, 9.81]))
    for _ in range(3):
        st, q0 = ENGINE.step(params, st, jnp.zeros(3), sens.replace(q=st.desired))
    STAND = q0
    d = mujoco.MjData(m)
    field.beam(m, d, [(0.0, 0.0, 0.0)], np.asarray(q0)[None])
    rep = lambda x: jnp.repeat(jnp.asarray(x)[None], batch, 0)
    s_walk = jax.tree_util.tree_map(rep, R.init_state(mm, mjx.put_data(m, d), ENGINE.init()))
    s_hold = jax.tree_util.tree_map(rep, R.init_state(mm, mjx.put_data(m, d), jnp.zeros(())))
    pb = jax.tree_util.tree_map(rep, params)
    cmd = rep(jnp.array([0.5, 0.0, 0.2]))

    t_phys, _ = _timed(lambda: R.rollout(mm, hold_policy, None, s_hold, cycles,
                                         params_batched=False), repeats)
    t_roll, (final, _) = _timed(lambda: R.rollout(mm, walk_policy, (pb, cmd), s_walk, cycles),
                                repeats)

    @jax.jit
    def engine_only(pb, cmd, st):
        def one(p, c, s):
            def body(s, _):
                sn = walk.WalkSensors(q=s.desired, gyro=jnp.zeros(3),
                                      accel=jnp.array([0.0, 0.0, 9.81]))
                s, q = ENGINE.step(p, s, c, sn)
                return s, q[0]
            return jax.lax.scan(body, s, None, length=cycles)
        return jax.vmap(one)(pb, cmd, st)

    st_b = jax.tree_util.tree_map(rep, ENGINE.init())
    t_eng, _ = _timed(lambda: engine_only(pb, cmd, st_b), repeats)
    per = lambda t: 1e3 * t / cycles
    return {
        "batch": batch, "cycles": cycles, "body_type": body_type,
        "physics_ms_per_cycle": round(per(t_phys), 3),
        "engine_ms_per_cycle": round(per(t_eng), 3),
        "rollout_ms_per_cycle": round(per(t_roll), 3),
        "engine_share_of_rollout": round(t_eng / t_roll, 4),
        "engine_share_of_sum": round(t_eng / (t_eng + t_phys), 4),
        "rollout_world_cycles_per_s": round(batch * cycles / t_roll),
        "walk_fallen_fraction": float(np.mean(np.asarray(final.metrics.fallen))),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, nargs="+", default=[1024])
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    import jax

    res = {"device": str(jax.devices()[0].device_kind), "backend": jax.default_backend(),
           "runs": []}
    for b in args.batch:
        r = bench(b, args.cycles, args.repeats)
        res["runs"].append(r)
        print(json.dumps(r), file=sys.stderr, flush=True)
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as fh:
            json.dump(res, fh, indent=1)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Throughput and compile time of the batched Nao rollout (envs/rollout.py), plus a MuJoCo C
single-world baseline on the same machine.

    python scripts/bench.py                      # default variant, batches 150..19200
    python scripts/bench.py --variants default,it1,feet,dt10 --batches 4800 --json
    python scripts/bench.py --batches 150 --c-baseline --out bench_cpu.json

A row: one (variant, batch) rollout of `--cycles` agent cycles (20 ms each) of the stand
pose with a 1 Hz head/arm swing of a per-world amplitude. compile_s = first call minus the
best later call; steps/s = batch * cycles * substeps / run time; cycles/s = simulated agent
cycles per second over all worlds (what a task pays for: 50 cycles = 1 simulated second).
`fallen` and `diverged` are the fractions of worlds that fell / were frozen, a check that the
variant still simulates the robot (a fast variant whose robot falls is no use).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import sys
import time

os.environ.setdefault("XLA_FLAGS", "")
if "xla_cpu_enable_concurrency_optimized_scheduler" not in os.environ["XLA_FLAGS"]:
    os.environ["XLA_FLAGS"] += " --xla_cpu_enable_concurrency_optimized_scheduler=false"


# name -> (build options, with_ball, description)
VARIANTS = {
    "default": ({}, False, "all 13 colliders vs floor, 5 ms, Newton 4 it, exact line search"),
    "mjxls": ({"linesearch": "mjx"}, False, "default with MJX's own line search (20 steps)"),
    "ball": ({}, True, "default + ball (13 ball pairs, ball-floor condim 6)"),
    "it1": ({"iterations": 1}, False, "default, 1 Newton iteration"),
    "it2": ({"iterations": 2}, False, "default, 2 Newton iterations"),
    "ls10": ({"ls_iterations": 10, "linesearch": "mjx"}, False,
             "MJX's line search with 10 iterations"),
    "legs": ({"floor_contacts": "legs"}, False, "8 colliders vs floor (torso, head, legs)"),
    "feet": ({"floor_contacts": "feet"}, False, "feet only vs floor"),
    "dt10": ({"timestep": 0.01}, False, "10 ms step (2 substeps)"),
    "dt4": ({"timestep": 0.004}, False, "4 ms step (5 substeps)"),
    "fast": ({"iterations": 1, "floor_contacts": "legs"}, False, "it1 + legs"),
    "fast10": ({"iterations": 1, "floor_contacts": "legs", "timestep": 0.01}, False,
               "it1 + legs + 10 ms"),
}


def _quiet_import_mjx():
    with contextlib.redirect_stdout(io.StringIO()):
        from mujoco import mjx  # noqa: F401  (prints "Failed to import warp")
    return sys.modules["mujoco.mjx"]


def policy(amp, obs, st):
    import jax.numpy as jnp

    from envs.nao import stand_pose

    stand = jnp.asarray(stand_pose(0))
    mask = jnp.zeros(22).at[jnp.array([0, 2, 3, 6, 7])].set(1.0)  # hj1, laj1-2, raj1-2
    return stand + amp * jnp.sin(2 * jnp.pi * obs.time) * mask, st


def bench_one(variant, batch, cycles, repeats=2):
    import jax
    import jax.numpy as jnp
    import numpy as np

    from envs import rollout as R
    from envs.nao import build_model
    from envs.nao.profile import standing_states
    from envs.nao.solver import uses_exact_linesearch

    mjx = _quiet_import_mjx()
    opts, ball, _ = VARIANTS[variant]
    m = build_model(0, with_ball=ball, **opts)
    mm = mjx.put_model(m)
    states = standing_states(m, mm, batch, qvel_noise=0.0)  # identical worlds
    amps = jnp.asarray(np.random.default_rng(0).uniform(0.0, 0.5, batch), jnp.float32)
    n_sub = R.substeps(mm)
    t0 = time.perf_counter()
    final, _ = R.rollout(mm, policy, amps, states, cycles)
    jax.block_until_ready(final)
    first = time.perf_counter() - t0
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        final, _ = R.rollout(mm, policy, amps, states, cycles)
        jax.block_until_ready(final)
        runs.append(time.perf_counter() - t0)
    run = min(runs)
    steps = batch * cycles * n_sub
    met = final.metrics
    return {
        "variant": variant, "batch": batch, "cycles": cycles, "substeps": n_sub,
        "timestep": float(m.opt.timestep), "iterations": int(m.opt.iterations),
        "ls_iterations": int(m.opt.ls_iterations), "npair": int(m.npair),
        "linesearch": "exact" if uses_exact_linesearch(m) else "mjx",
        "compile_s": round(first - run, 2), "run_s": round(run, 4),
        "steps_per_s": round(steps / run), "cycles_per_s": round(batch * cycles / run),
        "fallen": float(np.mean(np.asarray(met.fallen))),
        "diverged": float(np.mean(np.asarray(met.diverged))),
    }


def c_baseline(seconds=2.0):
    """MuJoCo C, one world: (a) the servo stepping of envs.nao.CSim (Python per step);
    (b) bare mujoco.mj_step on the same model (servo rows at zero velocity)."""
    import mujoco

    from envs.nao import CSim, build_model, stand_pose

    m = build_model(0, with_ball=False)
    s = CSim(m)
    s.beam([(0.0, 0.0, 0.0)], stand_pose(0))
    n = int(seconds / 0.02)
    t0 = time.perf_counter()
    for _ in range(n):
        s.step(stand_pose(0))
    servo = n * s.n_sub / (time.perf_counter() - t0)
    d = s.d
    k = n * s.n_sub
    t0 = time.perf_counter()
    for _ in range(k):
        mujoco.mj_step(m, d)
    bare = k / (time.perf_counter() - t0)
    return {"variant": "mujoco-C", "batch": 1, "servo_steps_per_s": round(servo),
            "bare_mj_step_per_s": round(bare), "ncon": int(d.ncon), "nefc": int(d.nefc)}


def device_name():
    import jax

    dev = jax.devices()[0]
    return f"{dev.platform}:{getattr(dev, 'device_kind', '')}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batches", type=int, nargs="+", default=[150, 1200, 4800, 19200])
    ap.add_argument("--variants", default="default")
    ap.add_argument("--cycles", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--c-baseline", action="store_true")
    ap.add_argument("--time-budget", type=float, default=0.0,
                    help="stop starting new rows after this many seconds (0: no limit)")
    ap.add_argument("--plan", default="", help="explicit rows 'variant:batch,...' (overrides)")
    ap.add_argument("--json", action="store_true", help="print JSON only")
    ap.add_argument("--out", default="", help="also write the JSON here (after every row)")
    a = ap.parse_args(argv)
    t_start = time.time()
    with contextlib.redirect_stdout(io.StringIO()):
        dev = device_name()
    if a.plan:
        plan = [(p.split(":")[0], int(p.split(":")[1])) for p in a.plan.split(",")]
    else:
        plan = [(v, b) for v in a.variants.split(",") for b in a.batches]
    info = {"device": dev, "host": platform.node(), "cpus": os.cpu_count(),
            "load": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}
    rows = []

    def dump():
        if a.out:
            with open(a.out, "w") as f:
                json.dump({"info": info, "rows": rows}, f, indent=1)

    if a.c_baseline:
        rows.append(c_baseline())
        dump()
    for v, b in plan:
        if a.time_budget and time.time() - t_start > a.time_budget:
            rows.append({"variant": v, "batch": b, "skipped": "time budget"})
            continue
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                r = bench_one(v, b, a.cycles, a.repeats)
        except Exception as e:  # noqa: BLE001  (one failing variant must not lose the rest)
            r = {"variant": v, "batch": b, "error": f"{type(e).__name__}: {e}"[:300]}
        rows.append(r)
        dump()
        if not a.json:
            print(json.dumps(r), flush=True)
    if a.json:
        print(json.dumps({"info": info, "rows": rows}))
        return
    print(f"\ndevice {dev}  host {info['host']}  cpus {info['cpus']}  load {info['load']}")
    print(f"{'variant':9s} {'batch':>6s} {'dt ms':>5s} {'it/ls':>6s} {'pairs':>5s} "
          f"{'compile s':>9s} {'steps/s':>11s} {'cycles/s':>10s} {'fallen':>6s} {'div':>4s}")
    for r in rows:
        if "steps_per_s" in r:
            print(f"{r['variant']:9s} {r['batch']:6d} {r['timestep'] * 1e3:5.1f} "
                  f"{r['iterations']:>2d}/{r['ls_iterations']:<3d} {r['npair']:5d} "
                  f"{r['compile_s']:9.1f} {r['steps_per_s']:11,d} {r['cycles_per_s']:10,d} "
                  f"{r['fallen']:6.2f} {r['diverged']:4.2f}")
        elif "servo_steps_per_s" in r:
            print(f"mujoco-C       1  servo {r['servo_steps_per_s']:,} steps/s, bare mj_step "
                  f"{r['bare_mj_step_per_s']:,} steps/s (ncon {r['ncon']}, nefc {r['nefc']})")
        else:
            print(f"{r['variant']:9s} {r['batch']:6d}  {r.get('error') or r.get('skipped')}")


if __name__ == "__main__":
    main()

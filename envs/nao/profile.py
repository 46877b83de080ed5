"""Where the time of one batched MJX physics step goes, stage by stage.

`physics_step_mjx` is MJX's `fwd_position`, `fwd_velocity`, the servo's reference shift,
`fwd_actuation`, `fwd_acceleration`, the constraint solve and Euler integration. Here each
stage is compiled on its own (`jit(vmap(stage))` over the batch) and timed on the output of
the stages before it, so one table says which stage to make cheaper: kinematics, mass
matrix, collision, constraint rows, the solve, ... Stages compiled apart cannot fuse with
their neighbours and each pays its own launch, so their sum is above the whole step; the
difference (`sum_of_stages_ms - step_ms`) is what fusing across stages saves. The table
also times one whole agent cycle (`envs.rollout.step_cycle`: the substeps plus observation
and metrics), whose excess over substeps x step is the harness's own cost.

`stage_step` chains the stages back into one step; a test checks that it equals
`physics_step_mjx`, so the table times the real step and not an approximation of it.
"""
from __future__ import annotations

import time
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np


def _stages() -> list[tuple[str, Callable]]:
    """(name, f(mjx_model, data) -> data) in the order physics_step_mjx runs them."""
    from mujoco import mjx
    from mujoco.mjx._src import collision_driver, constraint, smooth
    from mujoco.mjx._src import solver as mjx_solver

    from envs.nao import solver as exact_solver
    from envs.nao.servo import servo_aref_shift, servo_rows

    def kinematics(m, d):  # body poses, centres of mass, cameras, tendons
        for f in (smooth.kinematics, smooth.com_pos, smooth.camlight, smooth.tendon):
            d = f(m, d)
        return d

    def mass_matrix(m, d):  # composite rigid bodies, then the factorised inertia
        for f in (smooth.crb, smooth.tendon_armature, smooth.factor_m):
            d = f(m, d)
        return d

    def servo_actuation_acceleration(m, d):
        rows = servo_rows(m)
        aref = d._impl.efc_aref.at[:rows.dof.size].add(servo_aref_shift(rows, d.ctrl))
        d = d.tree_replace({"_impl.efc_aref": aref})
        return mjx.fwd_acceleration(m, mjx.fwd_actuation(m, d))

    def solve(m, d):
        return (exact_solver if servo_rows(m).exact_linesearch else mjx_solver).solve(m, d)

    return [
        ("kinematics", kinematics),
        ("mass_matrix", mass_matrix),
        ("collision", collision_driver.collision),
        ("constraint_rows", constraint.make_constraint),
        ("transmission", smooth.transmission),
        ("velocity", mjx.fwd_velocity),
        ("servo_actuation_acceleration", servo_actuation_acceleration),
        ("solve", solve),
        ("integrate", mjx.euler),
    ]


STAGES = tuple(name for name, _ in _stages())


def stage_step(m, d):
    """One physics step as the chain of `STAGES` (equal to physics_step_mjx)."""
    for _, f in _stages():
        d = f(m, d)
    return d


def _time(fn, args, repeats: int) -> tuple[object, float, float]:
    """(output, compile seconds, best run seconds) of a jitted fn."""
    t0 = time.perf_counter()
    out = jax.block_until_ready(fn(*args))
    first = time.perf_counter() - t0
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn(*args))
        runs.append(time.perf_counter() - t0)
    best = min(runs)
    return out, max(first - best, 0.0), best


def profile_step(mjx_model, states, repeats: int = 5) -> dict:
    """Time each stage of one physics step over a batch of `envs.rollout.WorldState`s
    (leading batch axis), then the whole step and one whole agent cycle.

    Returns {"batch", "stages": [{"stage", "ms", "share", "compile_s"}], "step_ms",
    "sum_of_stages_ms", "cycle_ms", "substeps", "cycle_overhead_ms"}; `share` is the
    stage's fraction of the sum of stages."""
    from envs import rollout as R
    from envs.nao.servo import physics_step_mjx, servo_rows

    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    batch = int(jax.tree_util.tree_leaves(states)[0].shape[0])
    d = states.data
    rows = []
    for name, f in _stages():
        fn = jax.jit(jax.vmap(f, in_axes=(None, 0)))
        d, compile_s, run = _time(fn, (mjx_model, d), repeats)
        rows.append({"stage": name, "ms": 1e3 * run, "compile_s": compile_s})
    total = sum(r["ms"] for r in rows)
    for r in rows:
        r["share"] = r["ms"] / total
    step = jax.jit(jax.vmap(lambda m, d: physics_step_mjx(m, d, servo_rows(m)),
                            in_axes=(None, 0)))
    _, _, step_s = _time(step, (mjx_model, states.data), repeats)

    def hold(params, obs, policy_state):  # hold the current joint angles
        return obs.q, policy_state

    n_sub = R.substeps(mjx_model)
    cycle = jax.jit(jax.vmap(lambda m, s: R.step_cycle(m, hold, None, s, n_substeps=n_sub),
                             in_axes=(None, 0)))
    _, _, cycle_s = _time(cycle, (mjx_model, states), repeats)
    return {"batch": batch, "stages": rows, "step_ms": 1e3 * step_s,
            "sum_of_stages_ms": total, "cycle_ms": 1e3 * cycle_s, "substeps": n_sub,
            "cycle_overhead_ms": 1e3 * cycle_s - n_sub * 1e3 * step_s}


def standing_states(m, mjx_model, batch: int, seed: int = 0, qvel_noise: float = 0.05):
    """`batch` standing worlds (MuJoCo C beam, put into MJX) whose joint velocities differ
    by a little noise, so the worlds' solves do not all converge alike."""
    import mujoco
    from mujoco import mjx

    from envs import field
    from envs import rollout as R
    from envs.nao import stand_pose

    if batch < 1:
        raise ValueError(f"batch must be >= 1, got {batch}")
    d = mujoco.MjData(m)
    field.beam(m, d, [(0.0, 0.0, 0.0)], stand_pose(0), ball=(0.3, 0.0))
    one = R.init_state(mjx_model, mjx.put_data(m, d), jnp.zeros((), jnp.int32))
    states = jax.tree_util.tree_map(lambda x: jnp.repeat(x[None], batch, 0), one)
    noise = np.random.default_rng(seed).normal(0.0, qvel_noise, (batch, m.nv))
    for j in np.flatnonzero(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE):  # robots, ball at rest
        noise[:, m.jnt_dofadr[j]:m.jnt_dofadr[j] + 6] = 0.0
    return states.replace(data=states.data.replace(
        qvel=states.data.qvel + jnp.asarray(noise, states.data.qvel.dtype)))

"""envs.nao.solver: the exact line search finds the minimiser, and the Newton solve built on
it gives MJX's own accelerations on real contact states (and MuJoCo C's converged ones)."""
import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from envs.nao import build_model, stand_pose
from envs.nao.servo import servo_aref_shift, servo_rows
from envs.nao.sim import CSim
from envs.nao.solver import exact_step, uses_exact_linesearch
from envs.skills import fall


def _bisect_minimiser(a, v, D, lo, hi, g1, g2):
    """float64 reference: the zero of the (increasing) line-cost derivative."""
    def deriv(x):
        return g1 + 2 * g2 * x + np.sum(v * np.clip(D * (a + x * v), lo, hi))

    left, right = -1e4, 1e4
    for _ in range(200):
        mid = 0.5 * (left + right)
        left, right = (left, mid) if deriv(mid) > 0 else (mid, right)
    return left


def test_exact_step_is_the_minimiser_of_random_piecewise_quadratics():
    rng = np.random.default_rng(0)
    n, trials = 24, 64
    kind = rng.integers(0, 3, (trials, n))  # 0 equality, 1 friction loss, 2 limit / contact
    f = rng.uniform(0.1, 3.0, (trials, n))
    lo = np.where(kind == 1, -f, -np.inf)
    hi = np.where(kind == 0, np.inf, np.where(kind == 1, f, 0.0))
    a = rng.normal(size=(trials, n)) * 2
    v = np.where(rng.random((trials, n)) < 0.2, 0.0, rng.normal(size=(trials, n)))
    D = np.where(rng.random((trials, n)) < 0.1, 0.0, rng.uniform(0.1, 10.0, (trials, n)))
    g1, g2 = rng.normal(size=trials) * 5, rng.uniform(0.01, 2.0, trials)
    got = np.asarray(jax.jit(jax.vmap(exact_step))(*map(jnp.asarray, (a, v, D, lo, hi, g1, g2))))
    want = np.array([_bisect_minimiser(*x) for x in zip(a, v, D, lo, hi, g1, g2)])
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
    # a zero search direction does not move
    z = jnp.zeros(n)
    assert float(exact_step(z, z, jnp.ones(n), -jnp.inf * jnp.ones(n), z, 0.0, 0.0)) == 0.0


def _contact_states(m, n_cycles=60, every=4):
    """Qpos/qvel/ctrl/warm start of a pushed robot flailing onto the floor (MuJoCo C)."""
    sim = CSim(m)
    rng = np.random.default_rng(1)
    stand = np.asarray(stand_pose(0))
    sim.beam(np.array([[0.0, 0.0, 0.0]]), stand)
    r = sim.L.root_dadr[0]
    sim.d.qvel[r + 3:r + 6] = fall.push_velocity(True)
    out, target = [], stand
    for c in range(n_cycles):
        if c % 10 == 0:
            target = stand + rng.normal(size=stand.shape) * 0.8
        sim.step(target)
        if c % every == 0:
            out.append(tuple(np.array(x) for x in (sim.d.qpos, sim.d.qvel, sim.d.ctrl,
                                                   sim.d.qacc_warmstart)))
    return [np.stack(x) for x in zip(*out)]


@pytest.mark.slow  # ~45 s; the minimiser tests stay by default
def test_exact_solve_matches_mjx_and_converged_c_on_contact_states():
    from mujoco import mjx
    from mujoco.mjx._src import solver as mjx_solver

    from envs.nao import solver as exact_solver

    m = build_model(0, with_ball=False)
    assert uses_exact_linesearch(m) and servo_rows(m).exact_linesearch
    q, v, u, w = _contact_states(m)
    mx = mjx.put_model(m)
    rows = servo_rows(mx)

    @jax.jit
    @jax.vmap
    def both(q, v, u, w):
        d = mjx.make_data(mx).replace(qpos=q, qvel=v, ctrl=u, qacc_warmstart=w)
        d = mjx.fwd_velocity(mx, mjx.fwd_position(mx, d))
        aref = d._impl.efc_aref.at[:rows.dof.size].add(servo_aref_shift(rows, d.ctrl))
        d = mjx.fwd_acceleration(mx, mjx.fwd_actuation(mx, d.tree_replace(
            {"_impl.efc_aref": aref})))
        return mjx_solver.solve(mx, d).qacc, exact_solver.solve(mx, d).qacc, d._impl.ncon

    got_mjx, got_exact, _ = map(np.asarray, both(q, v, u, w))
    ref = build_model(0, with_ball=False, iterations=200, ls_iterations=100)
    ref.opt.tolerance, ref.opt.ls_tolerance = 1e-14, 1e-6
    rc = servo_rows(ref)
    d = mujoco.MjData(ref)
    err_mjx, err_exact, contacts = [], [], 0
    for i in range(len(q)):
        d.qpos[:], d.qvel[:], d.ctrl[:], d.qacc_warmstart[:] = q[i], v[i], u[i], w[i]
        mujoco.mj_fwdPosition(ref, d)
        mujoco.mj_fwdVelocity(ref, d)
        d.efc_aref[:rc.dof.size] += servo_aref_shift(rc, d.ctrl, np)
        mujoco.mj_fwdActuation(ref, d)
        mujoco.mj_fwdAcceleration(ref, d)
        mujoco.mj_fwdConstraint(ref, d)
        contacts += d.ncon > 0
        scale = np.linalg.norm(d.qacc) + 1.0
        err_mjx.append(np.linalg.norm(got_mjx[i] - d.qacc) / scale)
        err_exact.append(np.linalg.norm(got_exact[i] - d.qacc) / scale)
    assert contacts >= len(q) // 2  # the states do exercise contacts
    np.testing.assert_allclose(got_exact, got_mjx, rtol=2e-3, atol=2e-3 * np.abs(got_mjx).max())
    # as close to the converged answer as MJX's own search, state by state
    assert np.median(err_exact) < 1e-4
    assert np.all(np.array(err_exact) <= 1.05 * np.array(err_mjx) + 1e-4)


def test_linesearch_option_is_checked_and_mjx_search_still_available():
    assert not uses_exact_linesearch(build_model(0, with_ball=False, linesearch="mjx"))
    assert not servo_rows(build_model(0, with_ball=False, linesearch="mjx")).exact_linesearch
    with pytest.raises(ValueError, match="linesearch must be"):
        build_model(0, with_ball=False, linesearch="golden")
    with pytest.raises(ValueError, match="needs solver='Newton'"):
        build_model(0, with_ball=False, cone="elliptic")
    build_model(0, with_ball=False, cone="elliptic", linesearch="mjx")

"""MJX's Newton constraint solver with an exact line search (pyramidal cones).

Why: MJX 3.17 runs its line search as a fixed-length `lax.scan` of `ls_iterations` (20 here,
which the servo rows need: envs/nao/model.py) whose body sits in a `lax.cond`. Under `vmap`
the cond becomes a select, so every world pays all 20 iterations (3 cost evaluations each)
in every Newton iteration of every physics step, long after it has converged. On a GPU at
the batch of a layer (600 worlds) that chain of small kernels is most of a step.

With pyramidal cones the solver's cost along a search direction p is convex and piecewise
quadratic in the step alpha: each constraint row i (Jaref_i = a_i, J_i p = v_i, D_i) adds a
derivative v_i * clip(D_i (a_i + alpha v_i), lo_i, hi_i), with (lo, hi) = (-inf, inf) for
equality rows, (-f_i, f_i) for friction-loss rows (our servos) and (-inf, 0) for limits
and contacts, plus the Gauss term's g1 + 2 g2 alpha. The derivative is continuous,
piecewise linear and increasing, so its zero, the exact minimiser, is found in one pass:
sort the rows' zone changes, accumulate slope and intercept, take the interval where the
derivative changes sign, solve the linear piece, and polish with one Newton step on the
directly summed derivative (no cumulative-sum rounding in the answer). That is a sort and a
few reductions instead of 60 sequential cost evaluations, and it lands closer to the
minimiser than the iterative search does (which stops at `ls_tolerance`).

The rest is MJX's solver, used through its own pieces (`Context`, `_update_constraint`,
`_update_gradient`): warm start, Newton direction from the Cholesky factor of the
constraint Hessian, stop on `tolerance` or `iterations`. Elliptic cones have a non-quadratic
zone and are refused here (use MJX's `solver.solve`).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco

EXACT_LINESEARCH_TAG = "oll_linesearch_exact"  # custom numeric in a model built to use it


def uses_exact_linesearch(m) -> bool:
    """Whether the model (MjModel or mjx.Model; static under jit) asks for this solver."""
    names = m.names if isinstance(m.names, bytes) else bytes(m.names)
    return EXACT_LINESEARCH_TAG.encode() + b"\x00" in names


def _row_bounds(m, d):
    """(lo, hi) of each row's force D x, as the MJX cost defines its zones."""
    from mujoco.mjx._src.types import DisableBit

    impl = d._impl
    nefc, nef = impl.efc_J.shape[0], impl.ne + impl.nf
    idx = jnp.arange(nefc)
    inf = jnp.full(nefc, jnp.inf)
    lo, hi = -inf, jnp.where(idx < nef, inf, 0.0)
    has_fl = bool(m._impl.dof_hasfrictionloss.any() or m._impl.tendon_hasfrictionloss.any())
    if has_fl and not (m.opt.disableflags & DisableBit.FRICTIONLOSS):
        f = impl.efc_frictionloss
        lo = jnp.where(f > 0, -f, lo)
        hi = jnp.where(f > 0, f, hi)
    return lo, hi


def _deriv(alpha, a, v, D, lo, hi, g1, g2):
    """First and second derivative of the line cost at alpha, summed directly."""
    force = D * (a + alpha * v)
    inside = (force > lo) & (force < hi)
    d1 = g1 + 2 * g2 * alpha + jnp.sum(v * jnp.clip(force, lo, hi))
    d2 = 2 * g2 + jnp.sum(jnp.where(inside, D * v * v, 0.0))
    return d1, d2


def exact_step(a, v, D, lo, hi, g1, g2):
    """Exact minimiser alpha of g1 alpha + g2 alpha^2 + sum_i phi_i(a_i + alpha v_i), where
    phi_i' = clip(D_i x, lo_i, hi_i). Pure array code (vmap-able); 0 when p = 0."""
    ok = (v != 0) & (D > 0)
    Dv, Dvv = D * v, D * v * v
    fin_lo, fin_hi = jnp.isfinite(lo) & ok, jnp.isfinite(hi) & ok
    lo_f, hi_f = jnp.where(fin_lo, lo, 0.0), jnp.where(fin_hi, hi, 0.0)
    safe = jnp.where(ok, Dv, 1.0)
    t_lo = (lo_f - D * a) / safe  # where D x reaches lo
    t_hi = (hi_f - D * a) / safe
    up = v > 0  # x grows with alpha: zones lo -> quad -> hi; else hi -> quad -> lo
    fin_in, fin_out = jnp.where(up, fin_lo, fin_hi), jnp.where(up, fin_hi, fin_lo)
    t_in = jnp.where(fin_in, jnp.where(up, t_lo, t_hi), jnp.inf)
    t_out = jnp.where(fin_out, jnp.where(up, t_hi, t_lo), jnp.inf)
    b_in = jnp.where(up, v * lo_f, v * hi_f)  # derivative intercept before entering
    b_out = jnp.where(up, v * hi_f, v * lo_f)  # after leaving
    b_quad = Dv * a
    # at alpha -> -inf each row sits in its entry zone (or in the quadratic one)
    base_b = g1 + jnp.sum(jnp.where(ok, jnp.where(fin_in, b_in, b_quad), 0.0))
    base_s = 2 * g2 + jnp.sum(jnp.where(ok & ~fin_in, Dvv, 0.0))
    times = jnp.concatenate([t_in, t_out])
    db = jnp.concatenate([jnp.where(fin_in, b_quad - b_in, 0.0),
                          jnp.where(fin_out, b_out - b_quad, 0.0)])
    ds = jnp.concatenate([jnp.where(fin_in, Dvv, 0.0), jnp.where(fin_out, -Dvv, 0.0)])
    order = jnp.argsort(times)
    times, b, s = times[order], base_b + jnp.cumsum(db[order]), base_s + jnp.cumsum(ds[order])
    slope_at = jnp.where(jnp.isfinite(times), b + s * times, jnp.inf)  # derivative at events
    j = jnp.sum(slope_at <= 0)  # events before the minimiser (a prefix: it increases)
    b_j = jnp.where(j > 0, b[jnp.maximum(j - 1, 0)], base_b)
    s_j = jnp.where(j > 0, s[jnp.maximum(j - 1, 0)], base_s)
    alpha = -b_j / jnp.maximum(s_j, mujoco.mjMINVAL)
    left = jnp.where(j > 0, times[jnp.maximum(j - 1, 0)], -jnp.inf)
    right = times[jnp.minimum(j, times.shape[0] - 1)]
    right = jnp.where(j < times.shape[0], right, jnp.inf)
    alpha = jnp.clip(alpha, left, right)
    d1, d2 = _deriv(alpha, a, v, D, lo, hi, g1, g2)
    alpha = alpha - d1 / jnp.maximum(d2, mujoco.mjMINVAL)
    return jnp.where(jnp.isfinite(alpha) & (g2 > 0), alpha, 0.0)


def _linesearch(m, d, ctx, lo, hi):
    from mujoco.mjx._src import support

    p = ctx.search
    mv = support.mul_m(m, d, p)
    jv = d._impl.efc_J @ p
    g1 = jnp.dot(p, ctx.Ma) - jnp.dot(p, d.qfrc_smooth)
    g2 = 0.5 * jnp.dot(p, mv)
    alpha = exact_step(ctx.Jaref, jv, d._impl.efc_D, lo, hi, g1, g2)
    return ctx.replace(qacc=ctx.qacc + alpha * p, Ma=ctx.Ma + alpha * mv,
                       Jaref=ctx.Jaref + alpha * jv)


def solve(m, d):
    """Drop-in for mujoco.mjx._src.solver.solve (Newton, pyramidal cones)."""
    from mujoco.mjx._src import solver as mjx_solver
    from mujoco.mjx._src.types import ConeType, DisableBit, SolverType

    if m.opt.cone != ConeType.PYRAMIDAL or m.opt.solver != SolverType.NEWTON:
        raise ValueError("the exact line search needs solver=Newton and cone=pyramidal")
    Context = mjx_solver.Context

    qacc = d.qacc_smooth
    if not m.opt.disableflags & DisableBit.WARMSTART:
        warm = Context.create(m, d.replace(qacc=d.qacc_warmstart), grad=False)
        smooth = Context.create(m, d.replace(qacc=d.qacc_smooth), grad=False)
        qacc = jnp.where(warm.cost < smooth.cost, d.qacc_warmstart, d.qacc_smooth)
    ctx = Context.create(m, d.replace(qacc=qacc))
    lo, hi = _row_bounds(m, d)  # fixed for the whole solve

    def not_done(ctx):
        improvement = mjx_solver._rescale(m, d, ctx.prev_cost - ctx.cost)
        gradient = mjx_solver._rescale(m, d, jnp.linalg.norm(ctx.grad))
        return ((ctx.solver_niter < m.opt.iterations) & (improvement >= m.opt.tolerance)
                & (gradient >= m.opt.tolerance))

    def newton_iteration(ctx):
        ctx = _linesearch(m, d, ctx, lo, hi)
        ctx = mjx_solver._update_constraint(m, d, ctx)
        ctx = mjx_solver._update_gradient(m, d, ctx)
        return ctx.replace(search=-ctx.Mgrad, solver_niter=ctx.solver_niter + 1)

    if m.opt.iterations == 1:
        ctx = newton_iteration(ctx)
    else:
        ctx = jax.lax.while_loop(not_done, newton_iteration, ctx)
    return d.tree_replace({"qfrc_constraint": ctx.qfrc_constraint, "qacc": ctx.qacc,
                           "_impl.efc_force": ctx.efc_force})

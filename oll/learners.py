"""Learners evosax does not provide, as evosax algorithms: batched Nelder-Mead and
Kohl-Stone finite-difference policy gradient (Cherubini et al. compare both with a GA in
each layer of a layered task; ``../shared/papers/003``).

Both subclass evosax's ``DistributionBasedAlgorithm``, so ``oll.optimize.LayerOptimizer``
drives them exactly like CMA-ES (functional ``init``/``ask``/``tell`` on an immutable state,
a fixed population per generation, minimisation, ``state.mean`` the point they would
return) and masks, checkpoints, metrics, resume and sharding carry over unchanged.

Both work in the optimiser's normalised units and size their moves by the width of each
coordinate's box, ``ranges`` (``Delta_j`` in the paper; ``LayerOptimizer`` fills it in from
the layer's bounds).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
from evosax.algorithms.distribution_based.base import DistributionBasedAlgorithm
from evosax.algorithms.distribution_based.base import Params as BaseParams
from evosax.algorithms.distribution_based.base import State as BaseState
from flax import struct


def _finite_or_worst(fitness):
    """Minimised fitness with NaN/inf replaced by the worst finite value of the batch (or 0
    where none is finite), so averages and comparisons stay defined."""
    finite = jnp.isfinite(fitness)
    worst = jnp.max(jnp.where(finite, fitness, -jnp.inf))
    worst = jnp.where(jnp.isfinite(worst), worst, 0.0)
    return jnp.where(finite, fitness, worst)


# -- Nelder-Mead ---------------------------------------------------------------------------------
@struct.dataclass
class NelderMeadState(BaseState):
    simplex: jax.Array  # (k + 1, k) vertices
    values: jax.Array  # (k + 1,) their (minimised) fitness; +inf until evaluated
    pending: jax.Array  # (k + 1,) vertices still to be evaluated (start, after a shrink)
    std: jax.Array  # mean per-coordinate distance of the vertices from the best one


@struct.dataclass
class NelderMeadParams(BaseParams):
    ranges: jax.Array  # (k,) box width per coordinate (Delta_j)
    init_step: float = 0.2  # initial simplex: x0 +- init_step * Delta_l e_l (random sign)
    reflection: float = 1.0
    expansion: float = 2.0
    contraction: float = 0.5
    shrink: float = 0.5


class NelderMead(DistributionBasedAlgorithm):
    """Nelder-Mead's simplex method with each step's candidates evaluated as one batch.

    A generation either evaluates vertices that have no value yet (the initial simplex and
    the vertices a shrink moved: ``population`` of them per generation) or moves the
    ``q = min(population // 4, k)`` worst vertices at once (parallel Nelder-Mead, Lee and
    Wiswall 2007; ``q = 1`` is the classic method): for each, the reflection, expansion,
    outside and inside contraction through the centroid of the other vertices are evaluated
    together, and the classic acceptance rules pick one (or none). When no moved vertex is
    accepted the simplex shrinks towards its best vertex. Population slots beyond ``4 q`` (or
    beyond the vertices pending) repeat candidates and are ignored: they still count as
    evaluations, so budgets stay honest. ``state.mean`` is the best evaluated vertex.
    """

    def __init__(self, population_size: int, solution, **kwargs):
        if population_size < 4:
            raise ValueError("NelderMead needs a population >= 4 (reflection, expansion and "
                             f"both contractions of a step are one batch); got {population_size}")
        super().__init__(population_size, solution, **kwargs)
        self.n_moved = max(1, min(population_size // 4, self.num_dims))

    @property
    def _default_params(self) -> NelderMeadParams:
        return NelderMeadParams(ranges=jnp.ones(self.num_dims))

    def _init(self, key, params):
        k = self.num_dims
        return NelderMeadState(
            mean=jnp.zeros(k), simplex=jnp.zeros((k + 1, k)), values=jnp.full(k + 1, jnp.inf),
            pending=jnp.ones(k + 1, bool), std=jnp.float32(0.0),
            best_solution=jnp.full(k, jnp.nan), best_fitness=jnp.inf, generation_counter=0)

    def init(self, key, mean, params):
        """The initial simplex around ``mean``: vertex l moved by +-init_step * Delta_l along
        coordinate l, the sign drawn at random (Cherubini et al.)."""
        state = super().init(key, mean, params)
        signs = jnp.where(jax.random.bernoulli(key, 0.5, (self.num_dims,)), 1.0, -1.0)
        steps = jnp.diag(signs * params.init_step * params.ranges)
        simplex = jnp.concatenate([state.mean[None], state.mean[None] + steps])
        return state.replace(simplex=simplex, std=jnp.mean(jnp.abs(steps).sum(0)))

    def _order(self, state):
        """Vertex indices from best to worst."""
        return jnp.argsort(state.values, stable=True)

    def _moves(self, state, params):
        """(q, 4, k) reflection, expansion, outside and inside contraction of the q worst."""
        q, v = self.n_moved, self.num_dims + 1
        order = self._order(state)
        keep, worst = order[: v - q], order[v - q:]
        c = state.simplex[keep].mean(axis=0)
        xw = state.simplex[worst]
        r = c + params.reflection * (c - xw)
        e = c + params.expansion * (r - c)
        oc = c + params.contraction * (r - c)
        ic = c + params.contraction * (xw - c)
        return jnp.stack([r, e, oc, ic], axis=1), order

    def _pending_slots(self, state):
        """(population,) vertex index per slot, and whether the slot's value is to be kept."""
        v, p = self.num_dims + 1, self.population_size
        order = jnp.argsort(~state.pending, stable=True)  # pending vertices first
        slot = jnp.arange(p)
        idx = order[slot % v]
        return idx, (slot < state.pending.sum()) & state.pending[idx]

    def _ask(self, key, state, params):
        p = self.population_size
        idx, _ = self._pending_slots(state)
        moves, _ = self._moves(state, params)
        moves = moves.reshape(-1, self.num_dims)
        step = moves[jnp.arange(p) % moves.shape[0]]
        return jnp.where(jnp.any(state.pending), state.simplex[idx], step), state

    def _tell(self, key, population, fitness, state, params):
        f = _finite_or_worst(fitness)
        evaluated = self._store_pending(state, f)
        stepped = self._step(state, f, params)
        state = jax.tree.map(lambda a, b: jnp.where(jnp.any(state.pending), a, b),
                             evaluated, stepped)
        ok = jnp.where(state.pending, jnp.inf, state.values)
        best = jnp.argmin(ok)
        spread = jnp.mean(jnp.abs(state.simplex - state.simplex[best]).sum(0) / self.num_dims)
        return state.replace(mean=state.simplex[best], std=spread)

    def _store_pending(self, state, f):
        idx, valid = self._pending_slots(state)
        hit = (idx[:, None] == jnp.arange(self.num_dims + 1)) & valid[:, None]  # (p, v)
        got = jnp.any(hit, axis=0)
        new = jnp.sum(jnp.where(hit, f[:, None], 0.0), axis=0)
        return state.replace(values=jnp.where(got, new, state.values),
                             pending=state.pending & ~got)

    def _step(self, state, f, params):
        q, v = self.n_moved, self.num_dims + 1
        moves, order = self._moves(state, params)
        worst = order[v - q:]
        fr, fe, foc, fic = f[: 4 * q].reshape(q, 4).T
        f_best, f_kept = state.values[order[0]], state.values[order[v - q - 1]]
        f_w = state.values[worst]
        expand = fr < f_best
        reflect = ~expand & (fr < f_kept)
        outside = ~expand & ~reflect & (fr < f_w)
        inside = ~expand & ~reflect & ~outside
        choice = jnp.where(expand, jnp.where(fe < fr, 1, 0),
                           jnp.where(reflect, 0, jnp.where(outside, 2, 3)))
        accepted = expand | reflect | (outside & (foc <= fr)) | (inside & (fic < f_w))
        new_x = jnp.take_along_axis(moves, choice[:, None, None], axis=1)[:, 0]
        new_f = jnp.stack([fr, fe, foc, fic], axis=1)[jnp.arange(q), choice]
        simplex = state.simplex.at[worst].set(
            jnp.where(accepted[:, None], new_x, state.simplex[worst]))
        values = state.values.at[worst].set(jnp.where(accepted, new_f, f_w))
        # No move accepted: shrink every vertex towards the best; they are evaluated next.
        shrink = ~jnp.any(accepted)
        xb = state.simplex[order[0]]
        is_best = jnp.arange(v) == order[0]
        shrunk = xb + params.shrink * (state.simplex - xb)
        return state.replace(
            simplex=jnp.where(shrink, jnp.where(is_best[:, None], xb, shrunk), simplex),
            values=jnp.where(shrink, jnp.where(is_best, state.values, jnp.inf), values),
            pending=jnp.where(shrink, ~is_best, state.pending))


# -- Kohl-Stone policy gradient ------------------------------------------------------------------
@struct.dataclass
class PolicyGradientState(BaseState):
    signs: jax.Array  # (population, k) the last ask's perturbation signs in {-1, 0, +1}
    std: jax.Array  # mean perturbation size epsilon_j (for the logged sigma)


@struct.dataclass
class PolicyGradientParams(BaseParams):
    ranges: jax.Array  # (k,) box width per coordinate (Delta_j)
    epsilon: float = 0.1  # perturbation epsilon_j = epsilon * Delta_j
    eta: float = 3.0  # step length, in units of epsilon (see PolicyGradient)


class PolicyGradient(DistributionBasedAlgorithm):
    """Kohl and Stone's finite-difference policy gradient (2004), Cherubini's settings.

    Each generation perturbs the policy ``x`` (``state.mean``) into ``population`` policies,
    every coordinate by ``+eps_j``, ``0`` or ``-eps_j`` at random. Per coordinate the
    candidates fall into the +, 0 and - groups; with their average fitness,
    ``A_j = 0`` where the unperturbed group is best (or a +/- group is empty) and
    ``A_j = avg(-) - avg(+)`` otherwise (fitness minimised). ``A`` is normalised and the
    policy moves ``x_j += eta * eps_j * A_j / |A|``: a step of fixed length ``eta`` measured
    in perturbation units, the normalised step of the original, made independent of each
    coordinate's units.
    """

    @property
    def _default_params(self) -> PolicyGradientParams:
        return PolicyGradientParams(ranges=jnp.ones(self.num_dims))

    def _init(self, key, params):
        k = self.num_dims
        return PolicyGradientState(
            mean=jnp.zeros(k), signs=jnp.zeros((self.population_size, k)),
            std=jnp.mean(params.epsilon * params.ranges), best_solution=jnp.full(k, jnp.nan),
            best_fitness=jnp.inf, generation_counter=0)

    def _ask(self, key, state, params):
        signs = jax.random.randint(key, (self.population_size, self.num_dims), -1, 2)
        signs = signs.astype(jnp.float32)
        return state.mean + signs * (params.epsilon * params.ranges), state.replace(signs=signs)

    def _tell(self, key, population, fitness, state, params):
        f = _finite_or_worst(fitness)[:, None]

        def average(group):
            n = group.sum(axis=0)
            return jnp.where(n > 0, jnp.sum(jnp.where(group, f, 0.0), axis=0) / n, jnp.nan), n

        plus, n_plus = average(state.signs > 0)
        zero, n_zero = average(state.signs == 0)
        minus, n_minus = average(state.signs < 0)
        zero_best = (n_zero > 0) & (zero <= jnp.minimum(plus, minus))
        a = jnp.where(zero_best | (n_plus == 0) | (n_minus == 0), 0.0, minus - plus)
        norm = jnp.linalg.norm(a)
        step = jnp.where(norm > 0, params.eta * params.epsilon * params.ranges * a
                         / jnp.where(norm > 0, norm, 1.0), 0.0)
        return state.replace(mean=state.mean + step)


LEARNERS = {"NelderMead": NelderMead, "PolicyGradient": PolicyGradient}

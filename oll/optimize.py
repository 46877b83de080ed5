"""The generation loop: an evosax strategy over the open coordinates of one layer.

The optimiser searches ``z`` in R^k (k open coordinates, normalised: one unit = the
parameter's scale, zero = the layer's initial values). Each generation is

    z_pop = ask()                                   # evosax
    theta_pop = embed(base, open_idx, center + z_pop * scale)   # full vectors, clipped
    fitness = task.evaluate(theta_pop, key)         # one vmapped call over the population
    tell(z_pop, -(fitness - penalty))               # evosax minimises: the one sign flip

and the whole generation is one jitted function, called once per generation (dispatched
asynchronously; see ``epoch_fn`` for why not ``lax.scan``) between host callbacks (logging,
checkpoints). Non-finite fitness
(diverged physics) becomes the worst value, is counted, and never reaches the statistics.

Bounds: a candidate outside the box is evaluated at its clipped point, so fitness is flat
beyond a bound and nothing stops the search from drifting out there (measured on the
Kick_Fast run made before this rule: after 290 generations the search mean lay outside the
box in 33 of its 35 coordinates, by 2,800 units at the median, and 94 % of sampled
coordinates lay outside it). The
strategy is therefore told ``fitness - bound_penalty * |excess|^2`` (squared distance to the
box in optimiser units); logged fitness stays the task's own. Logged per generation besides
fitness: ``sigma`` (the strategy's global step size), ``spread`` (the distribution's mean
per-coordinate standard deviation, what ``sigma`` means only together with CMA-ES's
covariance) and ``outside_bounds`` (fraction of candidates with a coordinate outside).
"""
from __future__ import annotations

import dataclasses
import inspect
import numbers
import time
from collections.abc import Callable, Mapping
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from oll.params import Registry

EvaluateFn = Callable[[jax.Array, jax.Array], tuple]  # (theta, key) -> (fitness, metrics)

_OPTIMIZER_KEYS = {"strategy", "std_init", "std_min", "std_max", "bound_penalty", "params",
                   "checkpoint_every", "devices"}


class OptimizerError(ValueError):
    """Bad optimiser configuration."""


@struct.dataclass
class OptState:
    """Everything a layer's search needs to continue exactly where it stopped."""

    es_state: Any
    key: jax.Array
    generation: jax.Array
    best_values: jax.Array  # open coordinates of the best candidate seen, parameter units
    best_fitness: jax.Array
    n_nonfinite: jax.Array  # candidates whose fitness was NaN/inf, cumulative


@struct.dataclass
class Proposal:
    """One generation's candidates between ask and tell (see ``LayerOptimizer.propose``)."""

    key: jax.Array  # the search's next RNG key
    k_eval: jax.Array  # the scenario key every candidate of the generation is evaluated on
    k_tell: jax.Array
    z: jax.Array  # (population, k) optimiser points
    values: jax.Array  # (population, k) the same in parameter units, inside the bounds
    theta: jax.Array  # (population, n) full parameter vectors
    es_state: Any  # the strategy's state after ask


@dataclasses.dataclass(frozen=True)
class Problem:
    """One layer as the optimiser sees it: where the open coordinates sit and start."""

    registry: Registry
    open_idx: np.ndarray
    base: np.ndarray  # full theta: frozen values everywhere, initial values at open_idx

    @property
    def center(self) -> np.ndarray:
        return self.base[self.open_idx]

    @property
    def dim(self) -> int:
        return int(self.open_idx.size)

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of the open coordinates in optimiser units (lower, upper)."""
        reg, idx, c = self.registry, self.open_idx, self.center
        return (reg.lower[idx] - c) / reg.scales[idx], (reg.upper[idx] - c) / reg.scales[idx]

    def excess(self, z):
        """How far each coordinate of ``z`` lies outside the box (>= 0, optimiser units).

        Computed against the box itself, not by clipping and mapping back: that round trip
        leaves float32 residues of ~1e-7 on every coordinate, which made every candidate
        count as outside."""
        lo, hi = (jnp.asarray(b, jnp.float32) for b in self.box())
        return jnp.maximum(lo - z, 0.0) + jnp.maximum(z - hi, 0.0)

    def candidates(self, z):
        """Full, in-bounds parameter vectors for optimiser points ``z`` (..., k)."""
        vals = self.registry.to_units(z, self.open_idx, self.center)
        return Registry.embed(self.base, self.open_idx, vals)


def make_strategy(name: str, population: int, dim: int, std_init: float = 1.0,
                  box: tuple[np.ndarray, np.ndarray] | None = None, **params):
    """A learner by name and its params: an evosax strategy (``CMA_ES``, ``Sep_CMA_ES``,
    ``SNES``, ``SimpleGA``, ``RandomSearch``, ...) or one of ``oll.learners.LEARNERS``
    (``NelderMead``, ``PolicyGradient``).

    ``box`` (lower, upper per coordinate, optimiser units) is what some learners need
    besides ``std_init``: ``RandomSearch`` samples uniformly inside it and the learners of
    ``oll.learners`` size their moves by its widths (``ranges``); an unbounded coordinate
    counts as ``4 * std_init`` wide there. Genetic algorithms mutate with ``std_init``.
    ``params`` override the strategy's own parameters (unknown ones are refused)."""
    import optax
    from evosax.algorithms import algorithms

    from oll.learners import LEARNERS

    known = {**algorithms, **LEARNERS}
    if name not in known:
        raise OptimizerError(f"unknown strategy {name!r}; known: {sorted(known)}")
    lo, hi = (np.full(dim, -np.inf), np.full(dim, np.inf)) if box is None else box
    width = np.asarray(hi, np.float64) - np.asarray(lo, np.float64)
    ranges = jnp.asarray(np.where(np.isfinite(width), width, 4.0 * std_init), jnp.float32)
    kwargs = {}
    if "std_schedule" in inspect.signature(known[name].__init__).parameters:
        kwargs["std_schedule"] = optax.constant_schedule(float(std_init))
    if name == "RandomSearch":
        kwargs["sampling_fn"] = _uniform_sampler(lo, hi, std_init)
    try:
        strategy = known[name](population_size=population, solution=jnp.zeros(dim), **kwargs)
    except ValueError as e:
        raise OptimizerError(f"strategy {name}: {e}") from None
    es_params = strategy.default_params
    fields = {f.name for f in dataclasses.fields(es_params)}
    updates = {"std_init": std_init, **params}
    for k in list(updates):
        if k not in fields:
            if k == "std_init":  # population-based strategies have no std_init
                updates.pop(k)
                continue
            raise OptimizerError(f"strategy {name} has no parameter {k!r}; has "
                                 f"{sorted(fields - {'ranges'})}")
    if "ranges" in fields:
        updates["ranges"] = ranges
    es_params = es_params.replace(**{k: jnp.asarray(v, dtype=jnp.float32) if k == "std_init"
                                     else v for k, v in updates.items()})
    return strategy, es_params


def _uniform_sampler(lo, hi, std_init: float):
    """Uniform samples in the box; a normal with ``std_init`` along unbounded coordinates."""
    lo, hi = (jnp.asarray(b, jnp.float32) for b in (lo, hi))
    bounded = jnp.isfinite(lo) & jnp.isfinite(hi)

    def sample(key):
        k_u, k_n = jax.random.split(key)
        u = jax.random.uniform(k_u, lo.shape)
        return jnp.where(bounded, jnp.where(bounded, lo, 0.0) + u * jnp.where(
            bounded, hi - lo, 0.0), std_init * jax.random.normal(k_n, lo.shape))

    return sample


def population_sharding(devices="all"):
    """A sharding that spreads the population axis over devices, or None for one device.

    ``devices``: ``"all"`` (every visible device, across hosts after
    ``jax.distributed.initialize``), an integer N (the first N), or 1 / None (no sharding).
    Optimiser state stays replicated; only candidates x scenarios are split.
    """
    from jax.sharding import Mesh, NamedSharding, PartitionSpec

    devs = jax.devices()
    if devices in (None, 1, "1"):
        return None
    n = len(devs) if devices == "all" else int(devices)
    if not 1 <= n <= len(devs):
        raise OptimizerError(f"devices={devices!r}: {len(devs)} device(s) visible")
    if n == 1:
        return None
    return NamedSharding(Mesh(np.array(devs[:n]), ("pop",)), PartitionSpec("pop"))


def search_spread(es_state) -> jax.Array:
    """Mean per-coordinate standard deviation of the search distribution (optimiser units).

    CMA-ES's global step size ``std`` alone says little: it trades off against the
    covariance ``C`` (a step size of 3,700 with eigenvalues of C near 1e-7 samples within a
    unit or two), so this is ``std * sqrt(diag C)`` where there is a ``C``, else ``std``."""
    std = jnp.asarray(getattr(es_state, "std", jnp.nan), jnp.float32)
    cov = getattr(es_state, "C", None)
    if cov is not None:  # full (CMA-ES) or diagonal (separable CMA-ES: a vector)
        diag = cov if jnp.ndim(cov) == 1 else jnp.diagonal(cov)
        return jnp.mean(std * jnp.sqrt(jnp.maximum(diag, 0.0)))
    return jnp.mean(std)


def run_steps(step, state, n: int):
    """``n`` calls of a compiled generation ``step``; metrics stacked (generation first)."""
    rows = []
    for _ in range(n):
        state, m = step(state)
        rows.append(m)
    return state, jax.tree.map(lambda *x: jnp.stack(x), *rows)


def _is_distribution_based(strategy) -> bool:
    from evosax.algorithms.distribution_based.base import DistributionBasedAlgorithm

    return isinstance(strategy, DistributionBasedAlgorithm)


def _is_number(v) -> bool:
    """A real number (Python or numpy), not a bool or a string."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


class LayerOptimizer:
    """Builds and runs the jitted generation loop for one ``Problem`` and task."""

    def __init__(self, problem: Problem, evaluate: EvaluateFn, population: int,
                 optimizer: Mapping[str, Any] | None = None, sharding=None):
        cfg = dict(optimizer or {})
        unknown = set(cfg) - _OPTIMIZER_KEYS
        if unknown:
            raise OptimizerError(f"unknown optimizer option(s) {sorted(unknown)}; "
                                 f"allowed: {sorted(_OPTIMIZER_KEYS)}")
        # Refused here, not left to run: a population of one has no ranking (CMA-ES's weights
        # become NaN) and a step size <= 0 or non-finite samples nothing; both ran to a NaN
        # checkpoint before.
        if not _is_number(population) or population != int(population) or population < 2:
            raise OptimizerError(f"population must be an integer >= 2 (the strategies rank "
                                 f"candidates against each other), got {population!r}")
        std_init = cfg.get("std_init", 1.0)
        if not _is_number(std_init) or not np.isfinite(std_init) or std_init <= 0:
            raise OptimizerError(f"std_init must be a finite number > 0, got {std_init!r}")
        bound_penalty = cfg.get("bound_penalty", 1.0)
        if not _is_number(bound_penalty) or not np.isfinite(bound_penalty) or bound_penalty < 0:
            raise OptimizerError(f"bound_penalty must be a finite number >= 0, got "
                                 f"{bound_penalty!r}")
        self.problem = problem
        self.population = int(population)
        name = cfg.get("strategy", "CMA_ES")
        extra = {k: cfg[k] for k in ("std_min", "std_max") if k in cfg}
        params = cfg.get("params") or {}
        if not isinstance(params, Mapping):
            raise OptimizerError(f"optimizer.params must be a mapping of strategy parameters, "
                                 f"got {params!r}")
        self.strategy, self.es_params = make_strategy(
            name, self.population, problem.dim, float(std_init), box=problem.box(),
            **extra, **params)
        self.strategy_name = name
        self.std_init = float(std_init)
        self.bound_penalty = float(bound_penalty)
        self._evaluate = evaluate
        self._sharding = sharding if sharding is not None else population_sharding(
            cfg.get("devices", 1))
        self._epochs = {}
        self._step = None
        self.compile_time: float | None = None
        self.compile_times: dict[int, float] = {}

    # -- pure pieces ---------------------------------------------------------------------------
    def init(self, key) -> OptState:
        k_init, k_run, k_pop = jax.random.split(key, 3)
        k = self.problem.dim
        if _is_distribution_based(self.strategy):
            es_state = self.strategy.init(k_init, jnp.zeros(k), self.es_params)
        else:
            # The layer's initial values and candidates around them, std_init apart.
            pop = self.std_init * jax.random.normal(k_pop, (self.population, k))
            pop = pop.at[0].set(0.0)
            es_state = self.strategy.init(k_init, pop, jnp.full(self.population, jnp.inf),
                                          self.es_params)
        return OptState(
            es_state=es_state, key=k_run, generation=jnp.int32(0),
            best_values=jnp.asarray(self.problem.center, dtype=jnp.float32),
            best_fitness=jnp.float32(-jnp.inf), n_nonfinite=jnp.int32(0))

    def evaluate_population(self, theta_pop, key):
        """Fitness and per-candidate metrics of a population (common scenario key).

        With a sharding, the population is padded to a multiple of the device count (pads
        repeat the first candidates and are dropped after evaluation) and split over devices.
        """
        evaluate = jax.vmap(self._evaluate, in_axes=(0, None))
        if self._sharding is None:
            return evaluate(theta_pop, key)
        from jax.sharding import PartitionSpec as P

        # Pin everything upstream (ask, embed) and downstream (tell) to a replicated layout so
        # sharding propagation cannot split the optimiser's own matrix work: results then do
        # not depend on the device count.
        replicated = jax.sharding.NamedSharding(self._sharding.mesh, P())
        theta_pop = jax.lax.with_sharding_constraint(theta_pop, replicated)
        n_dev = self._sharding.mesh.size
        pop = theta_pop.shape[0]
        pad = (-pop) % n_dev
        if pad:
            theta_pop = jnp.concatenate([theta_pop, theta_pop[:pad]], axis=0)
        sharded = jax.shard_map(evaluate, mesh=self._sharding.mesh, in_specs=(P("pop"), P()),
                                out_specs=P("pop"), check_vma=False)
        fitness, metrics = sharded(theta_pop, key)
        return jax.tree.map(
            lambda x: jax.lax.with_sharding_constraint(x, replicated)[:pop], (fitness, metrics))

    def propose(self, state: OptState) -> Proposal:
        """The ask half of a generation: candidates as optimiser points and full vectors."""
        key, k_ask, k_eval, k_tell = jax.random.split(state.key, 4)
        z, es_state = self.strategy.ask(k_ask, state.es_state, self.es_params)
        values = self.problem.registry.to_units(z, self.problem.open_idx, self.problem.center)
        theta = Registry.embed(self.problem.base, self.problem.open_idx, values)
        return Proposal(key=key, k_eval=k_eval, k_tell=k_tell, z=z, values=values, theta=theta,
                        es_state=es_state)

    def update(self, state: OptState, prop: Proposal, fitness, task_metrics):
        """The tell half: rank the evaluated candidates; returns (state, metrics)."""
        z, values = prop.z, prop.values
        fitness = jnp.asarray(fitness, dtype=jnp.float32)
        finite = jnp.isfinite(fitness)
        clean = jnp.where(finite, fitness, -jnp.inf)  # worst possible, ranked last
        excess = self.problem.excess(z)
        outside = jnp.sum(excess ** 2, axis=-1)
        ranked = clean - self.bound_penalty * outside
        es_state, _ = self.strategy.tell(prop.k_tell, z, -ranked, prop.es_state, self.es_params)
        i = jnp.argmax(clean)
        better = clean[i] > state.best_fitness
        n_ok = jnp.maximum(finite.sum(), 1)
        mean = jnp.where(finite, fitness, 0.0).sum() / n_ok
        var = jnp.where(finite, (fitness - mean) ** 2, 0.0).sum() / n_ok
        sigma = getattr(es_state, "std", jnp.float32(jnp.nan))
        metrics = {
            "generation": state.generation + 1,
            "best": clean[i], "mean": mean, "std": jnp.sqrt(var),
            "best_so_far": jnp.maximum(clean[i], state.best_fitness),
            "sigma": jnp.mean(jnp.asarray(sigma, dtype=jnp.float32)),
            "nonfinite": (~finite).sum().astype(jnp.int32),
            "spread": search_spread(es_state),
            "outside_bounds": jnp.any(excess > 0, axis=-1).mean(),
        }
        for name, v in (task_metrics or {}).items():
            v = jnp.asarray(v, dtype=jnp.float32)
            metrics[f"task/{name}"] = jnp.where(finite, v, 0.0).sum() / n_ok
        state = OptState(
            es_state=es_state, key=prop.key, generation=state.generation + 1,
            best_values=jnp.where(better, values[i], state.best_values),
            best_fitness=jnp.maximum(clean[i], state.best_fitness),
            n_nonfinite=state.n_nonfinite + metrics["nonfinite"])
        return state, metrics

    def generation(self, state: OptState, _=None):
        """One ask -> embed -> evaluate -> tell step; returns (state, metrics)."""
        prop = self.propose(state)
        fitness, task_metrics = self.evaluate_population(prop.theta, prop.k_eval)
        return self.update(state, prop, fitness, task_metrics)

    def step_fn(self, state: OptState):
        """The compiled generation ``state -> (state, metrics)``, compiled once ahead of
        time; ``compile_time`` holds the seconds it took (the persistent cache makes
        repeats cheap)."""
        if self._step is None:
            t0 = time.perf_counter()
            self._step = jax.jit(self.generation).lower(state).compile()
            self.compile_time = time.perf_counter() - t0
        return self._step

    def epoch_fn(self, n: int, state: OptState | None = None):
        """``state -> (state, metrics stacked over n generations)``: ``n`` calls of the one
        compiled generation (``step_fn``), dispatched without waiting for each other.

        One generation per call rather than a ``lax.scan`` over the epoch: a scan compiles
        one program per distinct epoch length, so a layer whose budget is not a multiple of
        ``checkpoint_every`` paid a second compile for its last epoch; the stepped generation
        is one program for the whole layer, and ``oll.study`` steps its runs the same way.
        Results are the same bit for bit (measured on CPU: the analytic benchmark's CLL layer,
        42 generations, scans of 1, 6, 7 and 14 against stepping). ``compile_times[n]`` is the
        compile paid when this epoch was first built (the whole compile for the first, 0
        after)."""
        if n not in self._epochs:
            before = self.compile_time
            if state is not None:
                self.step_fn(state)
            self.compile_times[n] = (self.compile_time or 0.0) - (before or 0.0)
            self._epochs[n] = lambda s: run_steps(self.step_fn(s), s, n)
        return self._epochs[n]

    def mean_values(self, state: OptState) -> np.ndarray:
        """The search distribution's mean in parameter units (distribution-based strategies)."""
        mean = getattr(state.es_state, "mean", None)
        if mean is None:
            return np.asarray(state.best_values)
        return np.asarray(self.problem.registry.to_units(mean, self.problem.open_idx,
                                                         self.problem.center))

    # -- host loop -----------------------------------------------------------------------------
    def run(self, state: OptState, generations: int, every: int = 10,
            callback: Callable[[OptState, list], None] | None = None) -> tuple[OptState, list]:
        """Run until ``state.generation == generations``, ``every`` generations per jitted call.

        After each epoch ``callback(state, rows)`` gets the new per-generation metric rows
        (plain floats) with ``wall_time`` (seconds per generation, compile excluded: see
        ``compile_times``) and ``evaluations`` (cumulative candidate evaluations) added.
        """
        history = []
        while int(state.generation) < generations:
            n = min(every, generations - int(state.generation))
            epoch = self.epoch_fn(n, state)
            t0 = time.perf_counter()
            state, m = epoch(state)
            m = jax.device_get(m)
            wall = time.perf_counter() - t0
            rows = [{k: (int(v[j]) if np.issubdtype(np.asarray(v).dtype, np.integer)
                         else float(v[j])) for k, v in m.items()} for j in range(n)]
            for r in rows:
                r["wall_time"] = wall / n
                r["evaluations"] = r["generation"] * self.population
            history.extend(rows)
            if callback is not None:
                callback(state, rows)
        return state, history

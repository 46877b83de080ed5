"""The generation loop: maximisation sign, bounds, NaN containment, strategy choice."""
import jax.numpy as jnp
import numpy as np
import pytest

from oll.optimize import LayerOptimizer, OptimizerError, Problem
from oll.params import ParamBlock, Registry


def problem(dim=4):
    reg = Registry([ParamBlock.uniform("x", dim, default=0.0, lower=-1.0, upper=2.0, scale=0.3),
                    ParamBlock.uniform("frozen", 2, default=0.7)])
    return Problem(reg, reg.indices("x"), reg.defaults.copy())


def sphere(target):
    def evaluate(theta, key):
        f = -jnp.sum((theta[:4] - target) ** 2)
        return f, {"frozen_sum": theta[4:].sum()}
    return evaluate


def run(evaluate, gens=30, strategy="CMA_ES", seed=0):
    opt = LayerOptimizer(problem(), evaluate, population=12, optimizer={"strategy": strategy})
    import jax

    state, hist = opt.run(opt.init(jax.random.PRNGKey(seed)), gens, every=10)
    return opt, state, hist


def test_maximises_fitness_and_keeps_frozen_values():
    target = jnp.array([0.5, -0.5, 1.0, 0.2])
    _, state, hist = run(sphere(target), gens=60)
    assert hist[-1]["best_so_far"] > -1e-3 > hist[0]["best"]
    np.testing.assert_allclose(np.asarray(state.best_values), target, atol=0.03)
    assert all(abs(r["task/frozen_sum"] - 1.4) < 1e-6 for r in hist)
    assert [r["generation"] for r in hist] == list(range(1, 61))
    assert hist[-1]["evaluations"] == 60 * 12
    # converged well inside the box [-1, 2]: no candidate outside, the distribution shrunk
    assert hist[-1]["outside_bounds"] == 0.0
    assert hist[-1]["spread"] < 0.1 * hist[0]["spread"]


def test_spread_is_step_size_times_covariance():
    import jax

    from oll.optimize import search_spread

    opt = LayerOptimizer(problem(), sphere(jnp.zeros(4)), 12, {"std_init": 0.5})
    es = opt.init(jax.random.PRNGKey(0)).es_state
    assert float(search_spread(es)) == pytest.approx(0.5)
    es = es.replace(std=jnp.float32(1000.0), C=es.C * 1e-6)  # same distribution, other split
    assert float(search_spread(es)) == pytest.approx(1.0, rel=1e-5)


def test_candidates_stay_within_bounds():
    def push_up(theta, key):  # optimum far outside the upper bound (2.0)
        return jnp.sum(theta[:4]), {"max": theta[:4].max(), "min": theta[:4].min()}
    _, state, hist = run(push_up, gens=30)
    assert max(r["task/max"] for r in hist) <= 2.0 + 1e-6
    assert min(r["task/min"] for r in hist) >= -1.0 - 1e-6
    np.testing.assert_allclose(np.asarray(state.best_values), 2.0, atol=0.05)


def test_nonfinite_fitness_is_worst_and_counted():
    target = jnp.array([0.5, -0.5, 1.0, 0.2])
    base = sphere(target)

    def diverging(theta, key):
        f, m = base(theta, key)
        return jnp.where(theta[0] > 0.6, jnp.nan, f), m  # a region where "physics" blows up
    _, state, hist = run(diverging, gens=40)
    assert int(state.n_nonfinite) == sum(r["nonfinite"] for r in hist) > 0
    assert all(np.isfinite(r["mean"]) and np.isfinite(r["std"]) for r in hist)
    assert np.isfinite(float(state.best_fitness)) and float(state.best_values[0]) <= 0.6
    assert hist[-1]["best_so_far"] > -0.05


def test_other_evosax_strategy_by_config():
    _, _, hist = run(sphere(jnp.zeros(4)), gens=20, strategy="SNES")
    assert hist[-1]["best_so_far"] > hist[0]["best"]


def test_bad_optimizer_config():
    with pytest.raises(OptimizerError, match="unknown strategy"):
        LayerOptimizer(problem(), sphere(jnp.zeros(4)), 8, {"strategy": "Nelder_Mead"})
    with pytest.raises(OptimizerError, match="unknown optimizer option"):
        LayerOptimizer(problem(), sphere(jnp.zeros(4)), 8, {"sigma": 1.0})


def test_bound_penalty_keeps_the_search_at_the_box():
    """Fitness is flat past a bound (candidates are clipped): without the penalty the
    search drifts far out (ties everywhere); with it, it stays at the bound."""
    import jax

    def push_up(theta, key):  # optimum at the upper bound 2.0 (z = 2 / 0.3 = 6.7 units)
        return jnp.sum(theta[:4]), {}

    out = {}
    for penalty in (0.0, 1.0):
        opt = LayerOptimizer(problem(), push_up, population=12,
                             optimizer={"bound_penalty": penalty})
        state, hist = opt.run(opt.init(jax.random.PRNGKey(0)), 80, every=20)
        out[penalty] = (np.asarray(state.es_state.mean), hist)
    free_mean, _ = out[0.0]
    kept_mean, kept_hist = out[1.0]
    edge = 2.0 / 0.3
    assert free_mean.min() > edge + 5
    np.testing.assert_allclose(kept_mean, edge, atol=1.0)
    assert kept_hist[-1]["sigma"] < 1.0
    assert 0.0 <= kept_hist[-1]["outside_bounds"] <= 1.0
    with pytest.raises(OptimizerError, match="bound_penalty"):
        LayerOptimizer(problem(), push_up, 8, {"bound_penalty": -1.0})

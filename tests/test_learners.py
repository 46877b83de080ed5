"""Learners behind one interface (CMA-ES, evosax's GA, batched Nelder-Mead, Kohl-Stone policy
gradient): each beats random search at equal evaluations on the analytic domain, resumes
bit-identically inside layers that reopen earlier ones, and refuses bad settings."""
import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from oll.curriculum import Curriculum
from oll.learners import LEARNERS, NelderMead, PolicyGradient
from oll.optimize import LayerOptimizer, OptimizerError, Problem, make_strategy
from oll.params import ParamBlock, Registry
from oll.runner import run_curriculum

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIGS = os.path.join(ROOT, "configs", "optimizer")
# Every learner a config file offers, by its file (random search is the baseline).
LEARNER_FILES = ["cma_es", "sep_cma_es", "snes", "simple_ga", "nelder_mead", "policy_gradient"]


def optimizer_config(name):
    import yaml

    with open(os.path.join(CONFIGS, f"{name}.yaml")) as f:
        return yaml.safe_load(f)


def synthetic(gens, population=16, scenarios=2, layers=None):
    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    spec = dict(cur.spec)
    spec["layers"] = [dict(l, generations=g, population=population, scenarios=scenarios)
                      for l, g in zip(spec["layers"], gens)]
    return Curriculum.from_dict(spec)


def run(cur, d, optimizer, layers=None, **kw):
    return run_curriculum(cur, str(d), seed=3, checkpoint_every=4, progress=False,
                          tensorboard=False, optimizer=optimizer, layers=layers, **kw)


def strip(history):
    return {k: [{m: v for m, v in r.items() if m != "wall_time"} for r in rows]
            for k, rows in history.items()}


def test_every_learner_config_names_a_known_strategy():
    from evosax.algorithms import algorithms

    for name in LEARNER_FILES + ["random_search"]:
        assert optimizer_config(name)["strategy"] in {**algorithms, **LEARNERS}, name


@pytest.fixture(scope="module")
def random_search_best(tmp_path_factory):
    """Random search's best fitness on Sub_A (24 coordinates) after 30 x 16 evaluations."""
    d = tmp_path_factory.mktemp("rs")
    r = run(synthetic((30, 1, 1)), d, optimizer_config("random_search"), layers=["Sub_A"])
    return r.results["Sub_A"]["best_fitness"]


@pytest.mark.parametrize("name", LEARNER_FILES)
def test_learner_beats_random_search_at_equal_evaluations(name, tmp_path, random_search_best):
    r = run(synthetic((30, 1, 1)), tmp_path, optimizer_config(name), layers=["Sub_A"])
    rows = r.history["Sub_A"]
    assert rows[-1]["evaluations"] == 30 * 16  # budgets are counted in evaluations
    best = r.results["Sub_A"]["best_fitness"]
    # Measured (seed 3 and others): random search about -320, every learner above -60.
    assert best > random_search_best / 3, (name, best, random_search_best)
    assert rows[-1]["best_so_far"] > rows[0]["best"]


@pytest.mark.parametrize("name", ["simple_ga", "nelder_mead", "policy_gradient"])
def test_learner_resumes_bit_identical_inside_a_reopening_layer(name, tmp_path):
    """Stopped inside Sub_A, inside Sub_B and twice inside Joint (which uses both and reopens
    their seam coordinates): the same store, history and parameter files as one run."""
    cur, opt = synthetic((6, 6, 8), population=8, scenarios=1), optimizer_config(name)
    full = run(cur, tmp_path / "full", opt)
    for stop in (4, 6, 4, 2):  # stops at Sub_A 4, Sub_B 4, Joint 2, Joint 4
        run(cur, tmp_path / "part", opt, stop_after_generations=stop)
    part = run(cur, tmp_path / "part", opt)
    assert part.completed == full.completed == ["Sub_A", "Sub_B", "Joint"]
    assert np.array_equal(part.theta, full.theta)
    assert strip(part.history) == strip(full.history)
    assert (tmp_path / "part/params/all.txt").read_text() == \
        (tmp_path / "full/params/all.txt").read_text()


def box_problem(dim=3, lower=-1.0, upper=3.0):
    reg = Registry([ParamBlock.uniform("x", dim, default=0.0, lower=lower, upper=upper,
                                       scale=0.5)])
    return Problem(reg, reg.indices("x"), reg.defaults.copy())


def test_nelder_mead_starts_from_cherubinis_simplex_and_evaluates_it_first():
    problem = box_problem()  # box width 4 / 0.5 = 8 optimiser units per coordinate
    strategy, params = make_strategy("NelderMead", 4, 3, box=problem.box())
    state = strategy.init(jax.random.PRNGKey(0), jnp.zeros(3), params)
    steps = np.asarray(state.simplex[1:])
    np.testing.assert_allclose(np.abs(steps), 0.2 * 8.0 * np.eye(3), atol=1e-6)
    assert np.all(np.asarray(state.simplex[0]) == 0.0)
    # The 4 vertices are the first generation's candidates; their values are stored as told.
    z, state = strategy.ask(jax.random.PRNGKey(1), state, params)
    np.testing.assert_array_equal(np.asarray(z), np.asarray(state.simplex))
    f = jnp.array([3.0, 1.0, 2.0, 4.0])
    state, _ = strategy.tell(jax.random.PRNGKey(2), z, f, state, params)
    np.testing.assert_array_equal(np.asarray(state.values), np.asarray(f))
    assert not np.any(np.asarray(state.pending))
    np.testing.assert_array_equal(np.asarray(state.mean), np.asarray(state.simplex[1]))


def test_nelder_mead_step_reflects_the_worst_vertex_and_shrinks_when_nothing_helps():
    strategy = NelderMead(4, jnp.zeros(2))
    params = strategy.default_params
    simplex = jnp.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    state = strategy._init(jax.random.PRNGKey(0), params).replace(
        simplex=simplex, values=jnp.array([0.0, 1.0, 2.0]), pending=jnp.zeros(3, bool))
    z, _ = strategy.ask(jax.random.PRNGKey(1), state, params)
    # the worst vertex (0, 1) through the centroid (0.5, 0): reflection, expansion, contractions
    np.testing.assert_allclose(np.asarray(z), [[1.0, -1.0], [1.5, -2.0], [0.75, -0.5],
                                               [0.25, 0.5]])
    moved, _ = strategy.tell(jax.random.PRNGKey(2), z, jnp.array([0.5, 0.7, 0.6, 0.9]), state,
                             params)  # reflection beats the kept vertex 1.0 but not the best
    np.testing.assert_allclose(np.asarray(moved.simplex[2]), [1.0, -1.0])
    assert float(moved.values[2]) == 0.5
    shrunk, _ = strategy.tell(jax.random.PRNGKey(2), z, jnp.full(4, 9.0), state, params)
    np.testing.assert_allclose(np.asarray(shrunk.simplex), [[0, 0], [0.5, 0], [0, 0.5]])
    np.testing.assert_array_equal(np.asarray(shrunk.pending), [False, True, True])


def test_policy_gradient_steps_eta_epsilons_downhill():
    strategy = PolicyGradient(30, jnp.zeros(2))
    params = strategy.default_params.replace(ranges=jnp.array([2.0, 2.0]))
    state = strategy.init(jax.random.PRNGKey(0), jnp.zeros(2), params)
    z, state = strategy.ask(jax.random.PRNGKey(1), state, params)
    eps = 0.1 * 2.0
    assert set(np.round(np.asarray(z) / eps).ravel().tolist()) <= {-1.0, 0.0, 1.0}
    state, _ = strategy.tell(jax.random.PRNGKey(2), z, z[:, 0], state, params)  # minimise x0
    mean = np.asarray(state.mean)
    # a step of exactly eta = 3 perturbation units, mostly down x0 (x1's estimate is noise)
    assert np.linalg.norm(mean) == pytest.approx(3.0 * eps, rel=1e-5)
    assert mean[0] < -2.5 * eps


def test_learners_track_the_box_and_refuse_bad_settings():
    problem = box_problem()
    f = lambda theta, key: (-jnp.sum(theta ** 2), {})
    opt = LayerOptimizer(problem, f, 8, {"strategy": "PolicyGradient",
                                        "params": {"epsilon": 0.05}})
    np.testing.assert_allclose(np.asarray(opt.es_params.ranges), 8.0)
    assert float(opt.es_params.epsilon) == pytest.approx(0.05)
    with pytest.raises(OptimizerError, match="population >= 4"):
        LayerOptimizer(problem, f, 3, {"strategy": "NelderMead"})
    with pytest.raises(OptimizerError, match="has no parameter 'epsilon'"):
        LayerOptimizer(problem, f, 8, {"strategy": "NelderMead", "params": {"epsilon": 1}})
    with pytest.raises(OptimizerError, match="optimizer.params must be a mapping"):
        LayerOptimizer(problem, f, 8, {"strategy": "NelderMead", "params": [1]})


def test_random_search_samples_inside_the_box():
    problem = box_problem()
    strategy, params = make_strategy("RandomSearch", 64, 3, box=problem.box())
    state = strategy.init(jax.random.PRNGKey(0), jnp.zeros(3), params)
    z, _ = strategy.ask(jax.random.PRNGKey(1), state, params)
    lo, hi = problem.box()
    assert np.all(np.asarray(z) >= lo) and np.all(np.asarray(z) <= hi)
    assert np.ptp(np.asarray(z), axis=0).min() > 0.5 * (hi - lo).min()

"""The T1 tasks' model randomisation per scenario (``envs.booster.tasks.common``): what it
scales, by how much, what it leaves alone, its option checks and the run identity."""
import jax
import numpy as np
import pytest

from oll import tasks


@pytest.fixture(scope="module")
def world(t1):  # through t1: the T1 tasks registered for this module only
    from envs.booster.tasks import common

    m, mx = common.world(False, {"self_collision": True})
    return common, m, mx, common.Layout.of(m)


class Noisy:
    friction_noise, mass_noise = 0.1, 0.05


class Quiet:
    friction_noise = mass_noise = 0.0


def test_zero_noise_is_the_built_model(world):
    common, _, mx, L = world
    assert common.scenario_model(mx, L, jax.random.PRNGKey(0), Quiet) is mx
    assert common.noise_factors(jax.random.PRNGKey(0), 0.0, 0.0) == (1.0, 1.0)


def test_each_scenario_scales_every_contacts_friction_and_the_torso_by_one_draw(world):
    common, m, mx, L = world
    keys = jax.random.split(jax.random.PRNGKey(1), 16)
    out = jax.vmap(lambda k: common.scenario_model(mx, L, k, Noisy))(keys)
    geom = np.asarray(out.geom_friction) / np.asarray(mx.geom_friction)[None]
    pair = np.asarray(out.pair_friction) / np.asarray(mx.pair_friction)[None]
    f = geom[:, 0, 0]
    assert m.npair > 0 and np.all((f >= 0.9) & (f <= 1.1)) and np.ptp(f) > 0.05
    np.testing.assert_allclose(geom[:, :, 0], f[:, None].repeat(m.ngeom, 1), rtol=1e-6)
    np.testing.assert_allclose(pair[:, :, :2], f[:, None, None] * np.ones((1, m.npair, 2)),
                               rtol=1e-6)  # sliding: the contacts MJX makes from the pairs
    np.testing.assert_allclose(geom[:, :, 1:], 1.0, rtol=1e-6)  # torsional, rolling kept
    np.testing.assert_allclose(pair[:, :, 2:], 1.0, rtol=1e-6)
    with np.errstate(invalid="ignore"):  # the world body's mass is 0
        mass = np.asarray(out.body_mass) / np.asarray(mx.body_mass)[None]
    s = mass[:, L.torso]
    assert np.all((s >= 0.95) & (s <= 1.05)) and np.ptp(s) > 0.02
    others = np.delete(np.arange(m.nbody), [0, L.torso])
    np.testing.assert_allclose(mass[:, others], 1.0)
    inertia = np.asarray(out.body_inertia)[:, L.torso] / np.asarray(mx.body_inertia)[L.torso]
    np.testing.assert_allclose(inertia, s[:, None].repeat(3, 1), rtol=1e-6)
    assert not np.allclose(f, s)  # two independent draws
    fs = [common.scenario_noise(k, Noisy) for k in keys[:3]]  # what the C replays take
    np.testing.assert_allclose([float(a) for a, _ in fs], f[:3], rtol=1e-6)
    np.testing.assert_allclose([float(b) for _, b in fs], s[:3], rtol=1e-6)


def test_the_c_model_takes_the_same_change(world):
    from envs.booster.model import build_model

    common, _, _, _ = world
    c = build_model("T1")
    p = common.perturbed_model_c(c, 0.9, 1.04)
    torso = c.body("torso").id
    np.testing.assert_allclose(p.geom_friction[:, 0], 0.9 * c.geom_friction[:, 0])
    np.testing.assert_allclose(p.geom_friction[:, 1:], c.geom_friction[:, 1:])
    assert p.body_mass[torso] == pytest.approx(1.04 * c.body_mass[torso])
    np.testing.assert_allclose(p.body_inertia[torso], 1.04 * c.body_inertia[torso])
    assert np.array_equal(np.delete(p.body_mass, torso), np.delete(c.body_mass, torso))
    assert c.body_mass[torso] != p.body_mass[torso]  # a copy: the built model is unchanged


def test_a_scenarios_model_is_a_function_of_its_key(world):
    common, _, mx, L = world
    key = jax.random.PRNGKey(3)
    a = common.scenario_model(mx, L, key, Noisy)
    b = common.scenario_model(mx, L, jax.random.PRNGKey(4), Noisy)
    assert float(a.body_mass[L.torso]) != float(b.body_mass[L.torso])
    np.testing.assert_array_equal(np.asarray(common.scenario_model(mx, L, key, Noisy)
                                             .geom_friction), np.asarray(a.geom_friction))


@pytest.mark.parametrize("option,value", [("friction_noise", 1.0), ("mass_noise", -0.1)])
def test_noise_outside_zero_to_one_fails_naming_the_option(t1, option, value):
    with pytest.raises(tasks.TaskOptionError, match=rf"{option} must be in \[0, 1\)"):
        tasks.configure("t1_getup_back", None, **{option: value})


def test_the_getups_randomise_by_default_and_old_runs_keep_their_identity(t1):
    back = tasks.resolved_config("t1_getup_back")
    assert back["friction_noise"] > 0 and back["mass_noise"] > 0
    walk = tasks.resolved_config("t1_walk_to_target")  # recorded before the option existed
    assert "friction_noise" not in walk and "mass_noise" not in walk
    assert tasks.resolved_config("t1_walk_to_target", friction_noise=0.1)["friction_noise"] \
        == 0.1
    assert "friction_noise" not in tasks.resolved_config("t1_getup_back", friction_noise=0.0)

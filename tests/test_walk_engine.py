"""The walk engine as pure math: timing, step control, standing, parameter plumbing.

No physics here: sensors are synthesised from the engine's own commands.
"""
import numpy as np
import pytest
import jax
import jax.numpy as jnp

from envs import walk
from envs.nao import constants as C


@pytest.fixture(scope="module")
def engine():
    return walk.WalkEngine.from_facts(0)


@pytest.fixture(scope="module")
def params():
    return walk.load_walk_params(0)


def _sensors(eng, q):
    return walk.WalkSensors(q=q, gyro=jnp.zeros(3), accel=jnp.array([0.0, 0.0, 9.81]))


def _run(eng, p, cmds):
    """Scan the engine over a command sequence with 'perfect' joints (sensed = commanded)."""

    def body(s, c):
        s2, q = eng.step(p, s, c, _sensors(eng, s.desired))
        return s2, (q, s2.phi, s2.swing, s2.step, s2.standing, s2.phi_end)

    return jax.lax.scan(body, eng.init(), jnp.asarray(cmds, jnp.float32))


def test_param_names_and_vectors(params):
    assert len(walk.WALK_PARAM_NAMES) == 27 and len(walk.TOE_PARAM_NAMES) == 6
    assert walk.WALK_PARAM_NAMES[1] == "max_step_size_x"
    assert "phase_length" in walk.WALK_PARAM_NAMES
    v = params.to_vector(27)
    p2 = walk.WalkParams.from_vector(v)
    np.testing.assert_allclose(np.asarray(p2.to_vector()), np.asarray(params.to_vector()))
    batch = walk.WalkParams.from_vector(jnp.stack([v, v + 1.0]))
    assert batch.phase_length.shape == (2,)
    with pytest.raises(ValueError):
        walk.WalkParams.from_vector(jnp.zeros(5))


@pytest.mark.parametrize("body_type", [0, 1, 2, 3, 4])
def test_hand_tuned_sets_within_bounds(body_type):
    lo, hi, sc = walk.walk_bounds(body_type)
    names = walk.param_names(body_type)
    assert len(names) == (33 if body_type == 4 else 27)
    for which in ("default", "sprint", "positioning", "approach"):
        d = walk.walk_defaults(body_type, which)
        bad = [n for n, x, a, b in zip(names, d, lo, hi) if not a <= x <= b]
        assert not bad, (which, bad)
    assert np.all(sc > 0)


def test_registry_block():
    from oll import params as oll_params
    block = walk.walk_param_block("walk_goto_target", 0)
    assert isinstance(block, oll_params.ParamBlock)
    assert block.names == walk.WALK_PARAM_NAMES
    reg = oll_params.Registry([block])
    view = walk.WalkParams.from_vector(jnp.asarray(reg.defaults[reg.block_slice(block.name)]))
    assert float(view.phase_length) == pytest.approx(walk.walk_param_dict(0)["phase_length"])


def test_phase_converges_to_pendulum_match(engine, params):
    _, (q, phi, swing, step, standing, phi_end) = _run(engine, params, [[0.2, 0, 0]] * 200)
    k = np.sqrt(walk.G_MM / float(params.walk_height))
    # phase ends where the sway crosses zero: cosh(0.5 k phi_end) = 3
    assert np.cosh(0.5 * k * float(phi_end[-1])) == pytest.approx(3.0, rel=1e-3)
    # legs alternate
    sw = np.asarray(swing)
    assert np.sum(np.abs(np.diff(sw)) > 0) > 10
    assert np.all(np.isfinite(np.asarray(q)))


def test_step_smoothing_clipping_and_ellipse(engine, params):
    p = params
    # a huge forward + side request saturates on the max-step ellipse, direction kept
    _, (_, _, _, step, _, _) = _run(engine, p, [[10.0, 10.0, 10.0]] * 300)
    sx, sy, st = np.asarray(step[-1])
    mx, my = float(p.max_step_size_x) * 1e-3, float(p.max_step_size_y) * 1e-3
    assert (sx / mx) ** 2 + (sy / my) ** 2 == pytest.approx(1.0, abs=1e-3)
    assert sx / sy == pytest.approx(1.0, rel=1e-3)  # the request's direction is kept
    assert st == pytest.approx(float(p.max_step_size_angle), rel=1e-4)
    # first-order P approach: after one cycle step = gain * desired
    _, (_, _, _, step, _, _) = _run(engine, p, [[0.1, 0, 0]] * 2)
    want = 0.1 * float(p.phase_length)
    assert float(step[1][0]) == pytest.approx(float(p.pid_step_size_x) * want, rel=1e-3)


def test_stands_after_cooldown_and_restarts(engine, params):
    cmds = [[0.2, 0, 0]] * 100 + [[0, 0, 0]] * 150 + [[0, 0.1, 0]] * 20
    _, (q, phi, swing, step, standing, _) = _run(engine, params, cmds)
    standing = np.asarray(standing)
    assert not standing[99]
    i_stand = int(np.argmax(standing[100:])) + 100
    assert standing[100:250].any() and i_stand >= 100 + int(0.5 / 0.02)
    assert standing[249] and not standing[-1]
    # while standing the pose is constant and symmetric
    qs = np.asarray(q)
    np.testing.assert_allclose(qs[240], qs[245], atol=1e-5)
    names = C.joint_names(0)
    li, ri = names.index("llj3"), names.index("rlj3")
    assert qs[245][li] == pytest.approx(qs[245][ri], abs=1e-4)


def test_com_error_shrinks_steps(engine, params):
    p = params.replace_values(max_normal_com_error=1.0, max_acceptable_com_error=5.0)
    # sensors report a posture far from the commanded one: large COM error
    bad = walk.WalkSensors(q=jnp.zeros(engine.n_joints).at[C.joint_names(0).index("llj3")].set(1.0),
                           gyro=jnp.zeros(3), accel=jnp.array([0.0, 0.0, 9.81]))
    eng = walk.WalkEngine.for_body_type(0)  # with the model's COM
    step = jax.jit(eng.step)
    s = eng.init()
    for _ in range(30):
        s, _ = step(params, s, jnp.array([0.3, 0, 0]), _sensors(eng, s.desired))
    free = float(s.step[0])
    s2 = s
    for _ in range(30):
        s2, _ = step(p, s2, jnp.array([0.3, 0, 0]), bad)
    assert free > 0.01 and float(s2.step[0]) < 0.2 * free


def test_vmap_over_params_states_commands(engine, params):
    n = 4
    pv = params.to_vector()
    pb = walk.WalkParams.from_vector(jnp.stack([pv] * n).at[:, 10].set(
        jnp.linspace(0.06, 0.2, n)))  # different phase lengths
    sb = jax.vmap(lambda _: engine.init())(jnp.arange(n))
    cb = jnp.tile(jnp.array([0.2, 0.05, 0.3]), (n, 1))
    sens = jax.vmap(lambda s: _sensors(engine, s.desired))(sb)
    step = jax.jit(jax.vmap(engine.step))
    s2, q = step(pb, sb, cb, sens)
    for _ in range(10):
        s2, q = step(pb, s2, cb, jax.vmap(lambda s: _sensors(engine, s.desired))(s2))
    assert q.shape == (n, 22) and np.all(np.isfinite(np.asarray(q)))
    assert len(set(np.round(np.asarray(s2.phi), 4))) > 1


def test_type4_toe_terms():
    eng = walk.WalkEngine.from_facts(4)
    p = walk.load_walk_params(4).replace_values(toe_const_offset=0.3, toe_amplitude=0.0)
    s = eng.init(standing=False)
    s, q = jax.jit(eng.step)(p, s, jnp.array([0.2, 0, 0]), _sensors(eng, jnp.zeros(24)))
    names = C.joint_names(4)
    assert q.shape == (24,)
    assert float(q[names.index("llj7")]) == pytest.approx(0.3, abs=1e-4)

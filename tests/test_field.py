"""Field and ball (MuJoCo C)."""
import mujoco
import numpy as np
import pytest

from envs import field
from envs.nao import build_model, layout


def test_ball_model():
    m = build_model(0, with_ball=True)
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
    assert m.body_mass[b] == pytest.approx(0.026)
    assert m.geom_size[g][0] == pytest.approx(0.042)


def test_ball_bounces_less_than_dropped():
    m = build_model(0, with_ball=True)
    d = mujoco.MjData(m)
    L = layout(m)
    field.beam(m, d, [(-3.0, 0.0, 0.0)], None, ball=(0.0, 0.0, 1.0))
    z = []
    for _ in range(int(3 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        z.append(d.qpos[L.ball_qadr + 2])
    z = np.array(z)
    first = int(np.argmax(z < 0.05))
    peak = z[first:].max()
    assert 0.3 < peak < 0.8  # SimSpark restitution 0.8 -> 0.64 m
    assert np.all(np.isfinite(d.qpos))


def test_ball_rolls_and_stops():
    m = build_model(0, with_ball=True)
    d = mujoco.MjData(m)
    L = layout(m)
    field.beam(m, d, [(-3.0, 0.0, 0.0)], None, ball=(0.0, 0.0))
    d.qvel[L.ball_dadr] = 4.0  # a kick: 4 m/s along x
    d.qvel[L.ball_dadr + 4] = 4.0 / field.BALL_RADIUS  # already rolling
    x = []
    for k in range(int(20 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        if k % 100 == 0:
            x.append(d.qpos[L.ball_qadr])
    v = np.linalg.norm(d.qvel[L.ball_dadr:L.ball_dadr + 3])
    assert v < 0.01  # stopped
    dist = d.qpos[L.ball_qadr]
    assert 2.0 < dist < 12.0  # drag (facts) dominates: ~3.9 m from 4 m/s
    assert d.qpos[L.ball_qadr + 2] == pytest.approx(field.BALL_RADIUS, abs=2e-3)
    assert np.all(np.diff(x) >= -1e-9)


def test_goal_check():
    r = field.BALL_RADIUS
    assert bool(field.ball_in_goal(np.array([15.0 + r + 0.01, 0.5, r]), 1))
    assert not bool(field.ball_in_goal(np.array([15.0 + r - 0.01, 0.5, r]), 1))  # on the line
    assert not bool(field.ball_in_goal(np.array([15.2, 1.2, r]), 1))  # wide of the post
    assert not bool(field.ball_in_goal(np.array([15.2, 0.0, 0.85]), 1))  # over the bar
    assert bool(field.ball_in_goal(np.array([-15.2, 0.0, r]), -1))




# --------------------------------------------------------------------------------------
# goal posts and crossbar collide with the ball (capsule-sphere pairs, MuJoCo C and MJX)


def _shoot(m, pos, vel, seconds=1.0, spin=True):
    """Ball from `pos` with velocity `vel` (rolling if on the floor); robot far away.
    Returns per-step ball positions and the final ball velocity."""
    d = mujoco.MjData(m)
    L = layout(m)
    field.beam(m, d, [(-3.0, 0.0, 0.0)], None, ball=tuple(pos))
    d.qvel[L.ball_dadr:L.ball_dadr + 3] = vel
    if spin:
        d.qvel[L.ball_dadr + 4] = vel[0] / field.BALL_RADIUS
    xs = []
    for _ in range(int(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
        xs.append(np.array(d.qpos[L.ball_qadr:L.ball_qadr + 3]))
    return np.array(xs), np.array(d.qvel[L.ball_dadr:L.ball_dadr + 3])


@pytest.fixture(scope="module")
def ball_world():
    return build_model(0, with_ball=True)


def test_goal_colliders_are_on_and_ball_only(ball_world):
    m = ball_world
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_PAIR, i) for i in range(m.npair)]
    goal = sorted(n for n in names if "goal" in n)
    assert goal == sorted(f"ball-goal_{s}_{p}" for s in "pn" for p in ("post_l", "post_r", "bar"))
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "goal_p_bar")
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE  # capsule-sphere: MJX has it
    assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0  # explicit pairs only
    off = build_model(0, with_ball=True, goal_colliders=False)
    assert off.npair == m.npair - 6


@pytest.mark.parametrize("side,speed", [(1, 3.0), (1, 10.0), (-1, 6.0)])
def test_ball_rolled_at_a_post_bounces_back(ball_world, side, speed):
    post_y = field.GOAL_WIDTH / 2 + field.GOAL_POST_RADIUS  # post centre
    xs, v = _shoot(ball_world, (side * 14.0, post_y, field.BALL_RADIUS), (side * speed, 0, 0))
    assert side * xs[:, 0].max() < field.HALF_LENGTH + field.BALL_RADIUS  # not past the line
    assert side * v[0] < -0.2 * speed  # rolling back into the field
    assert not np.any(np.asarray(field.ball_in_goal(xs, side)))


@pytest.mark.parametrize("speed", [6.0, 10.0])
def test_ball_shot_at_the_crossbar_bounces_back(ball_world, speed):
    """A ball in flight at the bar's height (0.82 m, its centre) comes back."""
    xs, v = _shoot(ball_world, (14.5, 0.3, 0.83), (speed, 0.0, 0.3), seconds=0.3, spin=False)
    assert xs[:, 0].max() < field.HALF_LENGTH + field.BALL_RADIUS
    assert v[0] < 0
    assert not np.any(np.asarray(field.ball_in_goal(xs, 1)))


def test_ball_between_the_posts_under_the_bar_enters_the_goal(ball_world):
    xs, _ = _shoot(ball_world, (14.0, 0.5, field.BALL_RADIUS), (5.0, 0, 0))
    assert np.any(np.asarray(field.ball_in_goal(xs, 1)))


@pytest.mark.slow
def test_goal_post_bounce_in_mjx(ball_world):
    """MJX 3.17 compiles the capsule-sphere goal pairs and agrees with MuJoCo C after 0.5 s
    of a 5 m/s roll into a post."""
    import jax
    from mujoco import mjx

    m = ball_world
    L = layout(m)
    d = mujoco.MjData(m)
    post_y = field.GOAL_WIDTH / 2 + field.GOAL_POST_RADIUS
    field.beam(m, d, [(-3.0, 0.0, 0.0)], None, ball=(14.0, post_y, field.BALL_RADIUS))
    d.qvel[L.ball_dadr] = 5.0
    mujoco.mj_forward(m, d)
    mx, dx = mjx.put_model(m), mjx.put_data(m, d)
    dx = jax.jit(lambda x: jax.lax.fori_loop(0, 100, lambda i, y: mjx.step(mx, y), x))(dx)
    for _ in range(100):
        mujoco.mj_step(m, d)
    b = slice(L.ball_qadr, L.ball_qadr + 3)
    v = slice(L.ball_dadr, L.ball_dadr + 2)  # horizontal: the rebound (measured 8 mm/s
    # apart; the vertical wobble after the hit, a few cm/s, differs more between the two)
    assert float(dx.qvel[L.ball_dadr]) < 0
    np.testing.assert_allclose(np.asarray(dx.qpos[b]), d.qpos[b], atol=5e-3)
    np.testing.assert_allclose(np.asarray(dx.qvel[v]), d.qvel[v], atol=2e-2)


def test_ball_placed_on_the_floor_comes_to_rest(ball_world):
    """A ball put down at z = radius settles within about 0.5 s (it used to keep a sub-mm
    hop at +-0.05 m/s, which the kick measurement read as touches)."""
    xs, v = _shoot(ball_world, (0.0, 0.0, field.BALL_RADIUS), (0.0, 0.0, 0.0), seconds=1.0)
    assert abs(v[2]) < 0.005
    assert abs(xs[-1, 2] - field.BALL_RADIUS) < 1e-3

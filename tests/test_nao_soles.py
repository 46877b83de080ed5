"""The Nao's sole spheres (``BuildOptions.sole_spheres``): what the model holds, what the foot
sensors read, how a task asks for them, and (slow) that a walk in MJX follows MuJoCo C with
them where it falls behind with box soles."""
import mujoco
import numpy as np
import pytest

from envs.nao import obs
from envs.nao.layout import layout
from envs.nao.model import SOLE_SPHERE_RADIUS, BuildOptions, build_model


def _pair_names(m):
    return {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_PAIR, i) for i in range(m.npair)}


@pytest.mark.parametrize("body_type", [0, 4])
def test_each_sole_box_touches_the_floor_by_spheres_at_its_corners(body_type):
    m = build_model(body_type, sole_spheres=True)
    boxes = {"l_foot": 8, "r_foot": 8, **({"l_toe": 4, "r_toe": 4} if body_type == 4 else {})}
    pairs = _pair_names(m)
    r = SOLE_SPHERE_RADIUS
    for box, n in boxes.items():
        spheres = [f"{box}_sole{i}" for i in range(n)]
        assert f"floor-{box}" not in pairs and f"ball-{box}" in pairs
        assert {f"floor-{s}" for s in spheres} <= pairs and f"floor-{box}_sole{n}" not in pairs
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, box)
        half, pos = m.geom_size[g], m.geom_pos[g]
        local = []
        for s in spheres:
            i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, s)
            assert m.geom_size[i, 0] == r and m.geom_bodyid[i] == m.geom_bodyid[g]
            local.append(m.geom_pos[i] - pos)
        local = np.array(local)
        # at the box's corners: centres on its vertical edges, flush with its sole and top
        np.testing.assert_allclose(np.abs(local[:, :2]), np.broadcast_to(half[:2], (n, 2)),
                                   atol=1e-9)
        np.testing.assert_allclose(local[:, 2].min() - r, -half[2], atol=1e-9)
        np.testing.assert_allclose(local[:, 2].max() + r, half[2], atol=1e-9)
        assert len({tuple(np.round(p, 9)) for p in local}) == n  # no two in one place
    assert m.nbody == build_model(body_type).nbody  # massless geoms, no new bodies
    np.testing.assert_allclose(m.body_mass, build_model(body_type).body_mass)


def test_foot_sensors_read_the_spheres_as_the_box():
    """Standing 1 s in MuJoCo C: the feet carry the same load through spheres as through
    boxes (the layout lists the spheres as the feet's floor geoms)."""
    reads = []
    for spheres in (False, True):
        m = build_model(0, with_ball=False, sole_spheres=spheres)
        L = layout(m)
        assert (L.sole_geoms[0, :, :9] >= 0).all() == spheres
        d = mujoco.MjData(m)
        for _ in range(200):
            mujoco.mj_step(m, d)
        force, cop = obs.foot_contacts_c(m, d, L)
        reads.append((force, cop))
    assert reads[0][0].min() > 20.0  # about half the robot's weight on each foot
    np.testing.assert_allclose(reads[1][0], reads[0][0], rtol=1e-3)
    np.testing.assert_allclose(reads[1][1], reads[0][1], atol=1e-3)


def test_sole_spheres_are_a_task_physics_option_off_by_default():
    from envs.skills import sim
    from envs.tasks import base, common

    assert BuildOptions().sole_spheres is False
    assert base.physics_defaults()["sole_spheres"] is False
    m, _ = common.world(0, 1, False, None)
    assert "floor-l_foot" in _pair_names(m)
    m_spheres, _ = common.world(0, 1, False, {"sole_spheres": True})
    assert "floor-l_foot_sole0" in _pair_names(m_spheres)
    assert "floor-l_foot" not in _pair_names(m_spheres)
    assert "floor-l_foot" in _pair_names(sim.make_world(0).m)  # what the C replays build


@pytest.mark.slow
def test_an_mjx_walk_follows_c_with_sole_spheres():
    """6 s of the walk engine at 0.3 m/s forward (type 0, default set, after 1 s standing),
    closed loop, MJX against MuJoCo C's box soles. Measured 2026-12-23 (2-core CPU): C
    0.789 m, MJX with box soles 0.721 m (8.6 % short), MJX with sole spheres 0.787 m."""
    import jax
    import jax.numpy as jnp

    from envs import walk
    from envs.rollout import init_state, step_cycle
    from envs.walk_cli import WalkSim
    from mujoco import mjx

    def walk_x(m, mjx_too):
        eng = walk.WalkEngine.from_model(m, 0)
        params = walk.load_walk_params(0)
        ws = WalkSim(0, engine=eng, model=m)
        ws.reset(params)
        if not mjx_too:
            for i in range(350):
                ws.step(params, (0.0, 0.0, 0.0) if i < 50 else (0.3, 0.0, 0.0))
            return float(ws.sim.d.qpos[0])
        mx = mjx.put_model(m)

        def policy(_p, o, s):
            st, i = s
            st, tgt = eng.step(params, st, jnp.where(i < 50, 0.0, 1.0) * jnp.array(
                [0.3, 0.0, 0.0], jnp.float32), o)
            return tgt, (st, i + 1)

        s0 = init_state(mx, mjx.put_data(m, ws.sim.d), (ws.state, jnp.int32(0)))
        run = jax.jit(lambda s: jax.lax.scan(
            lambda s, _: (step_cycle(mx, policy, None, s, None, 4), None), s, None,
            length=350)[0])
        return float(run(s0).data.qpos[0])

    c = walk_x(build_model(0, with_ball=False), False)
    box = walk_x(build_model(0, with_ball=False), True)
    spheres = walk_x(build_model(0, with_ball=False, sole_spheres=True), True)
    assert abs(spheres - c) < 0.02 * c, (c, box, spheres)
    assert abs(box - c) > abs(spheres - c)

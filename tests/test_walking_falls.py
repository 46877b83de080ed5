"""The getup tasks' falls out of walking: the stored walking states, their placement, the
task's sampler and config, and the MuJoCo C replay of such a fall.

The states file is ``envs/tasks/data/walking_states.npz`` (``python -m
envs.tasks.walking_falls`` writes it). The getup tasks' null policy on these starts is
checked with every other task in ``tests/test_task_null_policy.py``.
"""
import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from envs.nao.geometry import quat_to_mat
from envs.nao.layout import joint_ranges, layout
from envs.nao.model import build_model
from envs.tasks import starts, walking_falls
from oll import tasks


def _world(bt):
    m = build_model(bt, with_ball=False)
    L = layout(m)
    return m, L, int(L.root_qadr[0]), int(L.root_dadr[0])


@pytest.mark.parametrize("bt", walking_falls.BODY_TYPES)
def test_every_body_type_has_upright_mid_stride_states(bt):
    m, L, root, rdof = _world(bt)
    s = walking_falls.load(bt, m.nq, m.nv, L.qadr.size)
    assert len(s["qpos"]) >= 100
    q, v = s["qpos"].astype(np.float64), s["qvel"].astype(np.float64)
    assert np.allclose(q[:, root:root + 2], 0.0)  # heading relative
    up = np.array([np.asarray(quat_to_mat(jnp.asarray(x[root + 3:root + 7])))[2, 2] for x in q])
    assert up.min() > 0.9, up.min()  # upright: the walk had not fallen
    assert 0.2 < q[:, root + 2].min() and q[:, root + 2].max() < 0.45
    speed = np.linalg.norm(v[:, rdof:rdof + 2], axis=1)
    assert speed.max() > 0.05  # they are walking, not standing
    lo, hi = joint_ranges(m, L).reshape(-1, 2).T
    assert np.all(s["hold"] >= lo - 1e-3) and np.all(s["hold"] <= hi + 1e-3)
    assert len(np.unique(s["command"], axis=0)) >= 8  # many omnidirectional commands
    # physically valid: MuJoCo C finds no collider deep in the floor
    d = mujoco.MjData(m)
    worst = 0.0
    for x in q[::8]:
        d.qpos[:] = x
        mujoco.mj_forward(m, d)
        worst = min([worst] + [d.contact[i].dist for i in range(d.ncon)])
    assert worst > -0.01, worst


def test_placing_a_state_turns_its_motion_with_it():
    m, L, root, rdof = _world(0)
    s = walking_falls.load(0, m.nq, m.nv, L.qadr.size)
    q0, v0 = jnp.asarray(s["qpos"][5]), jnp.asarray(s["qvel"][5])
    yaw = 1.1
    q, v = starts.place_state(q0, v0, root, rdof, jnp.array([0.4, -0.2]), jnp.float32(yaw))
    q, v, q0, v0 = (np.asarray(a, np.float64) for a in (q, v, q0, v0))
    assert np.allclose(q[root:root + 3], [0.4, -0.2, q0[root + 2]], atol=1e-6)
    c, sn = math.cos(yaw), math.sin(yaw)
    vx, vy = v0[rdof:rdof + 2]
    assert np.allclose(v[rdof:rdof + 2], [c * vx - sn * vy, sn * vx + c * vy], atol=1e-6)
    assert np.allclose(v[rdof + 2:], v0[rdof + 2:])  # vertical, body-frame angular, joints
    R0 = np.asarray(quat_to_mat(jnp.asarray(q0[root + 3:root + 7])))
    R = np.asarray(quat_to_mat(jnp.asarray(q[root + 3:root + 7])))
    Rz = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])
    assert np.allclose(R, Rz @ R0, atol=1e-5)
    assert np.allclose(q[L.qadr[0]], q0[L.qadr[0]])


def test_heading_relative_undoes_any_heading():
    m, L, root, rdof = _world(0)
    s = walking_falls.load(0, m.nq, m.nv, L.qadr.size)
    q, v = starts.place_state(jnp.asarray(s["qpos"][2]), jnp.asarray(s["qvel"][2]), root, rdof,
                              jnp.array([1.0, 2.0]), jnp.float32(-2.5))
    qr, vr = walking_falls.heading_relative(np.asarray(q), np.asarray(v), root, rdof)
    assert np.allclose(qr, s["qpos"][2], atol=1e-5) and np.allclose(vr, s["qvel"][2], atol=1e-5)


def _getup(walk_share=1.0, push_share=0.0, **kw):
    from oll.curriculum import Curriculum
    import yaml

    with open("configs/curriculum/oll2014.yaml") as f:
        spec = yaml.safe_load(f)
    cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
    layer = cur.layers["GetUp_Front_Primitive"]
    opts = dict(layer.task_options, walk_share=walk_share, push_share=push_share, **kw)
    return cur, tasks.make(layer.task, cur, layer, **opts)


@pytest.mark.slow  # ~50 s cold on 2 cores; the default null-policy check draws one such start
def test_the_task_samples_pushed_walking_states():
    cur, task = _getup()
    n = 64
    keys = jax.random.split(jax.random.PRNGKey(4), n)
    kinds = np.asarray(jax.vmap(task.info["start_kind"])(keys))
    assert np.all(kinds == task.info["start_kinds"].index("out of walking"))
    q, v, hold = jax.jit(jax.vmap(task.info["sample_start"], in_axes=(None, 0)))(
        jnp.asarray(cur.registry.defaults, jnp.float32), keys)
    q, v, hold = (np.asarray(a) for a in (q, v, hold))
    m, L, root, rdof = _world(0)
    pool = walking_falls.load(0, m.nq, m.nv, L.qadr.size)
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(v))
    # the held targets are stored ones, the joint angles those of the same state
    idx = [int(np.argmin(np.abs(pool["hold"] - h).sum(1))) for h in hold]
    assert np.allclose(hold, pool["hold"][idx], atol=1e-6)
    assert np.allclose(q[:, L.qadr[0]], pool["qpos"][idx][:, L.qadr[0]], atol=1e-6)
    assert len(set(idx)) > 20  # diverse
    # pushed: the torso turns faster than the walk alone turned it, mostly about a
    # horizontal axis
    w_pool = np.linalg.norm(pool["qvel"][idx][:, rdof + 3:rdof + 6], axis=1)
    w = np.linalg.norm(v[:, rdof + 3:rdof + 6], axis=1)
    assert np.median(w - w_pool) > 0.5
    assert np.all(np.abs(q[:, root:root + 2]) <= 0.05 + 1e-6)  # xy_noise


def test_walk_share_is_checked_and_the_states_file_is_part_of_the_config():
    cfg = tasks.resolved_config("getup_front_primitive")
    assert cfg["walking_states"] == walking_falls.digest() and cfg["walk_share"] > 0
    assert tasks.resolved_config("getup_front_primitive", walk_share=0.0)[
        "walking_states"] == "unused"
    with pytest.raises(ValueError, match="push_share \\+ walk_share"):
        tasks.configure("getup_front_primitive", push_share=0.8, walk_share=0.3)
    with pytest.raises(ValueError, match="walk_push_speed"):
        tasks.configure("getup_back_primitive", walk_push_speed=(3.0, 1.0))
    with pytest.raises(ValueError, match="walking_states"):
        tasks.configure("getup_back_primitive", walking_states="0123456789ab")


def test_a_missing_or_broken_states_file_is_one_line_naming_it(tmp_path, monkeypatch):
    missing = str(tmp_path / "none.npz")
    with pytest.raises(FileNotFoundError, match="none.npz"):
        walking_falls.load(0, 29, 28, 22, path=missing)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="bad.npz: not a readable"):
        walking_falls.load(0, 29, 28, 22, path=str(bad))
    m, L, _, _ = _world(0)
    with pytest.raises(ValueError, match="type0/qpos should be"):
        walking_falls.load(0, m.nq + 1, m.nv, L.qadr.size)
    short = tmp_path / "short.npz"
    np.savez(short, **{"type0/qpos": np.zeros((3, m.nq)), "type0/qvel": np.zeros((2, m.nv)),
                       "type0/hold": np.zeros((3, L.qadr.size))})
    with pytest.raises(ValueError, match="differ in length"):
        walking_falls.load(0, m.nq, m.nv, L.qadr.size, path=str(short))
    nan = tmp_path / "nan.npz"
    np.savez(nan, **{"type0/qpos": np.full((3, m.nq), np.nan),
                     "type0/qvel": np.zeros((3, m.nv)), "type0/hold": np.zeros((3, L.qadr.size))})
    with pytest.raises(ValueError, match="non-finite"):
        walking_falls.load(0, m.nq, m.nv, L.qadr.size, path=str(nan))
    monkeypatch.setattr(walking_falls, "PATH", missing)
    with pytest.raises(FileNotFoundError, match="none.npz"):
        tasks.configure("getup_front_primitive")


def test_c_replay_of_a_fall_out_of_walking():
    """``evaluate.py getup_front --start walking``: the robot falls out of a stride, the
    fall is detected, and the hand-written getup is scored over the task's window."""
    from envs.skills import sim as S
    from envs.skills.compiler import load_skill

    world = S.make_world(0, with_ball=False)
    met, tr = S.run_getup(world, load_skill("getup_front"), face_down=True, start="walking",
                          walking_state=3, hold=0.0)
    assert met["start"] == "out of walking" and met["push_speed"] == 2.5
    assert 0.0 < met["fall_time"] < 1.0, met  # detected
    assert 0.0 <= met["time_not_standing"] <= 4.0
    with pytest.raises(ValueError, match="no ball"):
        S.walking_fall_start(S.make_world(0, with_ball=True), True)
    with pytest.raises(ValueError, match="out of range"):
        S.walking_fall_start(world, True, index=10_000)
    with pytest.raises(ValueError, match="unknown getup start"):
        S.run_getup(world, load_skill("getup_front"), face_down=True, start="sitting")

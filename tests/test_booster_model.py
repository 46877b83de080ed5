"""The Booster T1 / K1 models (envs.booster) against the server's own files and model.

The server-model comparisons need the wheel's files in the cache (envs.booster.assets): they
are extracted on the fly from $RCSSSMJ_WHEEL or /tmp/rcsssmj/rcsssmj-0.2.1-*.whl when the
cache is empty, else downloaded from PyPI (the wheel only, never installed; about 2 s), and
skipped (naming the command) only when that download fails (no network).
"""
import glob
import os

import mujoco
import numpy as np
import pytest

from envs.booster import assets
from envs.booster import constants as C
from envs.booster.model import build_model, model_facts
from envs.booster.servo import MotorCommand, pd_torque
from envs.booster.sim import CSim, compare_with_server, server_world

ROBOTS = ("T1", "K1")
# the stand: torso-origin height band (m) over 2 s (measured: T1 0.654-0.664, K1 0.542-0.543)
STAND_BAND = {"T1": (0.64, 0.67), "K1": (0.53, 0.55)}


def _server_xml_model(robot):
    """The committed server robot.xml with its visual meshes and mesh colliders dropped:
    enough to read names, ranges and limits without mesh files."""
    spec = mujoco.MjSpec.from_file(str(assets.robot_xml(robot)))
    for g in list(spec.geoms):
        if g.type == mujoco.mjtGeom.mjGEOM_MESH:
            spec.delete(g)
    for ms in list(spec.meshes):
        spec.delete(ms)
    return spec.compile()


@pytest.fixture(scope="module")
def server_cache():
    try:
        assets.cached_robot_dir("K1")
        assets.cached_world_xml()
        return assets.cache_dir()
    except assets.MissingAsset as e:
        wheels = [os.environ.get("RCSSSMJ_WHEEL", "")] + glob.glob("/tmp/rcsssmj/rcsssmj-0.2.1-*.whl")
        wheels = [w for w in wheels if w and os.path.isfile(w)]
        if wheels:
            return assets.extract(wheels[0])
        try:
            return assets.download()
        except Exception as err:  # no network: name what is missing and how to get it
            pytest.skip(f"{e} (download failed: {str(err).splitlines()[0]})")


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("mjx", [False, True])
def test_builds_with_the_reference_numbers(robot, mjx):
    m = build_model(robot, with_ball=True, mjx=mjx)
    f = model_facts(m, robot)
    ref = C.REFERENCE[robot]
    assert f["hinges"] == ref["hinges"]
    assert abs(f["mass"] - ref["mass"]) < 0.01 * ref["mass"]
    assert abs(f["height"] - ref["height"]) < 0.03 * ref["height"]  # "about" 1.18 / 0.95 m
    assert m.opt.timestep == 0.005 and m.nkey == 1 and m.key("stand")


@pytest.mark.parametrize("robot", ROBOTS)
def test_names_ranges_and_limits_are_the_servers(robot):
    srv = _server_xml_model(robot)
    taus = [srv.actuator(i).name for i in range(srv.nu) if srv.actuator(i).name.endswith("_tau")]
    assert tuple(a[:-4] for a in taus) == C.actuators(robot)
    tau_joints = [srv.joint(srv.actuator(t).trnid[0]).name for t in taus]
    assert tuple(tau_joints) == C.joints(robot)
    jid = [srv.joint(j).id for j in C.joints(robot)]
    np.testing.assert_allclose(srv.jnt_range[jid], C.joint_ranges(robot))
    np.testing.assert_allclose(srv.jnt_actfrcrange[jid, 1], C.force_limits(robot))
    m = build_model(robot)
    assert tuple(m.actuator(i).name for i in range(m.nu)) == C.actuators(robot)
    np.testing.assert_allclose(m.actuator_ctrlrange[:, 1], C.force_limits(robot))
    assert tuple(m.joint(m.actuator_trnid[i, 0]).name for i in range(m.nu)) == C.joints(robot)
    lo, hi = C.joint_ranges(robot).T
    assert np.all((lo <= C.stand_pose(robot)) & (C.stand_pose(robot) <= hi))


def test_pd_torque_is_the_servers_law_in_numpy_and_jax():
    import jax.numpy as jnp

    cmd = MotorCommand(q=np.array([0.5, 0.0, -1.0]), kp=np.array([10.0, 100.0, 50.0]),
                       kd=np.array([1.0, 2.0, 0.5]), dq=np.array([0.0, 1.0, 0.0]), tau=0.5)
    q, dq, lim = np.array([0.4, 0.0, 0.0]), np.array([0.2, 0.0, 0.0]), np.array([7.0, 30.0, 20.0])
    want = np.clip(cmd.kp * (cmd.q - q) + cmd.kd * (cmd.dq - dq) + 0.5, -lim, lim)
    np.testing.assert_allclose(want, [1.3, 2.5, -20.0])  # 1 + -0.2 + 0.5; 2 + 0.5; clamped
    np.testing.assert_allclose(pd_torque(cmd, q, dq, lim), want)
    np.testing.assert_allclose(np.asarray(pd_torque(cmd, jnp.asarray(q), jnp.asarray(dq), lim)),
                               want, rtol=1e-6)


@pytest.mark.parametrize("robot", ROBOTS)
def test_mjx_variant_puts_with_primitive_pairs_only(robot):
    from mujoco import mjx
    from mujoco.mjx._src.collision_driver import has_collision_fn
    from mujoco.mjx._src.types import GeomType

    m = build_model(robot, with_ball=True, mjx=True)
    mjx.put_model(m)
    assert not np.any(m.geom_contype | m.geom_conaffinity)  # explicit pairs only
    assert m.nmesh == 0
    n_coll = int(np.sum(m.geom_group == 3))
    # every collider - floor and - ball, ball - floor; the two foot boxes touch the floor
    # through 4 sole spheres each instead (mjx_soles="corners")
    assert m.npair == 2 * n_coll + 1 + 2 * (4 - 1)
    for i in range(m.npair):
        t = sorted((m.geom_type[m.pair_geom1[i]], m.geom_type[m.pair_geom2[i]]))
        assert has_collision_fn(GeomType(t[0]), GeomType(t[1])), m.pair(i).name
    assert build_model(robot, mjx=True, floor_contacts="feet").npair == 8
    box = build_model(robot, with_ball=True, mjx=True, mjx_soles="box")
    assert box.npair == 2 * n_coll + 1
    assert build_model(robot, mjx=True, floor_contacts="feet", mjx_soles="box").npair == 2


def _self_contacts(m, robot, n_poses=300, seed=0):
    """{(geom, geom)} of the robot-robot contacts MuJoCo C finds over random joint poses
    (uniform in the joint ranges, the torso high above the floor), and the count of
    robot-floor contacts."""
    from envs.booster.model import FLOOR, robot_colliders

    rng = np.random.default_rng(seed)
    d = mujoco.MjData(m)
    qadr = m.jnt_qposadr[[m.joint(j).id for j in C.joints(robot)]]
    lo, hi = m.jnt_range[[m.joint(j).id for j in C.joints(robot)]].T
    own = set(robot_colliders(m))
    floor = m.geom(FLOOR).id
    pairs, on_floor = set(), 0
    for k in range(n_poses):
        d.qpos[:] = m.qpos0
        d.qpos[qadr] = rng.uniform(lo, hi)
        d.qpos[2] = 0.3 if k % 2 else 2.0  # every other pose low enough to touch the floor
        mujoco.mj_forward(m, d)
        for c in d.contact[:d.ncon]:
            g = (int(c.geom1), int(c.geom2))
            if floor in g:
                on_floor += 1
            elif set(g) <= own:
                pairs.add(tuple(sorted(m.geom(i).name for i in g)))
    return pairs, on_floor


@pytest.mark.parametrize("robot", ROBOTS)
def test_self_collision_pairs_are_mujoco_cs_and_mjx_gets_them(robot):
    """``self_collision_pairs`` lists every robot-robot pair MuJoCo C collides (random poses:
    none outside the list) and leaves out what C filters (a body and its parent, the
    server's excludes); the MJX variant with ``self_collision=True`` adds exactly those
    pairs, each with an MJX collision function (the K1's cylinder-box pairs have none: a
    ValueError); the C model with ``self_collision=False`` keeps the floor and loses every
    robot-robot contact."""
    from mujoco import mjx
    from mujoco.mjx._src.collision_driver import has_collision_fn
    from mujoco.mjx._src.types import GeomType

    from envs.booster.model import robot_colliders, self_collision_pairs

    m = build_model(robot)
    names = [m.geom(g).name for g in robot_colliders(m)]
    listed = {tuple(sorted(p)) for p in self_collision_pairs(m, names)}
    seen, _ = _self_contacts(m, robot)
    assert len(seen) >= 10 and seen <= listed, sorted(seen - listed)
    body = {n: int(m.geom(n).bodyid[0]) for n in names}
    bodies = {tuple(sorted(m.body(body[n]).name for n in p)) for p in listed}
    for i in range(m.nexclude):
        sig = int(m.exclude_signature[i])
        assert tuple(sorted((m.body(sig >> 16).name, m.body(sig & 0xFFFF).name))) not in bodies
    for g in robot_colliders(m):  # no collider meets one on its parent body
        parent = m.body_parentid[m.geom_bodyid[g]]
        assert not any(body[n] == parent for p in listed if m.geom(g).name in p for n in p)

    seen, on_floor = _self_contacts(build_model(robot, self_collision=False), robot)
    assert seen == set() and on_floor > 0
    if robot == "K1":  # cylinders against boxes: no MJX collision function
        with pytest.raises(ValueError, match="K1: self_collision=True in MJX: MJX cannot"):
            build_model(robot, mjx=True, self_collision=True)
        return
    plain = build_model(robot, mjx=True)
    mm = build_model(robot, mjx=True, self_collision=True)
    mx = mjx.put_model(mm)
    assert mm.npair == plain.npair + len(listed)
    for i in range(plain.npair, mm.npair):
        t = sorted((mm.geom_type[mm.pair_geom1[i]], mm.geom_type[mm.pair_geom2[i]]))
        assert has_collision_fn(GeomType(t[0]), GeomType(t[1])), mm.pair(i).name
    slots = mjx.make_data(mx)._impl.contact.dist.shape[0]
    capped = build_model(robot, mjx=True, self_collision=True, mjx_max_contacts=slots // 3)
    assert mjx.make_data(mjx.put_model(capped))._impl.contact.dist.shape[0] == slots // 3


@pytest.mark.parametrize("robot", ROBOTS)
def test_mjx_sole_spheres_sit_inside_the_foot_box_on_its_sole(robot):
    """Four massless spheres per foot, inside the box, their lowest points on its sole: the
    robot's mass, colliders and stand height are the box model's."""
    from envs.booster.model import FEET, SOLE_GROUP, SOLE_SPHERE

    m = build_model(robot, mjx=True)
    box = build_model(robot, mjx=True, mjx_soles="box")
    assert m.body_mass.sum() == pytest.approx(box.body_mass.sum(), abs=1e-9)
    np.testing.assert_allclose(m.key("stand").qpos, box.key("stand").qpos, atol=1e-12)
    d = mujoco.MjData(m)
    d.qpos[:] = m.key("stand").qpos
    mujoco.mj_kinematics(m, d)
    for foot in FEET[robot]:
        b = m.body(foot).id
        spheres = [g for g in range(m.ngeom) if m.geom_bodyid[g] == b
                   and m.geom_group[g] == SOLE_GROUP]
        boxes = [g for g in range(m.ngeom) if m.geom_bodyid[g] == b and m.geom_group[g] == 3]
        assert len(spheres) == 4 and len(boxes) == 1
        g0 = boxes[0]
        half = m.geom_size[g0]
        for g in spheres:
            assert m.geom_size[g, 0] == SOLE_SPHERE and m.geom_condim[g] == m.geom_condim[g0]
            local = m.geom_pos[g] - m.geom_pos[g0]  # identity box quats on both robots
            assert np.all(np.abs(local[:2]) <= half[:2] - SOLE_SPHERE + 1e-9)
            assert local[2] - SOLE_SPHERE == pytest.approx(-half[2], abs=1e-9)
        # the soles stand on the floor: lowest sphere point at the stand's lowest corner
        assert min(d.geom_xpos[g][2] for g in spheres) - SOLE_SPHERE == pytest.approx(0.0,
                                                                                      abs=1e-3)


@pytest.mark.parametrize("robot", ROBOTS)
def test_stands_like_the_servers_own_model(robot, server_cache):
    """Same start (stand pose, soles on the floor, ball 1 m ahead), same PD command for 2 s
    (100 cycles), MuJoCo C: the server's world.xml + robot.xml (meshes, three actuators per
    joint with the gains written as the server writes them) against ours.

    Tolerances: our C model is the same physics with the same contacts (hull meshes collide
    exactly like the meshes), so only summation order differs: 1e-6 (measured ~1e-15).
    Our MJX variant changes colliders that do not touch while standing, and solves with
    4 / 8 instead of 100 / 50 iterations: 0.01 rad and 5 mm (measured 5e-4 rad, < 0.1 mm).
    """
    r = compare_with_server(robot, 2.0)
    assert r["c"]["max_dq"] < 1e-6 and r["c"]["max_dpos"] < 1e-6
    assert r["mjx_variant"]["max_dq"] < 0.01 and r["mjx_variant"]["max_dpos"] < 0.005
    lo, hi = STAND_BAND[robot]
    assert lo < r["server"]["torso_z_min"] and r["server"]["torso_z_max"] < hi
    assert r["server"]["pose_err_end"] < 0.05  # holds the pose (measured 0.025 / 0.024 rad)


def test_falls_like_the_servers_own_model(server_cache):
    """The K1 tipped forward by 1.2 rad from 0.45 m, soft stand gains (x 0.2), 1.5 s: it lands
    on its head and hands (mesh colliders in the server's model, their hulls in ours) and
    touches the ball. Our C model follows the server's to 1e-6 (measured 5.1e-8 rad and
    2.4e-9 m: the hulls collide like the meshes); the MJX variant's boxes and missing
    self-collisions do not (measured 0.20 rad, 26 mm: not asserted)."""
    r = compare_with_server("K1", 1.5, tilt=1.2, z=0.45, gain_scale=0.2)
    assert r["server"]["torso_z_min"] < 0.15  # it did fall
    assert r["c"]["max_dq"] < 1e-6 and r["c"]["max_dpos"] < 1e-6


def test_hulls_span_their_meshes(server_cache):
    meshes = assets.cached_robot_dir("K1") / "meshes"
    for name, hull in assets.hulls("K1").items():
        v = assets.read_stl(meshes / name)
        np.testing.assert_allclose(hull.min(0), v.min(0), atol=1e-6)
        np.testing.assert_allclose(hull.max(0), v.max(0), atol=1e-6)


def test_bad_input_gives_one_line_errors(tmp_path, monkeypatch, capsys):
    with pytest.raises(ValueError, match=r"^unknown robot 'T2': expected one of T1, K1$"):
        build_model("T2")
    with pytest.raises(ValueError, match="floor_contacts"):
        build_model("T1", mjx=True, floor_contacts="hands")
    with pytest.raises(ValueError, match="^mjx_soles must be 'corners' or 'box', not 'toes'$"):
        build_model("T1", mjx=True, mjx_soles="toes")
    monkeypatch.setenv("OLL_CACHE", str(tmp_path))
    with pytest.raises(assets.MissingAsset) as e:
        server_world("K1")
    msg = str(e.value)
    assert "\n" not in msg and str(tmp_path) in msg and "python -m envs.booster.assets" in msg
    assert assets.main(["--wheel", str(tmp_path / "none.whl")]) == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("error: missing") and "pip download" in err
    with pytest.raises(ValueError, match="^model has not the joints and actuators of the K1"):
        CSim(build_model("T1"), "K1")
    monkeypatch.setattr(assets, "DATA", tmp_path)
    with pytest.raises(assets.MissingAsset, match="robot.xml: fetch it with"):
        build_model("T1")


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS)
def test_mjx_stands_for_two_seconds(robot):
    """The MJX variant (ball, every collider against the floor) under mjx, 100 cycles of
    4 steps: the torso stays in the stand band and matches MuJoCo C on the same model
    (measured T1: 5e-4 rad, 2e-5 m; float32 against float64)."""
    import jax
    from mujoco import mjx

    from envs.booster.servo import cycle_mjx, joints, stand_command

    m = build_model(robot, with_ball=True, mjx=True)
    mx, J, cmd = mjx.put_model(m), joints(m, robot), stand_command(robot)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("stand").id)
    mujoco.mj_forward(m, d)
    torso = m.body("torso").id

    @jax.jit
    def run(dx):
        def body(dx, _):
            dx = cycle_mjx(mx, dx, cmd, J)
            return dx, (dx.xpos[torso], dx.qpos[J.qadr])
        return jax.lax.scan(body, dx, None, length=100)[1]

    pos, q = (np.asarray(a) for a in run(mjx.put_data(m, d)))
    lo, hi = STAND_BAND[robot]
    assert lo < pos[:, 2].min() and pos[:, 2].max() < hi
    c = CSim(m, robot).run(2.0)
    np.testing.assert_allclose(q, c["q"], atol=0.01)
    np.testing.assert_allclose(pos, c["torso_pos"], atol=0.005)


@pytest.mark.slow
@pytest.mark.parametrize("soles", ["corners", "box"])
def test_mjx_follows_mujoco_c_through_a_walk(soles):
    """The T1's C walk (0.3 m/s, our MuJoCo C model) replayed open loop in MJX: its own
    per-cycle joint targets from the same start for 6 s. With the sole spheres MJX walks
    with C (measured: torso x 0.655 m against 0.650 m, torso z at most 21 mm apart, lowest
0.568 m against 0.569 m); with MJX's own
    box-plane contact (1 mm manifold skin) it falls or its state goes non-finite (measured:
    non-finite under these targets; with the targets of the MJX variant's own C walk it fell
    backward, torso z 0.359 m at 1 s), the reason for ``mjx_soles``."""
    import jax
    import jax.numpy as jnp
    from mujoco import mjx

    from envs.booster import walk as W
    from envs.booster.servo import MotorCommand, cycle_mjx, joints
    from envs.walk import load_walk_params

    params = load_walk_params("T1")
    c_model = build_model("T1")
    r = W.walk_in_c("T1", params, np.tile([0.3, 0.0, 0.0], (300, 1)), settle=0, m=c_model)
    sim = CSim(c_model, "T1")
    q0 = W.engine_stand_qpos(sim, W.WalkEngine.from_model(c_model, robot="T1"), params)
    m = build_model("T1", mjx=True, mjx_soles=soles)
    mx, J, torso = mjx.put_model(m), joints(m, "T1"), m.body("torso").id
    kp, kd = (jnp.asarray(g, jnp.float32) for g in W.walk_gains("T1"))
    d0 = mjx.forward(mx, mjx.make_data(mx).replace(qpos=jnp.asarray(q0, jnp.float32)))

    def body(d, target):
        d = cycle_mjx(mx, d, MotorCommand(q=target, kp=kp, kd=kd), J)
        return d, d.xpos[torso]

    pos = np.asarray(jax.jit(lambda d, T: jax.lax.scan(body, d, T)[1])(
        d0, jnp.asarray(r["targets"], jnp.float32)))
    print(f"\n{soles}: MJX torso x {pos[-1, 0]:.3f} z min {pos[:, 2].min():.3f}; "
          f"C x {r['pos'][-1, 0]:.3f} z min {r['pos'][:, 2].min():.3f}")
    if soles == "corners":
        assert abs(pos[-1, 0] - r["pos"][-1, 0]) < 0.03
        assert np.abs(pos[:, 2] - r["pos"][:, 2]).max() < 0.03
        assert pos[:, 2].min() > 0.55
    else:
        assert r["pos"][:, 2].min() > 0.55  # C walked ...
        assert not np.all(np.isfinite(pos)) or np.nanmin(pos[:, 2]) < 0.3  # ... MJX did not

"""The walk engine (envs.walk) on the Booster T1 / K1 in MuJoCo C.

    eng = WalkEngine.for_robot("T1")           # legs, COM and ranges from build_model("T1")
    out = walk_in_c("T1", load_walk_params("T1"), commands)    # commands (n, 3)

``robot_spec`` is the robot description the engine needs beyond the model (joint names in
the server's actuator order, the leg chains, arms, stand pose). ``sensors`` reads what the
server reports from the MuJoCo state: the hinge angles (``HJ``), the torso gyro (``GYR``,
the server sends deg/s; the engine takes rad/s) and accelerometer (``ACC``, m/s^2, gravity
included), from the model's own ``torso_gyro`` / ``torso_acc`` sensors at the torso site.
``walk_in_c`` closes the loop per 20 ms cycle: sensors -> engine -> MotorCommand (the
server's PD law, envs.booster.servo) -> four 5 ms MuJoCo C steps (envs.booster.sim.CSim).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from envs.booster import constants as C
from envs.booster.legs import legs_fk
from envs.walk import RobotSpec, WalkEngine, WalkSensors

# Walking gains (N m/rad, N m s/rad) by joint group: the stand gains (constants) with the
# leg joints stiffer, so that the support knee and hip sag less under the body weight (one
# leg carries ~30 kg at a ~0.1 m lever: 30 N m is 0.15 rad at the stand's kp 200). Still
# explicit-stable: kd dt / I < 1 for every leg joint (I >= 0.013 kg m^2 with armature).
_WALK_GAINS = {
    "T1": {"le1": (300.0, 4.0), "le2": (300.0, 4.0), "le3": (150.0, 2.0),
           "le4": (400.0, 5.0), "le5": (300.0, 3.0), "le6": (150.0, 2.0)},
    "K1": {"le1": (200.0, 3.0), "le2": (200.0, 3.0), "le3": (100.0, 1.5),
           "le4": (300.0, 4.0), "le5": (200.0, 2.5), "le6": (120.0, 1.5)},
}


def robot_spec(robot: str):
    """The engine's description of a Booster (envs.walk.RobotSpec)."""
    acts = C.actuators(robot)
    pose = dict(zip(acts, C.stand_pose(robot)))
    return RobotSpec(
        name=robot, joints=acts, mjcf=C.joints(robot), legs=(C.LEFT_LEG, C.RIGHT_LEG),
        left_arm=C.LEFT_ARM, right_arm=C.RIGHT_ARM,
        arm_pose=tuple(float(np.rad2deg(pose[a])) for a in C.LEFT_ARM),
        # shoulder roll and elbow yaw mirror (their ranges do), the pitches do not
        arm_mirror=(1.0, -1.0, 1.0, -1.0),
        stand={a: float(pose[a]) for a in C.LEFT_LEG + C.RIGHT_LEG}, params=robot)


def walk_gains(robot: str) -> tuple[np.ndarray, np.ndarray]:
    """(kp, kd) per actuator for walking: the stand gains, stiffer legs (see _WALK_GAINS)."""
    kp, kd = C.stand_gains(robot)
    kp, kd = kp.copy(), kd.copy()
    for i, a in enumerate(C.actuators(robot)):
        if a[1:3] == "le":
            kp[i], kd[i] = _WALK_GAINS[robot][a[1:]]
    return kp, kd


def sensors(sim):
    """WalkSensors of a CSim's state, as the server reports them (rad, rad/s, m/s^2)."""
    d = sim.d
    return WalkSensors(q=jnp.asarray(sim.q, jnp.float32),
                       gyro=jnp.asarray(d.sensor(sim.prefix + "torso_gyro").data, jnp.float32),
                       accel=jnp.asarray(d.sensor(sim.prefix + "torso_acc").data, jnp.float32))


def engine_stand_qpos(sim, eng, params) -> np.ndarray:
    """qpos with the engine's standing targets and the soles on the floor (torso level)."""
    s0 = eng.init()
    sen = WalkSensors(q=jnp.zeros(eng.n_joints), gyro=jnp.zeros(3),
                      accel=jnp.array([0.0, 0.0, 9.81]))
    step = jitted_step(eng)  # the walk's own compiled step (eager, one step took ~4 s)
    _, tgt = step(params, s0, jnp.zeros(3, jnp.float32), sen)
    # the COM feedback saw q = 0: iterate once from the targets themselves
    _, tgt = step(params, s0, jnp.zeros(3, jnp.float32), sen.replace(q=tgt))
    q = sim.d.qpos.copy()
    q[sim.J.qadr] = np.asarray(tgt, np.float64)
    feet, _ = legs_fk(eng.geom, jnp.asarray(np.asarray(tgt)[eng.leg_idx]))
    root = sim.m.jnt_qposadr[sim.m.body(sim.torso).jntadr[0]]
    q[root:root + 7] = (0.0, 0.0, -float(jnp.min(feet[:, 2])) + 1e-4, 1.0, 0.0, 0.0, 0.0)
    return q


def jitted_step(eng: WalkEngine):
    """``jax.jit(eng.step)``, compiled once per engine (kept on the engine)."""
    if getattr(eng, "_jit_step", None) is None:
        eng._jit_step = jax.jit(eng.step)
    return eng._jit_step


def walk_in_c(robot: str, params, commands, settle: int = 25, gains=None, eng=None,
              m=None) -> dict:
    """Walk our MuJoCo C model of ``robot`` under ``commands`` ((n, 3): vx, vy m/s, vtheta
    rad/s per cycle) after ``settle`` cycles of standing. Returns per cycle (settle
    excluded) the time, torso position (m), torso yaw (rad, unwrapped), tilt (the world x, y
    of the torso's z axis: forward and leftward lean) and joint targets."""
    from envs.booster.model import build_model
    from envs.booster.servo import MotorCommand
    from envs.booster.sim import CSim

    m = build_model(robot) if m is None else m
    sim = CSim(m, robot)
    eng = WalkEngine.from_model(m, robot=robot) if eng is None else eng
    kp, kd = walk_gains(robot) if gains is None else gains
    sim.reset(engine_stand_qpos(sim, eng, params))
    step = jitted_step(eng)
    state = eng.init()
    cmds = np.concatenate([np.zeros((settle, 3)), np.asarray(commands, np.float64)])
    pos, yaw, tilt, tgts = [], [], [], []
    for c in cmds:
        state, tgt = step(params, state, jnp.asarray(c, jnp.float32), sensors(sim))
        tgt = np.asarray(tgt, np.float64)
        sim.step(MotorCommand(q=tgt, kp=kp, kd=kd))
        R = sim.d.xmat[sim.torso].reshape(3, 3)
        pos.append(sim.torso_pos)
        yaw.append(np.arctan2(R[1, 0], R[0, 0]))
        tilt.append(R[:2, 2].copy())
        tgts.append(tgt)
    n = settle
    return {"t": np.arange(1, len(cmds) - n + 1) * 0.02, "pos": np.array(pos[n:]),
            "yaw": np.unwrap(np.array(yaw))[n:], "targets": np.array(tgts[n:]),
            "tilt": np.array(tilt[n:]),
            "start_pos": np.array(pos[n - 1]) if n else sim.torso_pos,
            "start_yaw": float(np.unwrap(np.array(yaw))[n - 1]) if n else 0.0}


def summary(out: dict, z_min: float) -> dict:
    """Distance (m, world x / y from the start), yaw change (rad), lowest torso height (m),
    whether it stayed above ``z_min`` and the mean speeds over the last half."""
    p, y, t = out["pos"], out["yaw"], out["t"]
    h = len(t) // 2
    dt = t[-1] - t[h]
    return {"dx": float(p[-1, 0] - out["start_pos"][0]),
            "dy": float(p[-1, 1] - out["start_pos"][1]),
            "dyaw": float(y[-1] - out["start_yaw"]), "z_min": float(p[:, 2].min()),
            "upright": bool(p[:, 2].min() > z_min),
            "vx": float((p[-1, 0] - p[h, 0]) / dt), "vy": float((p[-1, 1] - p[h, 1]) / dt),
            "vyaw": float((y[-1] - y[h]) / dt)}


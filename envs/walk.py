"""The omnidirectional walk engine of the OLL article's Appendix B, as a pure JAX step.

    engine = WalkEngine.for_body_type(0)            # geometry + COM model of envs.nao
    params = load_walk_params(0, "default")         # WalkParams, one registry block
    engine = WalkEngine.for_robot("T1")             # or a Booster (envs.booster.walk)
    params = load_walk_params("T1")                 # envs/walk_params/t1.txt
    state = engine.init()
    state, targets = engine.step(params, state, command, sensors)   # one 20 ms cycle

``command`` is (vx [m/s], vy [m/s], vtheta [rad/s]) in the torso frame; ``sensors`` is any
object with ``q`` (joint angles, rad, model order), ``gyro`` (rad/s, torso frame) and
``accel`` (m/s^2, torso frame), e.g. ``envs.nao.obs.Obs``; ``targets`` are joint-angle
targets (rad) in model order for the agent-side servo. ``step`` is pure and vmappable over
params, state, command and sensors; nothing branches in Python on data.

The engine (parameters in the release's units: mm, rad, s; names as the release's
``utwalk_*`` keys without prefix):

Timing. A phase phi runs from phi_start to phi_end, advancing by dt / phase_length; at its
end the swing and stance legs swap. Each side is a linear inverted pendulum with
k = sqrt(9806.65 / walk_height) and the lateral torso sway over the stance foot is
    sway(phi) = shift_amount (1.5 - 0.5 cosh(0.5 k phi)),
largest at mid stance and zero where cosh = 3. So that position and velocity match when
the pendulums swap, the next phase starts where the new pendulum mirrors the old one:
    alpha = 6 - cosh(0.5 k phi_end);  phi_start = -acosh(alpha) / (0.5 k) if alpha >= 1
    else -0.5;  phi_end <- 0.5 (phi_end - phi_start),
which converges to a symmetric phase whose ends are the zero crossings of the sway.
t = (phi - phi_start) / (phi_end - phi_start) is the fraction through the phase.

Steps. The requested velocity becomes a desired step per phase (v * phase_length), scaled
into the ellipse of max_step_size_x/_y (direction kept) and clipped to
max_step_size_angle; the current step moves toward it by the P gains pid_step_size_*
and is clipped to the max steps. If the COM error e (below) exceeds max_normal_com_error
the step is scaled by 1 - 2 f / (1 + f), f = clip((e - normal) / (acceptable - normal),
0, 1), so the robot walks in place when f = 1.

Feet (relative to the centre of mass, x forward, y left). Every phase ends with the feet at
    swing x = +step_x / 2, stance x = -step_x / 2,
    lateral distance (y_sep + w step_y) / 2 each, yaw +-w step_theta / 2,
w = +1 when the left leg swings, -1 otherwise: the leading leg of a side step or turn opens,
the trailing leg closes. Between the positions at the phase start and those ends
    stance: x linear in t (the torso moves steadily over it); y, yaw on the raised-cosine
            ramp r(t) = 0.5 (1 - cos(pi u)), u = clip((t - fraction_still) / fraction_moving),
    swing:  x = x0 - step_x t + s(u) (x_end + step_x - x0), s the logistic curve of slope 10
            (normalised to 0..1), so the foot moves with the ground before and after its
            swing window and lands where the next stance starts; y, yaw on r(t),
    lift:   z_swing = -walk_height + step_height * 0.5 (1 - cos(2 pi (t - fraction_on_ground)
            / fraction_in_air)) on [f_g, f_g + f_a], truncated at the phase ends,
    sway:   both feet move by -/+ sway(phi) so the torso rides over the stance foot,
    offset: both feet x += fwd_offset - step_x * fwd_offset_factor,
    swing pitch ramps to swing_ankle_offset on r(t) (toes up on landing) and the stance foot
    flattens back on r(t).
Turning is the foot yaw: the IK puts it mostly into the hip yaw-pitch joints, the
"groin" of Appendix B (raised-cosine ramp of step_theta over the swing window).

Feedback. The feet are computed relative to the COM, which sits at c (torso frame,
from the sensed joint angles through the model's forward kinematics): feet (hip frame)
+= c_stand + pid_com * (c - c_stand). The commanded COM (from last cycle's targets, i.e.
20 ms delay) minus the sensed COM, minus (default_com_pos_x, 0, 0), averaged over 20
cycles, is the COM error; its largest component drives the step shrinking above and the arm
offsets (pid_arm_x/_y degrees per mm). An IMU estimate of torso pitch and roll (gyro
integrated, pulled toward the accelerometer's gravity direction) rotates the foot targets
about the hip centre by -pid_tilt * pitch and -pid_roll * roll (1 = legs held vertical in
the world, 0 = legs held in the torso frame).

Standing. A zero request keeps stepping in place; after 0.5 s, once the steps have decayed,
the engine stands at the next phase end (feet side by side, no sway) and blends to the
standing pose over 0.2 s. Any non-zero request starts walking again.

Type 4 adds six toe terms: toe angle = toe_const_offset + toe_amplitude sin(2 pi (g +
toe_phase_offset)), and the same form (ankle_*) added to the ankle pitch, with g the leg's
gait phase in [0, 1) over one stride (swing then stance), all in rad.
"""
from __future__ import annotations

import dataclasses
import os
from typing import Mapping

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from envs import ik
from envs.nao import constants as C

G_MM = 9806.65  # gravity in mm/s^2 (the pendulum constant of Appendix B)
DT = 0.02  # agent cycle, s

# The 27 optimised parameters of Table B.6, in the release's order and spelling.
WALK_PARAM_NAMES = (
    "max_step_size_angle", "max_step_size_x", "max_step_size_y", "shift_amount",
    "walk_height", "step_height", "fraction_still", "fraction_on_ground", "fraction_moving",
    "fraction_in_air", "phase_length", "default_com_pos_x", "pid_step_size_x",
    "pid_step_size_y", "pid_step_size_rot", "max_normal_com_error", "max_acceptable_com_error",
    "fwd_offset", "fwd_offset_factor", "swing_ankle_offset", "pid_tilt", "pid_roll",
    "pid_com_x", "pid_com_y", "pid_com_z", "pid_arm_x", "pid_arm_y",
)
# The six extra terms of body type 4 (toes), all 0 by default.
TOE_PARAM_NAMES = (
    "toe_const_offset", "toe_amplitude", "toe_phase_offset",
    "ankle_const_offset", "ankle_amplitude", "ankle_phase_offset",
)
ALL_PARAM_NAMES = WALK_PARAM_NAMES + TOE_PARAM_NAMES

# Walk parameter sets: our set names -> the release's key prefixes.
SET_PREFIXES = {"default": "utwalk_", "sprint": "sprint_", "positioning": "pos_",
                "approach": "app_"}
PARAM_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "walk_params")


def param_names(body_type: int | str) -> tuple:
    """The walk block's parameter names for a Nao body type (type 4 adds the toe terms) or a
    robot name ("T1", "K1": no toes)."""
    return ALL_PARAM_NAMES if body_type == 4 else WALK_PARAM_NAMES


@struct.dataclass
class WalkParams:
    """One walk parameter set (Table B.6 + toe terms), a pytree of scalars (or batched)."""

    max_step_size_angle: jax.Array = 0.0
    max_step_size_x: jax.Array = 0.0
    max_step_size_y: jax.Array = 0.0
    shift_amount: jax.Array = 0.0
    walk_height: jax.Array = 0.0
    step_height: jax.Array = 0.0
    fraction_still: jax.Array = 0.0
    fraction_on_ground: jax.Array = 0.0
    fraction_moving: jax.Array = 0.0
    fraction_in_air: jax.Array = 0.0
    phase_length: jax.Array = 0.0
    default_com_pos_x: jax.Array = 0.0
    pid_step_size_x: jax.Array = 0.0
    pid_step_size_y: jax.Array = 0.0
    pid_step_size_rot: jax.Array = 0.0
    max_normal_com_error: jax.Array = 0.0
    max_acceptable_com_error: jax.Array = 0.0
    fwd_offset: jax.Array = 0.0
    fwd_offset_factor: jax.Array = 0.0
    swing_ankle_offset: jax.Array = 0.0
    pid_tilt: jax.Array = 0.0
    pid_roll: jax.Array = 0.0
    pid_com_x: jax.Array = 0.0
    pid_com_y: jax.Array = 0.0
    pid_com_z: jax.Array = 0.0
    pid_arm_x: jax.Array = 0.0
    pid_arm_y: jax.Array = 0.0
    toe_const_offset: jax.Array = 0.0
    toe_amplitude: jax.Array = 0.0
    toe_phase_offset: jax.Array = 0.0
    ankle_const_offset: jax.Array = 0.0
    ankle_amplitude: jax.Array = 0.0
    ankle_phase_offset: jax.Array = 0.0

    @classmethod
    def from_vector(cls, v) -> "WalkParams":
        """From a flat vector of 27 (Table B.6 order; toe terms 0) or 33 values. A leading
        batch axis is kept: v of shape (..., 27|33) gives fields of shape (...)."""
        v = jnp.asarray(v)
        n = v.shape[-1]
        if n not in (len(WALK_PARAM_NAMES), len(ALL_PARAM_NAMES)):
            raise ValueError(f"walk parameter vector needs 27 or 33 values, got {n}")
        kw = {name: v[..., i] for i, name in enumerate(ALL_PARAM_NAMES[:n])}
        zero = jnp.zeros(v.shape[:-1], v.dtype)
        kw.update({name: zero for name in ALL_PARAM_NAMES[n:]})
        return cls(**kw)

    def to_vector(self, n: int = 33):
        return jnp.stack([jnp.asarray(getattr(self, k)) for k in ALL_PARAM_NAMES[:n]], -1)

    @classmethod
    def from_dict(cls, d: Mapping[str, float]) -> "WalkParams":
        """From ``{name: value}`` with all 27 names (toe terms optional); unknown names raise."""
        unknown = set(d) - set(ALL_PARAM_NAMES)
        if unknown:
            raise KeyError(f"unknown walk parameters {sorted(unknown)}")
        missing = [k for k in WALK_PARAM_NAMES if k not in d]
        if missing:
            raise KeyError(f"missing walk parameters {missing}")
        return cls(**{k: jnp.asarray(float(d.get(k, 0.0)), jnp.float32)
                      for k in ALL_PARAM_NAMES})

    def to_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in ALL_PARAM_NAMES}

    def replace_values(self, **kw) -> "WalkParams":
        return self.replace(**{k: jnp.asarray(v, jnp.float32) for k, v in kw.items()})


def select_params(cond, a: WalkParams, b: WalkParams) -> WalkParams:
    """``a`` where ``cond`` else ``b``, leaf by leaf (jnp.where; no Python branching)."""
    return jax.tree_util.tree_map(lambda x, y: jnp.where(cond, x, y), a, b)


@struct.dataclass
class WalkState:
    """Engine state (one robot; batch it by vmapping ``init``)."""

    phi: jax.Array  # phase
    phi_start: jax.Array
    phi_end: jax.Array
    swing: jax.Array  # +1 left leg swings, -1 right
    step: jax.Array  # (3,) current step per phase: x, y (m), theta (rad)
    feet0: jax.Array  # (2, 4) foot x, y, yaw, pitch at the phase start (COM frame, no sway)
    standing: jax.Array  # bool
    stand_blend: jax.Array  # 1 = standing pose, 0 = walking
    zero_time: jax.Array  # seconds the request has been zero
    com_expected: jax.Array  # (3,) COM of last cycle's targets, torso frame, m
    com_err_buf: jax.Array  # (n_avg, 3) recent COM errors, m
    com_err_idx: jax.Array  # int ring index
    imu: jax.Array  # (2,) estimated torso pitch (forward +), roll (right side down +), rad
    desired: jax.Array  # (n_joints,) last cycle's joint angles before the servo lead
    has_desired: jax.Array  # bool: desired is valid (false right after init)
    time: jax.Array


@struct.dataclass
class WalkSensors:
    """What the engine reads; ``envs.nao.obs.Obs`` has the same fields."""

    q: jax.Array
    gyro: jax.Array
    accel: jax.Array


@dataclasses.dataclass(frozen=True)
class WalkConfig:
    """Fixed engine constants (not learned)."""

    dt: float = DT
    com_avg_cycles: int = 20  # COM error moving average
    stand_cooldown: float = 0.5  # s of zero request before standing
    stand_blend_time: float = 0.2  # s to blend between walking and standing targets
    stand_step_tol: float = 0.008  # m (and rad) of remaining step below which it may stand
    imu_gain: float = 0.05  # per cycle pull of the gyro integral toward the accelerometer
    max_tilt_correction: float = 0.35  # rad
    max_arm_offset: float = 30.0  # deg
    # the Nao's walking arm pose (deg): shoulder pitch, shoulder roll, elbow yaw, elbow roll
    # (left); other robots take theirs from their RobotSpec
    arm_pose: tuple = (-80.0, 15.0, -70.0, -15.0)
    y_sep: float | None = None  # foot separation (m); None = the hip pivot spacing
    # Servo lead (s): the targets sent are q_d + lead * dq_d/dt. The agent-side P law
    # (vel = kp e, kp = 8.59/s) is a first-order lag of 0.116 s; a lead of 1/kp would invert
    # it. Off by default: the release's command path sends the engine's angles as they are,
    # and the hand-tuned sets walk better without it (the lag damps the fast shuffle).
    servo_lead: float = 0.0
    max_lead: float = 0.3  # rad, clip of the lead term (phase-switch discontinuities)


# ------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class RobotSpec:
    """What the engine needs to know about a robot beyond the kinematics of its model.

    joints: the engine's joint names, in the order of sensed angles and targets; mjcf: the
    model's hinge names in the same order. legs: ((left 6), (right 6)) names from ``joints``
    in IK chain order; left_arm / right_arm: 4 names each, shoulder pitch and roll first
    (the COM-error arm feedback moves those two). arm_pose: the left arm's walking angles
    (deg); the right arm's are arm_mirror * arm_pose. stand: {name: rad} of the leg joints
    in the reference stand for the COM (others 0, arms at arm_pose). toes: toe joints
    (body type 4). params: the walk parameter file's key (body type or robot name).
    """

    name: str
    joints: tuple
    mjcf: tuple
    legs: tuple
    left_arm: tuple
    right_arm: tuple
    arm_pose: tuple
    arm_mirror: tuple
    stand: Mapping
    toes: tuple = ()
    params: int | str = 0


def nao_spec(body_type: int, arm_pose: tuple = (-80.0, 15.0, -70.0, -15.0)) -> RobotSpec:
    """A Nao body type (envs.nao.constants): the release's names, stand and arm pose."""
    bt = int(body_type)
    names = C.joint_names(bt)
    stand = C.stand_pose_deg(bt)
    return RobotSpec(
        name=f"nao{bt}", joints=names, mjcf=names, legs=ik.LEG_JOINTS,
        left_arm=tuple(C.LEFT_ARM_JOINTS), right_arm=tuple(C.RIGHT_ARM_JOINTS),
        arm_pose=tuple(arm_pose), arm_mirror=(1.0, -1.0, -1.0, -1.0),
        stand={n: float(np.deg2rad(stand[n])) for n in names if n[1:3] == "lj"},
        toes=tuple(C.TOE_JOINTS) if bt == 4 else (), params=bt)


class WalkEngine:
    """Kinematic constants of one robot and the pure step function.

    ``spec`` is a RobotSpec (or a Nao body type); ``geom`` a leg geometry whose ``hip``
    (2,3) are the hip pivots and which ``legs_ik(geom, targets (2,3), rotations (2,3,3))``
    solves: envs.ik for the Nao, envs.booster.legs for the T1 and K1.
    """

    def __init__(self, spec, geom, com_fk: ik.BodyTreeFK | None, joint_range: np.ndarray,
                 config: WalkConfig = WalkConfig(), legs_ik=ik.legs_ik):
        if not isinstance(spec, RobotSpec):
            spec = nao_spec(spec, config.arm_pose)
        self.spec = spec
        self.body_type = spec.params if isinstance(spec.params, int) else None
        self.geom = geom
        self.legs_ik = legs_ik
        self.com_fk = com_fk
        self.cfg = config
        self.names = tuple(spec.joints)
        self.n_joints = len(self.names)
        idx = {n: i for i, n in enumerate(self.names)}
        self.leg_idx = np.array([[idx[n] for n in spec.legs[s]] for s in (0, 1)])
        self.larm_idx = np.array([idx[n] for n in spec.left_arm])
        self.rarm_idx = np.array([idx[n] for n in spec.right_arm])
        self.toe_idx = np.array([idx[n] for n in spec.toes]) if spec.toes else None
        self.arm_pose = np.asarray(spec.arm_pose, np.float64)
        self.arm_mirror = np.asarray(spec.arm_mirror, np.float64)
        self.joint_range = np.asarray(joint_range, np.float64)
        hip = np.asarray(geom.hip)
        self.hip_center = 0.5 * (hip[0] + hip[1])
        self.y_sep = float(config.y_sep if config.y_sep is not None else hip[0, 1] - hip[1, 1])
        # COM at the reference standing pose (legs bent as in the robot's stand pose)
        self._c_stand = np.zeros(3)
        if com_fk is not None:
            q0 = np.array([spec.stand.get(n, 0.0) for n in self.names])
            q0[self.larm_idx] = np.deg2rad(self.arm_pose)
            q0[self.rarm_idx] = np.deg2rad(self.arm_pose * self.arm_mirror)
            self._c_stand = np.asarray(com_fk.com(jnp.asarray(q0))) - self.hip_center

    # -- construction ------------------------------------------------------------------
    @classmethod
    def from_model(cls, m, body_type: int | None = None, config: WalkConfig = WalkConfig(),
                   robot: str | None = None) -> WalkEngine:
        """From a MuJoCo model of one Nao (``envs.nao.model.build_model``, give
        ``body_type``) or of a Booster (``envs.booster.model.build_model``, give
        ``robot="T1"|"K1"``): leg geometry, COM tree and joint ranges read from ``m``."""
        import mujoco

        if robot is not None:
            from envs.booster import legs
            from envs.booster import walk as bwalk

            spec = bwalk.robot_spec(robot)
            geom, solve = legs.geometry_from_model(m, robot), legs.legs_ik
        elif body_type is not None:
            spec = nao_spec(body_type, config.arm_pose)
            geom, solve = ik.geometry_from_model(m), ik.legs_ik
        else:
            raise ValueError("from_model needs body_type (Nao) or robot (T1, K1)")
        fk = ik.BodyTreeFK.from_model(m, spec.mjcf)
        rng = np.zeros((len(spec.mjcf), 2))
        for i, n in enumerate(spec.mjcf):
            rng[i] = m.jnt_range[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]
        return cls(spec, geom, fk, rng, config, solve)

    @classmethod
    def for_body_type(cls, body_type: int, config: WalkConfig = WalkConfig()) -> "WalkEngine":
        """Built from ``envs.nao.model.build_model(body_type)``."""
        from envs.nao.model import build_model

        return cls.from_model(build_model(body_type, with_ball=False), body_type, config)

    @classmethod
    def for_robot(cls, robot: str, config: WalkConfig = WalkConfig()) -> WalkEngine:
        """Built from ``envs.booster.model.build_model(robot)`` ("T1" or "K1")."""
        from envs.booster.model import build_model

        return cls.from_model(build_model(robot), config=config, robot=robot)

    @classmethod
    def from_facts(cls, body_type: int, config: WalkConfig = WalkConfig()) -> "WalkEngine":
        """Without a MuJoCo model: published geometry, no COM model (COM terms inactive)."""
        names = C.joint_names(body_type)
        rng = np.deg2rad(np.array([C.JOINT_RANGES_DEG[n] for n in names]))
        return cls(body_type, ik.geometry_from_facts(body_type), None, rng, config)

    # -- state -------------------------------------------------------------------------
    def init(self, standing: bool = True) -> WalkState:
        f = jnp.float32
        feet0 = jnp.array([[0.0, 0.5 * self.y_sep, 0.0, 0.0],
                           [0.0, -0.5 * self.y_sep, 0.0, 0.0]], f)
        return WalkState(
            phi=jnp.asarray(-0.5, f), phi_start=jnp.asarray(-0.5, f),
            phi_end=jnp.asarray(0.5, f), swing=jnp.asarray(1.0, f), step=jnp.zeros(3, f),
            feet0=feet0, standing=jnp.asarray(bool(standing)),
            stand_blend=jnp.asarray(1.0 if standing else 0.0, f),
            zero_time=jnp.asarray(1.0 if standing else 0.0, f),
            com_expected=jnp.asarray(self._c_stand + self.hip_center, f),
            com_err_buf=jnp.zeros((self.cfg.com_avg_cycles, 3), f),
            com_err_idx=jnp.asarray(0, jnp.int32), imu=jnp.zeros(2, f),
            desired=jnp.zeros(self.n_joints, f), has_desired=jnp.asarray(False),
            time=jnp.asarray(0.0, f),
        )

    # -- the step ----------------------------------------------------------------------
    def com(self, q):
        if self.com_fk is None:
            return jnp.asarray(self._c_stand + self.hip_center, jnp.float32)
        return self.com_fk.com(q)

    def step(self, params: WalkParams, state: WalkState, command, sensors):
        """One 20 ms cycle. Returns (new state, joint targets (n_joints,) rad)."""
        return _step(self, params, state, jnp.asarray(command, jnp.float32), sensors)

    def foot_targets(self, params: WalkParams, state: WalkState, com_offset=None, imu=None):
        """Foot targets (positions (2,3) relative to the torso, rotations (2,3,3)) for the
        current state; exposed for tests and plots."""
        p = params
        k = jnp.sqrt(G_MM / jnp.maximum(p.walk_height, 1.0))
        t = _frac(state)
        c_off = jnp.asarray(self._c_stand, jnp.float32) if com_offset is None else com_offset
        imu = jnp.zeros(2) if imu is None else imu
        pos, rot, _ = _feet(self, p, state, t, k, c_off, imu)
        return pos, rot


def _frac(s: WalkState):
    return jnp.clip((s.phi - s.phi_start) / jnp.maximum(s.phi_end - s.phi_start, 1e-3), 0, 1)


def _sigmoid01(u):
    a = jax.nn.sigmoid(10.0 * (u - 0.5))
    lo, hi = jax.nn.sigmoid(-5.0), jax.nn.sigmoid(5.0)
    return (a - lo) / (hi - lo)


def _curves(p: WalkParams, t):
    fs, fm = p.fraction_still, jnp.maximum(p.fraction_moving, 1e-3)
    u = jnp.clip((t - fs) / fm, 0.0, 1.0)
    r = 0.5 * (1.0 - jnp.cos(jnp.pi * u))
    s = _sigmoid01(u)
    fg, fa = p.fraction_on_ground, jnp.maximum(p.fraction_in_air, 1e-3)
    inside = (t >= fg) & (t <= fg + fa)
    z = jnp.where(inside, 0.5 * (1.0 - jnp.cos(2 * jnp.pi * (t - fg) / fa)), 0.0)
    return u, r, s, z


def _end_targets(eng: WalkEngine, p: WalkParams, step, swing):
    """(2, 4) foot x, y, yaw, pitch at the end of a phase (COM frame, no sway)."""
    sx, sy, st = step[0], step[1], step[2]
    w = swing
    left = jnp.stack([w * sx / 2, (eng.y_sep + w * sy) / 2, w * st / 2,
                      jnp.where(w > 0, p.swing_ankle_offset, 0.0)])
    right = jnp.stack([-w * sx / 2, -(eng.y_sep + w * sy) / 2, -w * st / 2,
                       jnp.where(w < 0, p.swing_ankle_offset, 0.0)])
    return jnp.stack([left, right])


def _base_feet(eng, p, s: WalkState, t):
    """(2, 4) foot x, y, yaw, pitch at fraction t (COM frame, no sway, no offsets)."""
    _, r, sg, _ = _curves(p, t)
    end = _end_targets(eng, p, s.step, s.swing)
    x0 = s.feet0
    is_swing = jnp.array([s.swing > 0, s.swing < 0])
    sx = s.step[0]
    x_st = x0[:, 0] + (end[:, 0] - x0[:, 0]) * t
    x_sw = x0[:, 0] - sx * t + sg * (end[:, 0] + sx - x0[:, 0])
    x = jnp.where(is_swing, x_sw, x_st)
    rest = x0[:, 1:] + (end[:, 1:] - x0[:, 1:]) * r
    return jnp.concatenate([x[:, None], rest], 1)


def _feet(eng: WalkEngine, p: WalkParams, s: WalkState, t, k, c_off, imu):
    """Foot targets relative to the torso: positions (2,3), rotations (2,3,3), base (2,4)."""
    base = _base_feet(eng, p, s, t)
    _, _, _, zf = _curves(p, t)
    mm = 1e-3
    sway = p.shift_amount * mm * (1.5 - 0.5 * jnp.cosh(0.5 * k * s.phi))
    is_swing = jnp.array([s.swing > 0, s.swing < 0])
    h = p.walk_height * mm
    x = base[:, 0] + (p.fwd_offset * mm - s.step[0] * p.fwd_offset_factor)
    y = base[:, 1] + s.swing * sway
    z = jnp.where(is_swing, -h + p.step_height * mm * zf, -h)
    yaw, pitch = base[:, 2], base[:, 3]
    # standing pose, blended in
    b = s.stand_blend
    xs = jnp.full(2, p.fwd_offset * mm)
    ys = jnp.array([0.5, -0.5]) * eng.y_sep
    x = (1 - b) * x + b * xs
    y = (1 - b) * y + b * ys
    z = (1 - b) * z + b * (-h)
    yaw = (1 - b) * yaw
    pitch = (1 - b) * pitch
    pos = jnp.stack([x, y, z], 1) + c_off[None, :]
    rot = ik.rot_z(yaw) @ ik.rot_y(pitch)
    # tilt / roll feedback: rotate the targets about the hip centre
    lim = eng.cfg.max_tilt_correction
    a_t = jnp.clip(p.pid_tilt * imu[0], -lim, lim)
    a_r = jnp.clip(p.pid_roll * imu[1], -lim, lim)
    Rc = ik.rot_x(-a_r) @ ik.rot_y(-a_t)
    pos = jnp.einsum("ij,fj->fi", Rc, pos)
    rot = jnp.einsum("ij,fjk->fik", Rc, rot)
    return pos + jnp.asarray(eng.hip_center, jnp.float32)[None, :], rot, base


def _step(eng: WalkEngine, p: WalkParams, s: WalkState, command, sensors):
    cfg = eng.cfg
    dt = cfg.dt
    mm = 1e-3
    f32 = jnp.float32
    p = jax.tree_util.tree_map(lambda x: jnp.asarray(x, f32), p)
    q_sensed = jnp.asarray(sensors.q, f32)
    gyro = jnp.asarray(sensors.gyro, f32)
    acc = jnp.asarray(sensors.accel, f32)

    # IMU: pitch (forward +) and roll (right side down +) of the torso
    acc_pitch = jnp.arctan2(-acc[0], jnp.maximum(acc[2], 1e-3))
    acc_roll = jnp.arctan2(acc[1], jnp.maximum(acc[2], 1e-3))
    imu = s.imu + dt * jnp.array([gyro[1], gyro[0]])
    imu = imu + cfg.imu_gain * (jnp.array([acc_pitch, acc_roll]) - imu)

    # COM: sensed vs expected (the expected one is last cycle's command: a 20 ms delay)
    com_s = eng.com(q_sensed)
    err = s.com_expected - com_s - jnp.array([p.default_com_pos_x * mm, 0.0, 0.0])
    buf = s.com_err_buf.at[s.com_err_idx].set(err)
    idx = (s.com_err_idx + 1) % cfg.com_avg_cycles
    err_avg = buf.mean(0)
    err_mm = jnp.max(jnp.abs(err_avg)) / mm

    # requested step per phase (x, y in m; theta in rad), kept inside the max-step ellipse
    maxs = jnp.stack([p.max_step_size_x * mm, p.max_step_size_y * mm, p.max_step_size_angle])
    maxs = jnp.maximum(maxs, 1e-6)
    plen = jnp.maximum(p.phase_length, 1e-3)
    want = command * plen
    n = jnp.sqrt((want[0] / maxs[0]) ** 2 + (want[1] / maxs[1]) ** 2)
    want = want.at[:2].multiply(1.0 / jnp.maximum(n, 1.0))
    want = want.at[2].set(jnp.clip(want[2], -maxs[2], maxs[2]))
    zero_cmd = jnp.all(jnp.abs(command) < 1e-6)
    zero_time = jnp.where(zero_cmd, s.zero_time + dt, 0.0)

    gains = jnp.stack([p.pid_step_size_x, p.pid_step_size_y, p.pid_step_size_rot])
    step = s.step + gains * (want - s.step)
    step = jnp.clip(step, -maxs, maxs)
    f = jnp.clip((err_mm - p.max_normal_com_error)
                 / jnp.maximum(p.max_acceptable_com_error - p.max_normal_com_error, 1e-3), 0, 1)
    step = step * (1.0 - 2.0 * f / (1.0 + f))

    # leaving the standing pose: restart the phase from the standing feet
    k = jnp.sqrt(G_MM / jnp.maximum(p.walk_height, 1.0))
    start = s.standing & ~zero_cmd
    first_swing = jnp.where((command[1] < 0) | ((command[1] == 0) & (command[2] < 0)), -1.0, 1.0)
    stand_feet = jnp.array([[0.0, 0.5 * eng.y_sep, 0.0, 0.0],
                            [0.0, -0.5 * eng.y_sep, 0.0, 0.0]], f32)
    s = s.replace(
        standing=s.standing & zero_cmd,
        phi=jnp.where(start, -0.5, s.phi), phi_start=jnp.where(start, -0.5, s.phi_start),
        phi_end=jnp.where(start, 0.5, s.phi_end), swing=jnp.where(start, first_swing, s.swing),
        feet0=jnp.where(start, stand_feet, s.feet0),
        step=jnp.where(start, jnp.zeros(3, f32), step),
    )
    step = s.step

    # phase advance and leg swap
    walking = ~s.standing
    phi = s.phi + jnp.where(walking, dt / plen, 0.0)
    swap = walking & (phi >= s.phi_end)
    end_feet = _base_feet(eng, p, s.replace(step=step), jnp.asarray(1.0, f32))
    alpha = 6.0 - jnp.cosh(0.5 * k * s.phi_end)
    new_start = jnp.where(alpha >= 1.0, -jnp.arccosh(jnp.maximum(alpha, 1.0)) / (0.5 * k), -0.5)
    new_end = 0.5 * (s.phi_end - new_start)
    small = jnp.all(jnp.abs(step) < cfg.stand_step_tol)
    to_stand = swap & (zero_time >= cfg.stand_cooldown) & small
    phi_next = jnp.where(swap, new_start + (phi - s.phi_end), phi)
    s = s.replace(
        phi=jnp.where(to_stand, new_start, phi_next),
        phi_start=jnp.where(swap, new_start, s.phi_start),
        phi_end=jnp.where(swap, new_end, s.phi_end),
        swing=jnp.where(swap, -s.swing, s.swing),
        feet0=jnp.where(swap, end_feet, s.feet0),
        standing=s.standing | to_stand,
        step=step,
    )
    blend_rate = dt / cfg.stand_blend_time
    blend = jnp.clip(s.stand_blend + jnp.where(s.standing, blend_rate, -blend_rate), 0, 1)
    s = s.replace(stand_blend=blend)

    # foot targets relative to the torso
    t = _frac(s)
    gain_c = jnp.stack([p.pid_com_x, p.pid_com_y, p.pid_com_z])
    c_stand = jnp.asarray(eng._c_stand, f32)
    c_now = com_s - jnp.asarray(eng.hip_center, f32)
    c_off = c_stand + gain_c * (c_now - c_stand)
    c_off = c_off.at[2].add(-c_stand[2])  # z: only the deviation
    pos, rot, _ = _feet(eng, p, s, t, k, c_off, imu)
    legs = eng.legs_ik(eng.geom, pos, rot)

    # type 4 toes and the extra ankle term
    u_leg = jnp.where(jnp.array([s.swing > 0, s.swing < 0]), 0.5 * t, 0.5 + 0.5 * t)
    walk_w = 1.0 - s.stand_blend
    ankle_extra = walk_w * (p.ankle_const_offset + p.ankle_amplitude
                            * jnp.sin(2 * jnp.pi * (u_leg + p.ankle_phase_offset)))
    legs = legs.at[:, 4].add(ankle_extra)
    toe = walk_w * (p.toe_const_offset + p.toe_amplitude
                    * jnp.sin(2 * jnp.pi * (u_leg + p.toe_phase_offset)))

    # arms from the COM error (deg per mm)
    lim = cfg.max_arm_offset
    ax = jnp.clip(p.pid_arm_x * err_avg[0] / mm, -lim, lim)
    ay = jnp.clip(p.pid_arm_y * err_avg[1] / mm, -lim, lim)
    a0 = jnp.asarray(eng.arm_pose, f32)
    fb = jnp.stack([ax, ay, jnp.zeros_like(ax), jnp.zeros_like(ax)])
    larm = jnp.deg2rad(a0 + fb)
    rarm = jnp.deg2rad(a0 * jnp.asarray(eng.arm_mirror, f32) + fb)

    out = jnp.zeros(eng.n_joints, f32)
    out = out.at[eng.leg_idx[0]].set(legs[0]).at[eng.leg_idx[1]].set(legs[1])
    out = out.at[eng.larm_idx].set(larm).at[eng.rarm_idx].set(rarm)
    if eng.toe_idx is not None:
        out = out.at[eng.toe_idx].set(toe)
    rng = jnp.asarray(eng.joint_range, f32)
    out = jnp.clip(out, rng[:, 0], rng[:, 1])
    lead = jnp.where(s.has_desired, cfg.servo_lead * (out - s.desired) / dt, 0.0)
    sent = out + jnp.clip(lead, -cfg.max_lead, cfg.max_lead)

    s = s.replace(com_expected=eng.com(out), com_err_buf=buf, com_err_idx=idx, imu=imu,
                  zero_time=zero_time, desired=out, has_desired=jnp.asarray(True),
                  time=s.time + dt)
    return s, sent


# ------------------------------------------------------------------------------------------
# parameter sets: files, defaults, bounds, scales

def _read_param_file(path) -> dict:
    """``{name: value}`` of a walk parameter file, through the project's one reader (missing,
    binary or non-UTF-8 files, a repeated name and non-finite values are errors naming
    file:line)."""
    from oll.params import read_param_lines

    return {line.name: line.value for line in read_param_lines(path)}


def param_file(body_type: int | str) -> str:
    """envs/walk_params/typeN.txt for a Nao body type, <robot>.txt (t1, k1) for a name."""
    if isinstance(body_type, str):
        return os.path.join(PARAM_DIR, f"{body_type.lower()}.txt")
    return os.path.join(PARAM_DIR, f"type{int(body_type)}.txt")


def walk_param_dict(body_type: int, which: str = "default") -> dict:
    """Our hand-tuned values of set ``which`` for a body type, from envs/walk_params/
    (``<prefix><name><TAB>value`` lines, the release's format). Sets other than
    ``default`` start from the default set and override the keys they list."""
    raw = _read_param_file(param_file(body_type))
    out = {}
    for set_name in ("default", which):
        pre = SET_PREFIXES[set_name]
        for k, v in raw.items():
            if k.startswith(pre):
                out[k[len(pre):]] = v
    for k in ALL_PARAM_NAMES:
        out.setdefault(k, 0.0)
    missing = [k for k in WALK_PARAM_NAMES if k not in out]
    if missing:
        raise KeyError(f"{param_file(body_type)} lacks {missing}")
    return {k: out[k] for k in param_names(body_type)}


def load_walk_params(body_type: int, which: str = "default") -> WalkParams:
    return WalkParams.from_dict(walk_param_dict(body_type, which))


# Bounds and scales (CMA-ES initial step) per parameter, in release units. Bounds are a
# design choice (the release clamps nothing): wide enough to contain the release's tuned
# sets (facts 1.3/1.4) and our hand-tuned starts, narrow enough that every candidate is a
# finite walk (positive heights and phase lengths, k defined).
BOUNDS = {
    "max_step_size_angle": (0.0, 2.5, 0.1),
    "max_step_size_x": (0.0, 250.0, 10.0),
    "max_step_size_y": (0.0, 200.0, 10.0),
    "shift_amount": (-60.0, 60.0, 5.0),
    "walk_height": (120.0, 300.0, 5.0),
    "step_height": (0.0, 120.0, 5.0),
    "fraction_still": (-0.5, 1.0, 0.05),
    "fraction_on_ground": (-1.0, 1.0, 0.05),
    "fraction_moving": (0.05, 1.5, 0.05),
    "fraction_in_air": (0.05, 2.0, 0.05),
    "phase_length": (0.03, 0.6, 0.02),
    "default_com_pos_x": (-80.0, 80.0, 5.0),
    "pid_step_size_x": (0.0, 0.3, 0.01),
    "pid_step_size_y": (0.0, 0.3, 0.01),
    "pid_step_size_rot": (0.0, 0.3, 0.01),
    "max_normal_com_error": (-60.0, 100.0, 5.0),
    "max_acceptable_com_error": (0.0, 250.0, 10.0),
    "fwd_offset": (-40.0, 40.0, 2.0),
    "fwd_offset_factor": (-1.0, 2.0, 0.1),
    "swing_ankle_offset": (-0.5, 0.5, 0.03),
    "pid_tilt": (-1.0, 1.0, 0.05),
    "pid_roll": (-1.0, 1.0, 0.05),
    "pid_com_x": (-1.0, 3.0, 0.1),
    "pid_com_y": (-1.0, 3.0, 0.1),
    "pid_com_z": (-1.0, 1.0, 0.05),
    "pid_arm_x": (-2.0, 2.0, 0.1),
    "pid_arm_y": (-2.0, 2.0, 0.1),
    "toe_const_offset": (-0.3, 1.2, 0.05),
    "toe_amplitude": (-0.6, 0.6, 0.05),
    "toe_phase_offset": (-1.0, 1.0, 0.1),
    "ankle_const_offset": (-0.3, 0.3, 0.03),
    "ankle_amplitude": (-0.3, 0.3, 0.03),
    "ankle_phase_offset": (-1.0, 1.0, 0.1),
}


def check_step_y_ratio(ratio) -> float:
    """``ratio`` of the walk tasks' tie max_step_size_y = ratio * max_step_size_x (their
    ``step_y_ratio``; 1 is Appendix A's tie), checked: a finite number in (0, 2], else a
    ``ValueError`` naming it."""
    import math

    if isinstance(ratio, bool) or not (isinstance(ratio, (int, float)) and math.isfinite(ratio)
                                       and 0 < ratio <= 2):
        raise ValueError(f"step_y_ratio must be a number in (0, 2], got {ratio!r}")
    return float(ratio)


def walk_defaults(body_type: int, which: str = "default") -> np.ndarray:
    """Hand-tuned values (release units) in ``param_names(body_type)`` order."""
    d = walk_param_dict(body_type, which)
    return np.array([d[k] for k in param_names(body_type)])


def walk_bounds(body_type: int):
    """(lower, upper, scales) arrays in ``param_names(body_type)`` order."""
    names = param_names(body_type)
    b = np.array([BOUNDS[k] for k in names], dtype=np.float64)
    return b[:, 0], b[:, 1], b[:, 2]


def walk_param_spec(body_type: int, which: str = "default") -> dict:
    """``{name: {default, lower, upper, scale}}``, the input of ``ParamBlock.from_dict``."""
    d = walk_param_dict(body_type, which)
    return {k: dict(default=d[k], lower=BOUNDS[k][0], upper=BOUNDS[k][1], scale=BOUNDS[k][2])
            for k in param_names(body_type)}


def walk_param_block(block_name: str, body_type: int, which: str = "default"):
    """A registry block (``oll.params.ParamBlock``) for one walk parameter set."""
    from oll.params import ParamBlock

    return ParamBlock.from_dict(block_name, walk_param_spec(body_type, which))

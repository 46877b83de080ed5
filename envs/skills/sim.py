"""Skill tasks stepped with MuJoCo C (one world, the rollout's servo law and 20 ms cycle).

Used to hand-tune the library skills, by ``scripts/evaluate.py <skill>`` and by the physics
tests. The batched MJX path runs the same keyframe engine through ``envs.rollout``.

The engine's keyframe targets are computed by the JAX engine (open loop: targets do not
depend on sensors once the skill has started); the controller scale is folded into the
target each cycle (``engine.effective_targets``), as in the MJX policy hook.

Task start states and metrics:
- getup (``getup_front`` / ``getup_back``): the robot lies face down / up at rest (or is
  pushed over from standing), the getup runs, then the stand pose is held. Metrics: time not
  standing over the first 4 s, standing at 4 s, standing at the end of a hold, fell again.
- kicks: the robot stands at the skill's ballpose behind a ball at the centre spot, holds the
  stand pose for `settle` s, runs the kick, then stands. Metrics: ball distance forward (x),
  sideways, distance travelled in the air before first landing, max height, kick time (first
  contact after the kick started), fell.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from envs.nao import stand_pose  # noqa: F401  (the one stand pose; callers use sim.stand_pose)
from envs.nao.geometry import sole_corners

from . import fall as F
from .compiler import CompiledSkill

CYCLE = 0.02


@dataclass
class World:
    body_type: int
    m: object
    sim: object  # envs.nao.sim.CSim

    @property
    def n(self):
        return len(self.sim.L.qadr.reshape(-1))


def make_world(body_type: int = 0, with_ball: bool = True, **options) -> World:
    from envs.nao.model import build_model
    from envs.nao.sim import CSim

    m = build_model(body_type, with_ball=with_ball, **options)
    return World(body_type, m, CSim(m))


def skill_targets(skill: CompiledSkill, theta, q0, n_cycles: int):
    """(targets (T, n), scales (T, n), done (T,)) of a skill started from joint angles q0."""
    import jax.numpy as jnp

    from . import engine as E

    n = len(q0)
    padded = 50 * max(1, math.ceil(n_cycles / 50))  # few distinct lengths -> few compiles
    t, s, d = E.run_open_loop(skill, jnp.asarray(skill.defaults if theta is None else theta),
                              jnp.asarray(q0, jnp.float32), padded, n_joints=n)
    return (np.asarray(t, np.float64)[:n_cycles], np.asarray(s, np.float64)[:n_cycles],
            np.asarray(d)[:n_cycles])


@dataclass
class Trace:
    """What happened in one run (per agent cycle)."""

    t: list = field(default_factory=list)
    torso_pos: list = field(default_factory=list)
    torso_quat: list = field(default_factory=list)
    ball_pos: list = field(default_factory=list)
    q: list = field(default_factory=list)
    phase: list = field(default_factory=list)  # 'settle', 'skill', 'hold'
    ball_touch: list = field(default_factory=list)
    qpos: list = field(default_factory=list)  # full qpos, for replay/video

    def arrays(self):
        return {k: np.asarray(v) for k, v in self.__dict__.items()}


def _ball_touched(world: World) -> bool:
    import mujoco

    m, d = world.m, world.sim.d
    ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    for i in range(d.ncon):
        c = d.contact[i]
        if ball in (c.geom1, c.geom2) and floor not in (c.geom1, c.geom2):
            return True
    return False


def _record(world: World, tr: Trace, obs, phase):
    tr.t.append(float(obs.time))
    tr.torso_pos.append(np.array(obs.torso_pos))
    tr.torso_quat.append(np.array(obs.torso_quat))
    tr.ball_pos.append(np.array(obs.ball_pos))
    tr.q.append(np.array(obs.q))
    tr.phase.append(phase)
    tr.ball_touch.append(_ball_touched(world))
    tr.qpos.append(np.array(world.sim.d.qpos))


def run_skill(world: World, skill: CompiledSkill, theta=None, *, settle_targets=None,
              settle_cycles: int = 0, skill_cycles: Optional[int] = None, hold_targets=None,
              hold_cycles: int = 0, tr: Optional[Trace] = None) -> Trace:
    """From the current state: hold `settle_targets`, run the skill, hold `hold_targets`
    (the skill's final targets if None)."""
    sim = world.sim
    tr = tr or Trace()
    obs = sim.obs
    for _ in range(settle_cycles):
        obs = sim.step(settle_targets)
        _record(world, tr, obs, "settle")
    if skill_cycles is None:
        skill_cycles = int(round(skill.duration(theta) / CYCLE))
    q0 = np.array(obs.q)
    tgt, scl, _ = skill_targets(skill, theta, q0, max(skill_cycles, 1))
    for k in range(skill_cycles):
        q = np.array(sim.obs.q)
        obs = sim.step(q + scl[k] * (tgt[k] - q))
        _record(world, tr, obs, "skill")
    final = tgt[max(skill_cycles, 1) - 1] if hold_targets is None else hold_targets
    for _ in range(hold_cycles):
        obs = sim.step(final)
        _record(world, tr, obs, "hold")
    return tr


# ----------------------------------------------------------------------------------------
# Getup task
# ----------------------------------------------------------------------------------------

GETUP_WINDOW = 4.0  # s: the task measures time not standing over this window


def lying_joint_pose(body_type: int = 0) -> np.ndarray:
    """Joint angles of a robot that has fallen: legs straight-ish, arms along the body."""
    from envs.nao import constants as C

    pose = dict(C.RESET_POSE_DEG)
    for s in "lr":
        pose[f"{s}lj3"], pose[f"{s}lj4"], pose[f"{s}lj5"] = 10.0, -20.0, 10.0
        pose[f"{s}aj1"] = -90.0
    return np.radians([pose[n] for n in C.joint_names(body_type)])


def start_lying(world: World, face_down: bool, yaw: float = 0.0, settle: float = 0.5):
    """Beam the robot lying face down / up, then let it come to rest in that pose."""
    sim = world.sim
    import mujoco

    mujoco.mj_resetData(world.m, sim.d)
    L = sim.L
    pose = lying_joint_pose(world.body_type)
    F.place_lying(world.m, sim.d, int(L.root_qadr.reshape(-1)[0]), face_down,
                  L.qadr.reshape(-1), pose, yaw=yaw)
    if L.has_ball:  # ball out of the way
        sim.d.qpos[L.ball_qadr:L.ball_qadr + 3] = [5.0, 5.0, 0.042]
    mujoco.mj_forward(world.m, sim.d)
    sim._start()
    for _ in range(int(round(settle / CYCLE))):
        sim.step(pose)
    sim.t = 0.0
    return pose


def _sole_corners(world: World) -> np.ndarray:
    """World coordinates of the lower four corners of each of the robot's sole boxes."""
    d = world.sim.d
    c = sole_corners(d.geom_xpos, d.geom_xmat, world.m.geom_size, world.sim.L)[0]
    boxes = c.reshape(-1, 8, 3)
    low = np.take_along_axis(boxes, np.argsort(boxes[..., 2], axis=-1)[..., :4, None], axis=1)
    return low.reshape(-1, 3)


def start_pushed(world: World, face_down: bool, speed: float = 2.5, max_time: float = 3.0):
    """Stand, get pushed over, fall, and come to rest lying.

    The push tips the whole standing robot, as one rigid body, about the front edge of its
    soles (face down) or their back edge (face up): the torso gets an angular velocity of
    `speed` rad/s about its left axis and the matching linear velocity (joint velocities
    stay zero, so the feet roll over their edge instead of pressing into the floor; a bare
    angular velocity on the free joint is absorbed by the foot contacts). The stand pose is
    held while falling; the state is returned once the robot is fallen and at rest (or
    after `max_time` s)."""
    import mujoco

    sim = world.sim
    stand = stand_pose(world.body_type)
    ball = np.array([5.0, 5.0, 0.042]) if sim.L.has_ball else None
    sim.beam(np.array([[0.0, 0.0, 0.0]]), joint_q=stand[None], ball=ball)
    for _ in range(10):
        sim.step(stand)
    d = sim.d
    mujoco.mj_forward(world.m, d)
    ra, rd = int(sim.L.root_qadr.reshape(-1)[0]), int(sim.L.root_dadr.reshape(-1)[0])
    fwd, left, _ = (np.asarray(a) for a in F.torso_axes(np.asarray(d.qpos[ra + 3:ra + 7])))
    heading = np.array([fwd[0], fwd[1], 0.0]) / max(np.linalg.norm(fwd[:2]), 1e-9)
    axis = np.array([-heading[1], heading[0], 0.0])  # the robot's left, horizontal
    corners = _sole_corners(world)
    along = corners @ heading
    edge = corners[np.abs(along - (along.max() if face_down else along.min())) < 0.01]
    pivot = edge.mean(axis=0)
    pivot[2] = corners[:, 2].min()
    w = (speed if face_down else -speed) * axis  # world frame
    R = d.xmat[int(sim.L.torso_body.reshape(-1)[0])].reshape(3, 3)
    d.qvel[:] = 0.0
    d.qvel[rd:rd + 3] = np.cross(w, d.qpos[ra:ra + 3] - pivot)  # world-frame linear velocity
    d.qvel[rd + 3:rd + 6] = R.T @ w  # body-frame angular velocity
    mujoco.mj_forward(world.m, d)
    for _ in range(int(max_time / CYCLE)):
        obs = sim.step(stand)
        if F.fallen(np.asarray(obs.torso_quat)) and np.linalg.norm(d.qvel[rd:rd + 6]) < 0.3:
            break
    sim.t = 0.0


def getup_metrics(tr: Trace, window: float = GETUP_WINDOW) -> dict:
    a = tr.arrays()
    t = a["t"] - a["t"][0] + CYCLE
    st = np.asarray(F.standing(a["torso_quat"], a["torso_pos"][:, 2]))
    inwin = t <= window + 1e-9
    not_standing = float((~st[inwin]).sum() * CYCLE)
    first = int(np.argmax(st)) if st.any() else -1
    i4 = int(np.searchsorted(t, window - 1e-9))
    fell_after = bool(first >= 0 and (~st[first:]).any())
    return dict(
        time_not_standing=round(not_standing, 3),
        time_to_stand=round(float(t[first]), 3) if first >= 0 else None,
        standing_at_4s=bool(st[min(i4, len(st) - 1)]),
        standing_at_end=bool(st[-1]),
        fell_after_standing=fell_after,
        fitness=-not_standing,
        final_torso_z=round(float(a["torso_pos"][-1, 2]), 3),
    )


def run_getup(world: World, skill: CompiledSkill, theta=None, *, face_down: bool,
              push: bool = False, hold: float = 3.0, yaw: float = 0.0) -> tuple:
    if push:
        start_pushed(world, face_down)
    else:
        start_lying(world, face_down, yaw=yaw)
    n_skill = int(round(skill.duration(theta) / CYCLE))
    total = int(round((GETUP_WINDOW + hold) / CYCLE))
    tr = run_skill(world, skill, theta, skill_cycles=n_skill,
                   hold_targets=stand_pose(world.body_type), hold_cycles=max(total - n_skill, 0))
    return getup_metrics(tr), tr


# ----------------------------------------------------------------------------------------
# Kick tasks
# ----------------------------------------------------------------------------------------


def start_behind_ball(world: World, skill: CompiledSkill, theta=None, ball_xy=(0.0, 0.0)):
    """Beam the robot standing at the skill's ballpose from a ball (kick direction +x)."""
    from .compiler import SkillTables  # noqa: F401

    off = skill.tables_numpy(theta)[1]
    x, y, th = float(off[0]), float(off[1]), float(off[2])
    stand = stand_pose(world.body_type)
    ball = np.array([ball_xy[0], ball_xy[1], 0.042])
    world.sim.beam(np.array([[ball_xy[0] + x, ball_xy[1] + y, th]]), joint_q=stand[None], ball=ball)
    world.sim.t = 0.0
    return stand


def kick_metrics(tr: Trace, kick_start: float, ball0, radius: float = 0.042) -> dict:
    a = tr.arrays()
    b = a["ball_pos"]
    t = a["t"]
    moved = np.linalg.norm(b[:, :2] - np.asarray(ball0)[:2], axis=1)
    # first contact: a robot-ball contact at a cycle end, or the ball starting to move
    touch = (a["ball_touch"] | (moved > 0.003)) & (t > kick_start - 1e-9)
    first = int(np.argmax(touch)) if touch.any() else -1
    # in the air: from leaving the ground after the first touch to the first landing
    air = 0.0
    if first >= 0:
        up = b[first:, 2] > radius + 0.01
        if up.any():
            i0 = first + int(np.argmax(up))
            down = b[i0:, 2] <= radius + 0.005
            i1 = i0 + (int(np.argmax(down)) if down.any() else len(down) - 1)
            air = float(np.linalg.norm(b[i1, :2] - b[first, :2]))
    fell = bool(np.asarray(F.fallen(a["torso_quat"], a["torso_pos"][:, 2]))[t > kick_start].any())
    return dict(
        ball_forward=round(float(b[-1, 0] - ball0[0]), 3),
        ball_sideways=round(float(b[-1, 1] - ball0[1]), 3),
        ball_distance=round(float(moved[-1]), 3),
        ball_in_air=round(air, 3),
        ball_max_height=round(float(b[:, 2].max() - radius), 3),
        kick_time=round(float(t[first] - kick_start), 3) if first >= 0 else None,
        touched=first >= 0,
        fell=fell,
    )


def run_kick(world: World, skill: CompiledSkill, theta=None, *, settle: float = 1.0,
             after: float = 5.0) -> tuple:
    stand = start_behind_ball(world, skill, theta)
    ball0 = np.array(world.sim.obs.ball_pos)
    n_skill = int(round(skill.duration(theta) / CYCLE))
    tr = run_skill(world, skill, theta, settle_targets=stand,
                   settle_cycles=int(round(settle / CYCLE)), skill_cycles=n_skill,
                   hold_targets=stand, hold_cycles=int(round(after / CYCLE)))
    return kick_metrics(tr, settle, ball0), tr

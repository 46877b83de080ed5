"""MuJoCo C replays of the skill tasks: one world, the training task's start, policy and
measurement.

``scripts/evaluate.py <skill>`` and the physics tests use this; the batched MJX tasks
(``envs.tasks.kick``, ``envs.tasks.getup``) are what training optimises. So that the replay
reports what training optimises, it shares every piece it can with them:

- config: the declared task's resolved config (``oll.tasks.configure``: settle, window,
  clearance, physics);
- start: the task's start without noise, built on this world's kinematics: kicks from the
  task's settled stand (``kick.settled_stand``) moved to the skill's ball offset and pushed
  back until ``clearance`` clear of the ball (``starts.push_clear``); getups placed lying
  2 mm above the floor or tipped over as one rigid body (``starts.tipping_velocity``);
- policy: ``envs.tasks.common.skill_policy`` (hold until the skill's start time, or for
  getups until the robot is fallen; then the keyframe engine, whose controller scales
  multiply the P(D) output as in the rollout), jitted, called once per 20 ms cycle;
- record: ``envs.tasks.common.Recorder`` vmapped over the trace's cycles (ball position and
  velocity, ball-robot collider gap, fallen / standing, trigger);
- metrics and fitness: ``envs.tasks.measure`` (``kick``, ``getup``) and the task's fitness.

A few replay-only facts the task does not measure (a getup's hold after its window, the
ball's final sideways offset) carry names no task metric has. The older at-rest starts
(:func:`start_lying`, :func:`start_pushed`) stay for the getup tests.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Optional

import numpy as np

from envs.nao import stand_pose  # noqa: F401  (the one stand pose; callers use sim.stand_pose)
from envs.rollout import CYCLE
from envs.tasks.measure import GETUP_WINDOW  # noqa: F401  (s scored after the fall)

from . import fall as F
from .compiler import CompiledSkill


@dataclass
class World:
    body_type: int
    m: object
    sim: object  # envs.nao.sim.CSim
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def n(self):
        return len(self.sim.L.qadr.reshape(-1))


def make_world(body_type: int = 0, with_ball: bool = True, **options) -> World:
    from envs.nao.model import build_model
    from envs.nao.sim import CSim

    m = build_model(body_type, with_ball=with_ball, **options)
    return World(body_type, m, CSim(m))


# ----------------------------------------------------------------------------------------
# Replaying the task policy and recording what the task records
# ----------------------------------------------------------------------------------------


@dataclass
class Trace:
    """What happened in one replay, per 20 ms cycle (after each cycle, as the rollout's
    trajectory): observations and the geom poses the task's recorder reads."""

    world: Optional[World] = None
    t: list = field(default_factory=list)
    obs: list = field(default_factory=list)  # envs.nao.obs.Obs (numpy)
    geom_xpos: list = field(default_factory=list)
    geom_xmat: list = field(default_factory=list)
    qpos: list = field(default_factory=list)  # full qpos, for video
    ps: list = field(default_factory=list)  # the policy state after each cycle
    start_time: float = 0.0  # s: when the skill was to start (its trigger may come earlier)

    def add(self, world: World, obs, ps):
        d = world.sim.d
        self.t.append(float(obs.time))
        self.obs.append(obs)
        self.ps.append(ps)
        self.geom_xpos.append(np.array(d.geom_xpos))
        self.geom_xmat.append(np.array(d.geom_xmat))
        self.qpos.append(np.array(d.qpos))

    def arrays(self):
        """Per-cycle numpy arrays: t, torso_pos, torso_quat, ball_pos, q, qpos."""
        return {"t": np.asarray(self.t), "qpos": np.asarray(self.qpos),
                **{k: np.stack([getattr(o, f) for o in self.obs])
                   for k, f in (("torso_pos", "torso_pos"), ("torso_quat", "torso_quat"),
                                ("ball_pos", "ball_pos"), ("q", "q"))}}


def task_recorder(world: World, with_ball: bool):
    """The MJX tasks' per-cycle recorder for this world (``envs.tasks.common.Recorder``):
    kicks record the ball and its gap to the robot's colliders, getups only the robot."""
    from envs.tasks import common

    key = ("recorder", with_ball)
    if key not in world._cache:  # one per world, so its jitted record function is reused
        world._cache[key] = (common.Recorder(common.BallGap.of(world.m),
                                             int(world.sim.L.ball_qadr))
                             if with_ball else common.Recorder(None, -1))
    return world._cache[key]


def record(tr: Trace, recorder) -> dict:
    """The recorder's per-cycle arrays (numpy, leading axis = cycles) for a trace: the same
    function the MJX rollout scans, vmapped over the trace's cycles."""
    import jax

    key = ("record", id(recorder))
    fn = tr.world._cache.get(key)
    if fn is None:
        def one(obs, ps, time, xpos, xmat):
            state = SimpleNamespace(obs=obs, policy_state=ps, time=time,
                                    data=SimpleNamespace(geom_xpos=xpos, geom_xmat=xmat))
            return recorder(state)

        fn = tr.world._cache[key] = (jax.jit(jax.vmap(one)), recorder)
    stack = functools.partial(jax.tree.map, lambda *x: np.stack(x))
    out = fn[0](stack(*tr.obs), stack(*tr.ps), np.asarray(tr.t, np.float32),
                np.stack(tr.geom_xpos), np.stack(tr.geom_xmat))
    return {k: np.asarray(v) for k, v in out.items()}


def restart(world: World, qpos) -> np.ndarray:
    """Start a trial from ``qpos`` at rest, as the MJX tasks do (fresh data: zero
    velocities, controls and warm start; servo memory cleared; time 0). Returns the joint
    angles q0 the skill policy holds before its start."""
    import mujoco

    sim = world.sim
    mujoco.mj_resetData(world.m, sim.d)
    sim.d.qpos[:] = qpos
    mujoco.mj_forward(world.m, sim.d)
    sim._start()
    return np.array(sim.obs.q)


def replay(world: World, skill: CompiledSkill, theta=None, *, n_cycles: int,
           start_time: float = 0.0, q0=None, hold=None, on_fall: bool = False,
           **policy_options) -> Trace:
    """Run the MJX tasks' skill policy (``envs.tasks.common.skill_policy``) for ``n_cycles``
    cycles from the current state: hold ``hold`` (default ``q0``, default the current joint
    angles) until ``start_time`` (or, ``on_fall``, until the agent detects the fall and the
    torso is still, ``policy_options`` as in ``common.policy_state``), then the skill, then
    its final targets."""
    import jax
    import jax.numpy as jnp

    from envs.tasks import common

    from . import engine as E

    sim = world.sim
    q0 = np.array(sim.obs.q) if q0 is None else np.asarray(q0)
    th = jnp.asarray(skill.defaults if theta is None else theta, jnp.float32)
    q0j = jnp.asarray(q0, jnp.float32)
    hold = q0j if hold is None else jnp.asarray(hold, jnp.float32)
    ps = common.policy_state(E.init(skill, th, q0j, body_type=world.body_type), start_time,
                             hold, on_fall, **policy_options)
    policy = world._cache.get("policy")
    if policy is None:
        policy = world._cache["policy"] = jax.jit(common.skill_policy)
    tr = Trace(world=world, start_time=float(start_time))
    obs = sim.obs
    for _ in range(n_cycles):
        cmd, ps = policy(None, obs, ps)
        obs = sim.step(np.asarray(cmd.targets, float), scale=np.asarray(cmd.scale, float))
        tr.add(world, obs, ps)
    return tr


def run_skill(world: World, skill: CompiledSkill, theta=None, *, settle_cycles: int = 0,
              skill_cycles: Optional[int] = None, hold_cycles: int = 0, **_old) -> Trace:
    """:func:`replay` for ``settle_cycles + skill_cycles + hold_cycles`` cycles, the skill
    starting after ``settle_cycles``. (Older callers' ``settle_targets`` / ``hold_targets``
    are ignored: the task policy holds the start angles before and the skill's final
    targets after the skill.)"""
    if skill_cycles is None:
        skill_cycles = int(round(skill.duration(theta) / CYCLE))
    return replay(world, skill, theta, n_cycles=settle_cycles + skill_cycles + hold_cycles,
                  start_time=settle_cycles * CYCLE)


def _plain(v):
    """A scalar metric as a JSON-able Python value."""
    a = np.asarray(v)
    if a.dtype == bool:
        return bool(a)
    if np.issubdtype(a.dtype, np.integer):
        return int(a)
    return round(float(a), 4)


# ----------------------------------------------------------------------------------------
# Start states at rest (MuJoCo C): lying placed and settled, or pushed over and come to rest
# ----------------------------------------------------------------------------------------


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


def start_pushed(world: World, face_down: bool, speed: float = 2.5, max_time: float = 3.0):
    """Stand, get pushed over, fall, and come to rest lying.

    The push is the getup task's (:func:`tip_over`) applied after a 0.2 s stand from the
    beam: the standing robot tips, as one rigid body, about the front edge of its soles (face down) or their back edge (face
    up) at ``speed`` rad/s, joint velocities zero (a bare angular velocity on the free joint
    is absorbed by the foot contacts). The stand pose is held while falling; the state is
    left in the world once the robot is fallen and at rest (or after ``max_time`` s)."""
    import mujoco

    sim = world.sim
    stand = stand_pose(world.body_type)
    sim.beam(np.zeros((1, 3)), joint_q=stand[None], ball=np.array([5.0, 5.0, 0.042]))
    for _ in range(10):  # a short stand (the getup tests' and pools' start, as before)
        sim.step(stand)
    q, v = tip_over(world, face_down, speed, stand_qpos=np.array(sim.d.qpos))
    if sim.L.has_ball:  # ball out of the way
        q[sim.L.ball_qadr:sim.L.ball_qadr + 3] = [5.0, 5.0, 0.042]
    restart(world, q)
    sim.d.qvel[:] = v
    mujoco.mj_forward(world.m, sim.d)
    sim._start()
    rd = int(sim.L.root_dadr.reshape(-1)[0])
    for _ in range(int(max_time / CYCLE)):
        obs = sim.step(stand)
        if F.fallen(np.asarray(obs.torso_quat)) and np.linalg.norm(sim.d.qvel[rd:rd + 6]) < 0.3:
            break
    sim.t = 0.0


# ----------------------------------------------------------------------------------------
# Task declarations: the replay takes its windows, noise-free starts and fitness from them
# ----------------------------------------------------------------------------------------


def task_config(task_id: str, **options):
    """The resolved config of declared task ``task_id`` (``oll.tasks.configure``), e.g.
    ``task_config("kick_fast_primitive", settle=1.0)``."""
    from oll import tasks

    import envs.tasks  # noqa: F401  (registers the declarations)

    return tasks.configure(task_id, **options)


def task_of_skill(skill_name: str, task: Optional[str] = None) -> str:
    """The declared task that trains library skill ``skill_name`` standing alone (the first
    one whose ``skill`` and block are the skill's own, e.g. kick_long_primitive for
    kick_long), or ``task`` after checking that it trains that skill. The behaviours that
    run a skill inside the walking agent (kick and getup behaviours) are not such tasks:
    ``scripts/evaluate.py agent`` replays those."""
    from oll import tasks

    import envs.tasks  # noqa: F401
    from envs.tasks.walking import WalkTaskConfig

    decls = tasks.declarations()
    mine = [n for n, d in decls.items() if getattr(d.config, "skill", None) == skill_name
            and not isinstance(d.config, WalkTaskConfig)]
    if task is not None:
        if task not in mine:
            raise KeyError(f"task {task!r} does not train {skill_name!r}; tasks: {mine}")
        return task
    own = [n for n in mine if getattr(decls[n].config, "block", "") in ("", skill_name)]
    if not (own or mine):
        raise KeyError(f"no declared task trains {skill_name!r}")
    return (own or mine)[0]


def _world_matches(world: World, cfg):
    if world.body_type != cfg.body_type:
        raise ValueError(f"world is body type {world.body_type}, task config "
                         f"{cfg.body_type}")


# ----------------------------------------------------------------------------------------
# Getup task
# ----------------------------------------------------------------------------------------


def getup_metrics(tr: Trace, window: float = GETUP_WINDOW) -> dict:
    """The getup task's metrics (``measure.getup`` from the fall's detection, or from the
    skill's start when the policy did not wait for a fall; fitness ``fitness.getup``), plus
    replay-only facts of the whole trace after that moment: when
    the robot first stood, whether it stood at the trace's end (after any hold), whether it
    went down again after first standing."""
    from envs.tasks import common, fitness, measure

    rec = record(tr, task_recorder(tr.world, with_ball=False))
    start = common.trigger_time(rec, "detected" if rec["detected"].any() else "started")
    mm = measure.getup(rec, start, window)
    st = rec["standing"] & (rec["time"] > float(start) + 1e-6)
    first = int(np.argmax(st)) if st.any() else -1
    out = {"fitness": _plain(fitness.getup(mm["time_not_standing"]))}
    out.update({k: _plain(v) for k, v in mm.items()})
    out.update(
        standing_at_4s=out["standing_at_end"],  # older name of the task's standing_at_end
        time_to_stand=round(float(rec["time"][first] - start), 3) if first >= 0 else None,
        standing_after_hold=bool(rec["standing"][-1]),
        fell_after_standing=bool(first >= 0 and (~rec["standing"][first:]).any()),
        final_torso_z=round(float(tr.obs[-1].torso_pos[2]), 3),
    )
    return out


def tip_over(world: World, face_down: bool, speed: float, stand_qpos=None, yaw: float = 0.0):
    """The getup task's pushed start without noise: the settled stand (heading ``yaw``)
    tipping as one rigid body over its front (face down) or back sole edge at ``speed``
    rad/s (``envs.tasks.starts.tipping_velocity`` on this world's kinematics). Leaves the
    state in the world's data; returns (qpos, qvel)."""
    import jax.numpy as jnp
    import mujoco

    from envs.tasks import common, kick, starts

    sim, L = world.sim, world.sim.L
    root, rdof = int(L.root_qadr.reshape(-1)[0]), int(L.root_dadr.reshape(-1)[0])
    q = kick.settled_stand(world.m, world.body_type) if stand_qpos is None else stand_qpos
    q = np.asarray(common.place_robot(jnp.asarray(q, jnp.float32), root, jnp.zeros(2),
                                      jnp.float32(yaw)), np.float64)
    mujoco.mj_resetData(world.m, sim.d)
    sim.d.qpos[:] = q
    mujoco.mj_kinematics(world.m, sim.d)
    heading = yaw + (0.0 if face_down else math.pi)
    cols = world._cache.get("colliders")
    if cols is None:
        cols = world._cache["colliders"] = starts.Colliders.of(world.m)
    v = starts.tipping_velocity(cols, sim.d, root, rdof, jnp.zeros(world.m.nv),
                                jnp.float32(heading), jnp.float32(speed))
    return q, np.asarray(v, np.float64)


def place_lying_start(world: World, face_down: bool, yaw: float = 0.0) -> np.ndarray:
    """The getup task's placed-lying start without noise or tilt: lying face down / up in
    ``lying_joint_pose``, lowest collider 2 mm above the floor (not settled: the trial
    begins there)."""
    import mujoco

    from envs.tasks import starts

    sim, L = world.sim, world.sim.L
    mujoco.mj_resetData(world.m, sim.d)
    if L.has_ball:  # ball out of the way
        sim.d.qpos[L.ball_qadr:L.ball_qadr + 3] = [5.0, 5.0, 0.042]
    F.place_lying(world.m, sim.d, int(L.root_qadr.reshape(-1)[0]), face_down,
                  L.qadr.reshape(-1), lying_joint_pose(world.body_type), yaw=yaw,
                  clearance=starts.LYING_CLEARANCE)
    return np.array(sim.d.qpos)


def walking_fall_start(world: World, face_down: bool, speed: float = 2.5, index: int = 0,
                       yaw: float = 0.0):
    """The getup task's start out of walking without noise: stored walking state ``index``
    (``envs.tasks.walking_falls``) at the origin, heading ``yaw``, tipped over its stance
    foot's front (face down) or back edge at ``speed`` rad/s on top of its own motion.
    Returns (qpos, qvel, hold pose: that moment's joint targets)."""
    import jax.numpy as jnp
    import mujoco

    from envs.tasks import starts, walking_falls

    sim, L = world.sim, world.sim.L
    if L.has_ball:
        raise ValueError("walking_fall_start: the getup task's world has no ball "
                         "(make_world(..., with_ball=False))")
    pool = walking_falls.load(world.body_type, world.m.nq, world.m.nv, L.qadr.size)
    if not 0 <= index < len(pool["qpos"]):
        raise ValueError(f"walking state index {index} out of range 0-{len(pool['qpos']) - 1}")
    root, rdof = int(L.root_qadr.reshape(-1)[0]), int(L.root_dadr.reshape(-1)[0])
    q, v = starts.place_state(jnp.asarray(pool["qpos"][index]), jnp.asarray(pool["qvel"][index]),
                              root, rdof, jnp.zeros(2), jnp.float32(yaw))
    q = np.asarray(q, np.float64)
    mujoco.mj_resetData(world.m, sim.d)
    sim.d.qpos[:] = q
    mujoco.mj_kinematics(world.m, sim.d)
    cols = world._cache.get("colliders")
    if cols is None:
        cols = world._cache["colliders"] = starts.Colliders.of(world.m)
    heading = yaw + (0.0 if face_down else math.pi)
    tip = starts.tipping_velocity(cols, sim.d, root, rdof, jnp.zeros(world.m.nv),
                                  jnp.float32(heading), jnp.float32(speed))
    return q, np.asarray(v, np.float64) + np.asarray(tip, np.float64), \
        np.asarray(pool["hold"][index], np.float64)


def getup_trial(world: World, skill: CompiledSkill, theta, cfg, qpos, qvel, hold_pose,
                hold: float = 0.0) -> Trace:
    """Replay one getup trial from a start state (``qpos``, ``qvel``, ``hold_pose``: e.g.
    the task's own ``sample_start``) as the getup task runs it: ``hold_pose`` (joint angles)
    held until the agent detects the fall and the torso is still, then the skill;
    ``max_fall + window`` s, plus ``hold`` s."""
    import mujoco

    sim = world.sim
    q = np.array(qpos, np.float64)
    if sim.L.has_ball:  # ball out of the way
        q[sim.L.ball_qadr:sim.L.ball_qadr + 3] = [5.0, 5.0, 0.042]
    restart(world, q)
    sim.d.qvel[:] = np.asarray(qvel, np.float64)
    mujoco.mj_forward(world.m, sim.d)
    sim._start()
    n = int(round((cfg.max_fall + cfg.window + hold) / CYCLE))
    return replay(world, skill, theta, n_cycles=n, start_time=math.inf,
                  hold=np.asarray(hold_pose, np.float64), on_fall=True,
                  still_rate=cfg.still_rate, max_wait=cfg.max_wait)


GETUP_STARTS = ("lying", "pushed", "walking")


def run_getup(world: World, skill: CompiledSkill, theta=None, *, face_down: bool,
              push: bool = False, speed: Optional[float] = None, hold: float = 3.0,
              task: Optional[str] = None, start: Optional[str] = None,
              walking_state: int = 0) -> tuple:
    """One trial of the getup task in MuJoCo C, noise-free (:func:`getup_trial`), from one of
    its three kinds of start (``start``; ``push`` = ``"pushed"``): ``"lying"`` placed face
    down / up; ``"pushed"`` the settled stand tipped over at ``speed`` rad/s (default 3.75);
    ``"walking"`` stored walking state ``walking_state`` tipped over at ``speed`` (default
    2.5) on top of its motion. The start pose is held until the agent detects the fall and
    the torso is still (the task's policy), then the getup runs; measured over the task's
    window from the detection. The rollout lasts the task's ``max_fall + window`` plus
    ``hold`` s."""
    from envs.tasks import kick

    start = start or ("pushed" if push else "lying")
    if start not in GETUP_STARTS:
        raise ValueError(f"unknown getup start {start!r}; known: {', '.join(GETUP_STARTS)}")
    task = task or ("getup_front_primitive" if face_down else "getup_back_primitive")
    cfg = task_config(task, body_type=world.body_type)
    _world_matches(world, cfg)
    met = {"task": task, "start": {"lying": "placed lying", "pushed": "pushed",
                                   "walking": "out of walking"}[start]}
    if start == "pushed":
        speed = 3.75 if speed is None else speed
        stand_q = kick.settled_stand(world.m, world.body_type)
        q, v = tip_over(world, face_down, speed, stand_q)
        hold_pose = np.asarray(stand_q)[world.sim.L.qadr.reshape(-1)]
    elif start == "walking":
        speed = 2.5 if speed is None else speed
        q, v, hold_pose = walking_fall_start(world, face_down, speed, walking_state)
        met["walking_state"] = walking_state
    else:
        q, v, hold_pose = place_lying_start(world, face_down), np.zeros(world.m.nv), \
            lying_joint_pose(world.body_type)
    if start != "lying":
        met["push_speed"] = speed
    tr = getup_trial(world, skill, theta, cfg, q, v, hold_pose, hold=hold)
    met.update(getup_metrics(tr, cfg.window))
    return met, tr


# ----------------------------------------------------------------------------------------
# Kick tasks
# ----------------------------------------------------------------------------------------


def start_kick(world: World, skill: CompiledSkill, theta, cfg, push_clear: bool = True,
               stand_qpos=None) -> np.ndarray:
    """The kick task's start without noise (``envs.tasks.starts.behind_ball`` with zero
    noise, on this world's kinematics): the settled stand moved rigidly (float32, as the
    task) to the skill's ball offset from ``cfg.ball``, the ball at rest on its spot, then
    (``push_clear``) moved straight back from the ball by the least distance that leaves
    ``cfg.clearance`` between the ball and every robot collider. ``push_clear=False`` keeps
    the nominal placement (which may touch or overlap the ball). Returns q0."""
    import jax.numpy as jnp
    import mujoco

    from envs.tasks import common, kick, starts

    sim, L = world.sim, world.sim.L
    root, bq = int(L.root_qadr.reshape(-1)[0]), int(L.ball_qadr)
    q = kick.settled_stand(world.m, world.body_type) if stand_qpos is None else stand_qpos
    th = jnp.asarray(skill.defaults if theta is None else theta, jnp.float32)
    off = jnp.asarray(skill.ball_offset(th), jnp.float32)
    off = jnp.concatenate([off, jnp.zeros(3 - off.shape[0])]) if off.shape[0] < 3 else off
    ball0 = jnp.array([cfg.ball[0], cfg.ball[1], 0.042], jnp.float32)
    qj = common.place_robot(jnp.asarray(q, jnp.float32), root, ball0[:2] + off[:2], off[2])
    qj = qj.at[bq:bq + 3].set(ball0).at[bq + 3:bq + 7].set(jnp.array([1.0, 0, 0, 0]))
    q = np.asarray(qj, np.float64)
    if push_clear:
        mujoco.mj_resetData(world.m, sim.d)
        sim.d.qpos[:] = q
        mujoco.mj_kinematics(world.m, sim.d)
        away = q[root:root + 2] - np.asarray(ball0[:2])
        n = np.linalg.norm(away)
        direction = away / n if n > 1e-3 else -np.array([np.cos(off[2]), np.sin(off[2])])
        gap = common.BallGap.of(world.m)
        step = starts.push_clear(gap, np.array(sim.d.geom_xpos), np.array(sim.d.geom_xmat),
                                 ball0, jnp.asarray(direction, jnp.float32), cfg.clearance)
        q[root:root + 2] += float(step) * direction
    return restart(world, q)


def kick_trial(world: World, skill: CompiledSkill, theta, cfg, qpos) -> Trace:
    """Replay one kick trial from start ``qpos`` (at rest; e.g. the task's own
    ``sample_start``) as the kick task runs it: ``cfg.settle`` s holding the start angles,
    then the skill, ``settle + seconds`` s in all."""
    q0 = restart(world, qpos)
    n = int(round((cfg.settle + cfg.seconds) / CYCLE))
    return replay(world, skill, theta, n_cycles=n, start_time=cfg.settle, q0=q0)


def kick_metrics(tr: Trace, task_id: str, ball0, n_cycles: Optional[int] = None,
                 cfg=None) -> dict:
    """The kick task's fitness and ``measure.kick`` metrics of a trace (its first
    ``n_cycles`` cycles: the task's window), plus the replay-only final sideways offset.
    ``cfg``: the task config scoring it (default: the task's defaults), through the task's
    own ``envs.tasks.kick.trial_fitness``."""
    import jax.numpy as jnp

    from envs.tasks import kick, measure

    rec = record(tr, task_recorder(tr.world, with_ball=True))
    if n_cycles is not None:
        rec = {k: v[:n_cycles] for k, v in rec.items()}
    mm = measure.kick(rec, jnp.asarray(ball0, jnp.float32), tr.start_time)
    cfg = cfg if cfg is not None else task_config(task_id, body_type=tr.world.body_type)
    out = {"fitness": _plain(kick.trial_fitness(cfg, kick.FITNESS[task_id], mm))}
    out.update({k: _plain(v) for k, v in mm.items()})
    out["ball_sideways_final"] = _plain(rec["ball"][-1, 1] - float(ball0[1]))  # replay only
    return out


def run_kick(world: World, skill: CompiledSkill, theta=None, *, settle: Optional[float] = None,
             seconds: Optional[float] = None, task: Optional[str] = None,
             skill_name: Optional[str] = None, push_clear: bool = True,
             fall_fails: Optional[bool] = None) -> tuple:
    """One trial of the skill's kick task in MuJoCo C: the task's start without noise,
    ``settle`` s of holding, the skill, measured over ``seconds`` s from the skill's start
    (both default to the task's). ``skill_name``: the library name (default from the
    skill); ``push_clear=False``: the nominal start, even if it touches the ball;
    ``fall_fails``: the task option (None: the task's default)."""
    name = skill_name or _library_name(skill)
    task_id = task_of_skill(name, task)
    over = {k: v for k, v in (("settle", settle), ("seconds", seconds),
                              ("fall_fails", fall_fails)) if v is not None}
    cfg = task_config(task_id, body_type=world.body_type, **over)
    _world_matches(world, cfg)
    start_kick(world, skill, theta, cfg, push_clear=push_clear)
    tr = kick_trial(world, skill, theta, cfg, np.array(world.sim.d.qpos))
    met = dict(task=task_id, settle=cfg.settle, seconds=cfg.seconds,
               start="pushed clear" if push_clear else "nominal")
    met.update(kick_metrics(tr, task_id, (cfg.ball[0], cfg.ball[1], 0.042), cfg=cfg))
    return met, tr


def _library_name(skill: CompiledSkill) -> str:
    """Library file name of a compiled skill (KICK_FAST_LEFT -> kick_fast)."""
    from . import LIBRARY_SKILLS

    for lib, names in LIBRARY_SKILLS.items():
        if skill.name in names:
            return lib
    raise KeyError(f"skill {skill.name!r} is not a library skill; pass skill_name=")

"""The sim-to-sim gap of the Booster T1: the same parameters measured in three places.

Places: ``mjx`` (our model's ``mjx=True`` variant as the T1 training tasks build it:
``envs.booster.tasks.common.world`` / ``rollout``; explicit contact pairs, 4 / 8 solver
iterations, no air), ``c`` (our model in MuJoCo C, ``envs.booster``) and ``server``
(RCSSServerMJ 0.2.1, live, its own MuJoCo 3.5; started here on loopback by
``ServerProcess``). Why: every T1 layer is learned in MJX and played on the server; these
numbers say how far a result moves on the way, and which gap a training scenario sampler
must cover.

Parameters: one set for all places, read as ``scripts/play.py`` reads them
(:func:`load_params`): the library's
``envs/skills/library/t1_{kick,getup_front,getup_back}.params`` and
``envs/walk_params/t1.txt``, each overridden by the file of the same name in
``--params DIR`` (``T1_walk.txt``, ``t1_kick.params``, ...).

Measurements (one definition each, applied to every place's per-cycle record; the state at
the end of each 20 ms cycle):

- walk (:func:`walk_measure`): stand, then request 0.3 m/s forward for ``cycles`` cycles.
  Start event: the last cycle before the request. Distance / sideways: the torso's
  displacement along / left of the heading at the start event; speed: along that heading
  over the last half; fell: ``envs.booster.tasks.common.fallen`` (the walk task's fall) in
  any cycle. Start state: the engine's standing pose, 25 cycles standing (``walk_in_c``) in
  MJX and C; on the server the robot is placed upright (joints zeroed by the server), stands
  5 cycles, then the client's walk blends in over 50 cycles and stands 25 (``WalkPolicy``).
- kick (:func:`kick_measure`): the robot stands at the skill's ballpose (stand pose; on the
  server placed, 50 cycles of stand, the ball placed at the ballpose from the torso), 10
  cycles standing, then T1_KICK_LEFT and the stand to 3 s after the skill's start. Ball
  forward / sideways: its displacement from the skill's start along the field's +x / +y
  (the ballpose's frame); standing at the end: ``envs.booster.skills.standing`` in the
  last cycle; fell: ``common.fallen`` after the skill's start. MJX and C also give the
  t1_kick task's score (``envs.booster.tasks.kick.score``: it needs the robot-ball gaps,
  which the server does not report).
- getup front / back (:func:`getup_measure`): the same fall everywhere, the one the server
  can make: the robot placed lying (torso at z 0.25 m pitched +-90 deg, every joint zero,
  at rest; the server's ``move3d``), 3 s (150 cycles) under the limp stand (gains x0.2 /
  x0.5, as ``envs.booster.skills.lie_down``), then the getup skill and, to 7 s from its
  start, the getup tasks' after-skill stand (``--getup-stand task``, the default: crouched,
  ankle feedback on the lean; ``plain``: the stand).
  Getup time: ``envs.booster.skills.getup_time`` (upright within 30 deg above 85 % of the
  stand height for 1 s), None if never; the torso's highest point; the seconds standing
  in the getup task's 6 s window from the skill's start, standing at 7 s, and the task's
  score (``envs.booster.tasks.getup.score``), all three places.

Every measurement also reports ``lost_at``: when the state went non-finite (MJX can lose
it), None if never; such cycles count as fallen. Each number comes with its ``wall_s``.

CLI: ``python -m envs.agents.rcssmj.gap [--params DIR] [--places mjx,c,server] [--json]``
prints the table (markdown) and the JSON of every number. Bad input (an unknown place, a
missing folder) is a one-line error naming it, exit status 2.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import os
import time

import numpy as np

PLACES = ("mjx", "c", "server")
MEASUREMENTS = ("walk", "kick", "getup_front", "getup_back")
ROBOT = "T1"
CYCLE = 0.02  # s
WALK_SPEED = 0.3  # m/s forward
WALK_CYCLES = 500
WALK_SETTLE = 25  # cycles standing before the request (walk_in_c's)
KICK_WHICH = "T1_KICK_LEFT"
KICK_SETTLE = 10  # cycles standing at the ballpose before the kick
KICK_SECONDS = 3.0  # s from the kick's start
LIMP_CYCLES = 150  # cycles lying under the limp stand before the getup
LIMP_SCALE = (0.2, 0.5)  # kp, kd factors of the limp stand (lie_down's)
LYING_Z = 0.25  # m: the torso's height when placed lying
GETUP_SECONDS = 7.0  # s from the getup's start: its 6 s window and 1 s of staying up
FIELD_START = (-5.0, 0.0)  # m, server: own half, clear of the centre circle and the goals
UPRIGHT_Z = 0.68  # m, server: torso height of an upright placement (joints zeroed)
TEAM = "oll"


class GapError(ValueError):
    """Bad input to the gap measurement; the text is one line naming it."""


# --- parameters ---------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Params:
    """The one parameter set every place measures."""

    walk: object  # envs.walk.WalkParams
    skills: dict  # {"kick" | "getup_front" | "getup_back": compiled skill}
    sources: dict  # {what: file it came from}
    # after a getup skill: (crouch deg, lean gain, rate gain) of
    # envs.booster.tasks.common.after_skill_targets; (0, 0, 0) is the plain stand
    getup_after: tuple = (0.0, 0.0, 0.0)


def getup_after(getup_stand: str) -> tuple:
    """(crouch deg, lean gain, rate gain) after a getup skill: ``task``, the getup tasks'
    (``T1GetupConfig``'s defaults); ``plain``, the stand (0, 0, 0)."""
    from envs.booster.tasks.getup import T1GetupConfig

    if getup_stand == "plain":
        return (0.0, 0.0, 0.0)
    if getup_stand != "task":
        raise GapError(f"--getup-stand {getup_stand!r}: known task, plain")
    d = T1GetupConfig()
    return (d.after_crouch_deg, d.after_lean_gain, d.after_rate_gain)


def load_params(params_dir: str | None = None, getup_stand: str = "task") -> Params:
    """The library defaults, each overridden by its file in ``params_dir`` if there; after a
    getup skill, ``getup_stand`` (:func:`getup_after`)."""
    from envs.agents.rcssmj import policies as P

    if params_dir is not None and not os.path.isdir(params_dir):
        raise GapError(f"--params {params_dir!r} is not a directory")
    after = getup_after(getup_stand)
    walk, src = P.walk_params(ROBOT, P._param_path(params_dir, f"{ROBOT}_walk.txt"))
    skills, sources = {}, {"walk": src}
    for name, which in (("kick", KICK_WHICH), ("getup_front", None), ("getup_back", None)):
        skills[name], sources[name] = P.load_library_skill(ROBOT, name, params_dir, which)
    sources["getup_stand"] = getup_stand
    return Params(walk, skills, sources, after)


def check_places(places) -> tuple:
    places = tuple(p.strip() for p in places if p.strip())
    bad = [p for p in places if p not in PLACES]
    if bad or not places:
        raise GapError(f"unknown place {bad[0] if bad else '(none)'!r}; known: "
                       f"{', '.join(PLACES)}")
    return places


def check_measurements(which) -> tuple:
    which = tuple(w.strip() for w in which if w.strip())
    bad = [w for w in which if w not in MEASUREMENTS] or ([] if which else ["(none)"])
    if bad:
        raise GapError(f"unknown measurement {bad[0]!r}; known: {', '.join(MEASUREMENTS)}")
    return which


# --- measurement definitions (plain arrays, one per measurement) --------------------------

def yaw_of_quat(q) -> float:
    w, x, y, z = q
    return float(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def _along(d, yaw):
    """(forward, left) components of world xy displacements ``d`` (..., 2) for ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.asarray(d, np.float64)
    return d[..., 0] * c + d[..., 1] * s, -d[..., 0] * s + d[..., 1] * c


def fell(up, torso_pos) -> np.ndarray:
    """(T,) bool: the T1 tasks' fall test (``envs.booster.tasks.common.fallen``); a state the
    physics lost (non-finite) counts as fallen, as in the walk task."""
    from envs.booster.tasks import common

    up, torso_pos = np.asarray(up), np.asarray(torso_pos)
    lost = ~np.isfinite(torso_pos).all(axis=-1) | ~np.isfinite(up)
    return np.asarray(common.fallen({"up": up, "torso_pos": torso_pos})) | lost


def lost_at(torso_pos):
    """Time (s, end of the cycle) of the first non-finite torso position; None if never."""
    bad = np.flatnonzero(~np.isfinite(np.asarray(torso_pos)).all(axis=-1))
    return float((bad[0] + 1) * CYCLE) if len(bad) else None


def walk_measure(pos, up, start_pos, start_yaw) -> dict:
    """Walk from its start event: ``pos`` (T, 3) torso and ``up`` (T,) per cycle after it."""
    pos = np.asarray(pos, np.float64)
    fwd, left = _along(pos[:, :2] - np.asarray(start_pos)[:2], start_yaw)
    h = len(pos) // 2
    return {"cycles": len(pos), "distance": float(fwd[-1]), "sideways": float(left[-1]),
            "speed_last_half": float((fwd[-1] - fwd[h - 1]) / ((len(pos) - h) * CYCLE)),
            "fell": bool(fell(up, pos).any()), "lost_at": lost_at(pos)}


def kick_measure(ball, up, torso_pos, ball0, skill_start: int) -> dict:
    """Kick: per cycle ball (T, 3), ``up``, torso; the skill started at cycle ``skill_start``
    (its index in the record), the ball at ``ball0`` then. Forward / sideways: the field's
    +x / +y, the frame of the skill's ballpose (and of the kick task's ``dist_forward``)."""
    fwd, left = np.asarray(ball)[-1, :2] - np.asarray(ball0)[:2]
    from envs.booster.skills import standing

    tr = {"up": np.asarray(up), "torso_pos": np.asarray(torso_pos)}
    return {"ball_forward": float(fwd), "ball_sideways": float(left),
            "standing_at_end": bool(standing(tr, ROBOT)[-1]),
            "fell": bool(fell(up, torso_pos)[skill_start:].any()),
            "lost_at": lost_at(np.asarray(torso_pos)[skill_start:])}


def getup_measure(up, torso_pos) -> dict:
    """Getup: ``up`` and torso per cycle from the skill's start (GETUP_SECONDS of them); the
    getup task's score (``envs.booster.tasks.getup.score`` over its window from the skill's
    start: it needs only these two, so the server has it too) and the seconds standing
    (``envs.booster.tasks.common.standing``) in that window."""
    from envs.booster.skills import getup_time
    from envs.booster.tasks import common, getup

    n = len(up)
    tr = {"t": (np.arange(n) + 1) * CYCLE, "up": np.asarray(up),
          "torso_pos": np.asarray(torso_pos)}
    z = np.asarray(torso_pos)[:, 2]
    st = common.standing({"up": tr["up"], "torso_pos": tr["torso_pos"]})
    window = round(getup.WINDOW / CYCLE)
    return {"getup_time": getup_time(tr, ROBOT), "torso_z_max": float(np.nanmax(z)),
            "up_max": float(np.nanmax(up)), "lost_at": lost_at(torso_pos),
            "task_score": float(getup.score(st, 0.0, getup.WINDOW)[0]),
            "standing_s": round(float(np.sum(st[:window])) * CYCLE, 2),
            "standing_at_end": bool(st[-1])}


# --- starts (qpos on a CSim's model: our C model or the MJX variant) ----------------------

def lying_qpos(sim, face_down: bool) -> np.ndarray:
    """The server's ``move3d`` lying: torso at (0, 0, LYING_Z) pitched +-90 deg, joints 0."""
    sim.reset()
    q = sim.d.qpos.copy()
    root = sim.m.jnt_qposadr[sim.m.body(sim.torso).jntadr[0]]
    h = (math.pi if face_down else -math.pi) / 4
    q[root:root + 7] = (0.0, 0.0, LYING_Z, math.cos(h), 0.0, math.sin(h), 0.0)
    q[sim.J.qadr] = 0.0
    return q


def kick_qpos(sim, skill) -> np.ndarray:
    """Stand pose at the skill's ballpose from the ball (envs.booster.skills)."""
    from envs.booster.skills import stand_behind_ball

    stand_behind_ball(sim, skill.tables_numpy(skill.defaults)[1])
    return sim.d.qpos.copy()


# --- MuJoCo C -----------------------------------------------------------------------------

def walk_c(P: Params, cycles: int = WALK_CYCLES) -> dict:
    from envs.booster.walk import walk_in_c

    cmds = np.tile([WALK_SPEED, 0.0, 0.0], (cycles, 1))
    out = walk_in_c(ROBOT, P.walk, cmds, settle=WALK_SETTLE)
    up = np.sqrt(np.clip(1.0 - np.sum(out["tilt"] ** 2, axis=1), 0.0, 1.0))
    return walk_measure(out["pos"], up, out["start_pos"], out["start_yaw"])


def kick_c(P: Params) -> dict:
    from envs.booster.tasks import replay

    sk = P.skills["kick"]
    r = replay.kick(theta=sk.defaults, settle=KICK_SETTLE * CYCLE, seconds=KICK_SECONDS)
    rec = r["record"]
    ball0 = rec["ball"][KICK_SETTLE - 1]  # at the skill's start
    out = kick_measure(rec["ball"], rec["up"], rec["torso_pos"], ball0, KICK_SETTLE)
    return {**out, "task_score": r["fitness"], "start_gap": float(r["start_gap"])}


def getup_c(P: Params, face_down: bool) -> dict:
    from envs.booster.model import build_model
    from envs.booster.servo import stand_command
    from envs.booster.sim import CSim
    from envs.booster.skills import run_skill, skill_targets
    from envs.booster.tasks.common import after_skill_command_c

    sk = P.skills["getup_front" if face_down else "getup_back"]
    sim = CSim(build_model(ROBOT), ROBOT)
    sim.reset(lying_qpos(sim, face_down))
    base = stand_command(ROBOT)
    sim.run(LIMP_CYCLES * CYCLE, base.replace(kp=base.kp * LIMP_SCALE[0],
                                              kd=base.kd * LIMP_SCALE[1]))
    n = len(skill_targets(sk, None, sim.q)[0])
    tr = run_skill(sim, sk, hold=GETUP_SECONDS - n * CYCLE,
                   after=lambda sim: after_skill_command_c(sim, *P.getup_after))
    return getup_measure(tr["up"], tr["torso_pos"])


# --- MJX (the T1 tasks' world and rollout) ------------------------------------------------

def _mjx_skill_trial(with_ball: bool, sk, start, n_pre: int, pre_scale, n_cycles: int,
                     physics=None, after=(0.0, 0.0, 0.0)):
    """One MJX trial of the T1 tasks' kind: ``n_pre`` cycles of the stand pose with the gains
    times ``pre_scale``, then the skill from the joint angles of that moment (the tasks'
    ``skill_command``), then the stand (``after``: crouch deg, lean and rate gains of
    ``common.after_skill_targets``, as the getup tasks); ``start(sim)`` gives the first qpos
    on the MJX variant's MjModel; ``physics``: the tasks' physics options (None: theirs).
    Returns the record (numpy; entry i = the end of cycle i) and the first qpos."""
    import jax
    import jax.numpy as jnp

    from envs.booster.servo import MotorCommand
    from envs.booster.sim import CSim
    from envs.booster.tasks import common
    from envs.skills import engine

    m, mx = common.world(with_ball, physics)
    L = common.Layout.of(m)
    gap = common.BallGap.of(m) if with_ball else None
    kp, kd = common.stand_gains()
    stand = jnp.asarray(L.stand_q[L.J.qadr], jnp.float32)
    a, b = pre_scale

    def policy(obs, ps):
        cyc, st, theta = ps
        st = jax.tree.map(lambda x, y: jnp.where(cyc == n_pre, x, y),
                          engine.init(sk, theta, obs.q), st)
        active = (cyc >= n_pre) & ~st.done
        new, tgt, scl = engine.step(st)
        st = jax.tree.map(lambda x, y: jnp.where(active, x, y), new, st)
        pre = cyc < n_pre
        q_after = common.after_skill_targets(stand, *after, obs.torso_mat, obs.gyro[1], jnp)
        hold = MotorCommand(q=jnp.where(pre, stand, q_after), kp=jnp.where(pre, a, 1.0) * kp,
                            kd=jnp.where(pre, b, 1.0) * kd)
        cmd = jax.tree.map(lambda x, y: jnp.where(active, x, y),
                           common.skill_command(tgt, scl, obs.q, kp, kd), hold)
        return cmd, (cyc + 1, st, theta)

    def record(d, obs, ps):
        r = common.body_record(obs)
        if gap is not None:
            r.update(ball=obs.ball, ball_vel=obs.ball_vel,
                     ball_gap=gap(d.geom_xpos, d.geom_xmat, obs.ball))
        return r

    @jax.jit
    def run(q0, theta):
        ps = (jnp.int32(0), engine.init(sk, theta, stand), theta)
        return common.rollout(mx, L, common.forward(mx, q0), policy, ps, n_cycles, record)[0]

    q0 = start(CSim(m, ROBOT))
    rec = run(jnp.asarray(q0, jnp.float32), jnp.asarray(sk.defaults, jnp.float32))
    return {k: np.asarray(v, np.float64) for k, v in rec.items()}, q0


def walk_mjx(P: Params, cycles: int = WALK_CYCLES, physics=None) -> dict:
    rec = walk_mjx_record(P, cycles, physics)
    s = WALK_SETTLE
    return walk_measure(rec["torso_pos"][s:], rec["up"][s:], rec["torso_pos"][s - 1],
                        rec["yaw"][s - 1])


def walk_mjx_record(P: Params, cycles: int = WALK_CYCLES, physics=None) -> dict:
    """The MJX walk's record (``up``, ``torso_pos``, ``yaw``; settle cycles included)."""
    import jax
    import jax.numpy as jnp

    from envs.booster.servo import MotorCommand
    from envs.booster.sim import CSim
    from envs.booster.tasks import common
    from envs.booster.tasks.walk import walk_engine
    from envs.booster.walk import engine_stand_qpos, walk_gains
    from envs.walk import WalkSensors

    m, mx = common.world(False, physics)
    L = common.Layout.of(m)
    eng = walk_engine()
    kp, kd = (jnp.asarray(g, jnp.float32) for g in walk_gains(ROBOT))
    go = jnp.array([WALK_SPEED, 0.0, 0.0], jnp.float32)

    def policy(obs, ps):
        cyc, ws, params = ps
        req = jnp.where(cyc >= WALK_SETTLE, go, 0.0)
        ws, tgt = eng.step(params, ws, req, WalkSensors(q=obs.q, gyro=obs.gyro,
                                                        accel=obs.accel))
        return MotorCommand(q=tgt, kp=kp, kd=kd), (cyc + 1, ws, params)

    def record(d, obs, ps):
        R = obs.torso_mat
        return dict(common.body_record(obs), yaw=jnp.arctan2(R[1, 0], R[0, 0]))

    @jax.jit
    def run(q0, params):
        ps = (jnp.int32(0), eng.init(), params)
        return common.rollout(mx, L, common.forward(mx, q0), policy, ps,
                              WALK_SETTLE + cycles, record)[0]

    q0 = engine_stand_qpos(CSim(m, ROBOT), eng, P.walk)
    return {k: np.asarray(v, np.float64) for k, v in
            run(jnp.asarray(q0, jnp.float32), P.walk).items()}


def kick_mjx(P: Params, physics=None) -> dict:
    from envs.booster.tasks import common, kick

    physics = {**kick.T1KickConfig.PHYSICS_DEFAULTS, **dict(physics or {})}  # the task's own
    sk = P.skills["kick"]
    n = KICK_SETTLE + round(KICK_SECONDS / CYCLE)
    rec, q0 = _mjx_skill_trial(True, sk, lambda sim: kick_qpos(sim, sk), KICK_SETTLE,
                               (1.0, 1.0), n, physics)
    m, _ = common.world(True, physics)
    L, radius = common.Layout.of(m), common.BallGap.of(m).radius
    placed = q0[L.ball_q:L.ball_q + 3]
    f, _ = kick.score({k: rec[k].astype(np.float32) for k in rec}, placed,
                      KICK_SETTLE * CYCLE, radius, kick.T1KickConfig().fall_penalty)
    out = kick_measure(rec["ball"], rec["up"], rec["torso_pos"], rec["ball"][KICK_SETTLE - 1],
                       KICK_SETTLE)
    return {**out, "task_score": float(f)}


def getup_mjx(P: Params, face_down: bool, physics=None) -> dict:
    from envs.booster.tasks.getup import T1GetupConfig

    sk = P.skills["getup_front" if face_down else "getup_back"]
    physics = {**T1GetupConfig.PHYSICS_DEFAULTS, **dict(physics or {})}  # the task's own
    n = LIMP_CYCLES + round(GETUP_SECONDS / CYCLE)
    rec, _ = _mjx_skill_trial(False, sk, lambda sim: lying_qpos(sim, face_down), LIMP_CYCLES,
                              LIMP_SCALE, n, physics, after=P.getup_after)
    up, pos = rec["up"][LIMP_CYCLES:], rec["torso_pos"][LIMP_CYCLES:]
    return getup_measure(up, pos)


# --- the server (live, RCSSServerMJ 0.2.1 on loopback) ------------------------------------

def server_exe(venv: str | None = None) -> str:
    """The server's executable in its own venv (``$RCSSMJ_VENV`` or a user cache folder),
    built on first use (``ensure_server_venv``: never the project's environment)."""
    from envs.agents.rcssmj.server import ensure_server_venv

    venv = venv or os.environ.get("RCSSMJ_VENV") or os.path.join(
        os.path.expanduser("~"), ".cache", "oll-rcssmj", "rcsssmj-0.2.1-venv")
    return ensure_server_venv(venv)


def _trace(agent, policy, cycles: int):
    """(torso pos (T, 3), up_z (T,), torso quat (T, 4)) over ``cycles`` cycles."""
    rows = []
    agent.run(policy, cycles=cycles, on_cycle=lambda k, p: rows.append(
        (p.torso_pos, p.up_z, p.torso_quat)))
    return tuple(np.array([r[i] for r in rows], np.float64) for i in range(3))


def walk_server(agent, mon, walk, stand, cycles: int = WALK_CYCLES) -> dict:
    mon.move_agent(1, TEAM, *FIELD_START, UPRIGHT_Z)
    _trace(agent, stand, 5)
    walk.reset()
    pre = walk.ramp + walk.settle
    pos, up, quat = _trace(agent, walk, pre + cycles)
    return walk_measure(pos[pre:], up[pre:], pos[pre - 1], yaw_of_quat(quat[pre - 1]))


def kick_server(agent, mon, kick, stand) -> dict:
    ox, oy, oyaw = (float(v) for v in kick.skill.tables_numpy(kick.theta)[1])
    mon.move_agent(1, TEAM, -8.0 + ox, oy, UPRIGHT_Z, yaw=oyaw)
    _trace(agent, stand, 50)
    tx, ty, _ = agent.last.torso_pos
    mon.place_ball(tx - ox, ty - oy, 0.11)  # the ballpose from where the robot stands
    _trace(agent, stand, KICK_SETTLE)
    b0 = mon.wait_for(lambda s: s.ball and abs(s.ball.pos[0] - (tx - ox)) < 0.02
                      and abs(s.ball.pos[1] - (ty - oy)) < 0.02, timeout=5).ball.pos
    kick.reset()
    pos, up, _ = _trace(agent, kick, round(KICK_SECONDS / CYCLE))
    time.sleep(0.5)  # sequential: the world waits for our next command; the stream catches up
    b1 = mon.state.ball.pos
    return kick_measure(np.array([b1]), up, pos, b0, 0)


def getup_server(agent, mon, getup, limp, face_down: bool) -> dict:
    h = (math.pi if face_down else -math.pi) / 4
    mon.move_agent(1, TEAM, *FIELD_START, LYING_Z, quat=(math.cos(h), 0.0, math.sin(h), 0.0))
    _trace(agent, limp, LIMP_CYCLES)
    getup.reset()
    pos, up, _ = _trace(agent, getup, round(GETUP_SECONDS / CYCLE))
    return getup_measure(up, pos)


def measure_server(P: Params, which=MEASUREMENTS, walk_cycles: int = WALK_CYCLES,
                   exe: str | None = None) -> dict:
    """Every measurement in ``which`` on one fresh ``--sequential`` server."""
    from envs.agents.rcssmj import AgentClient, JointCommand, MonitorClient, robot_spec
    from envs.agents.rcssmj.policies import (
        AfterGetupStand,
        HoldPose,
        SkillPolicy,
        WalkPolicy,
        stand_policy,
    )
    from envs.agents.rcssmj.server import ServerProcess

    robot = robot_spec(ROBOT)
    exe = exe or server_exe()
    stand = stand_policy(robot)  # every policy built (jit-compiled) before connecting
    limp = HoldPose({a: JointCommand(robot.stand[a], robot.kp[a] * LIMP_SCALE[0],
                                     robot.kd[a] * LIMP_SCALE[1]) for a in robot.actuators},
                    "limp stand")
    walk = WalkPolicy(robot, P.walk, (WALK_SPEED, 0.0, 0.0), source=P.sources["walk"])
    after = AfterGetupStand(robot, stand, *P.getup_after)
    skills = {k: SkillPolicy(robot, P.skills[k], source=P.sources[k],
                             after=after if k.startswith("getup") else stand)
              for k in MEASUREMENTS[1:] if k in which}
    out = {}
    with ServerProcess(exe, mode="--sequential") as srv, \
            MonitorClient(srv.host, srv.mport) as mon, \
            AgentClient(robot, srv.host, srv.aport, team=TEAM, unum=1) as agent:
        agent.wait_first_perception()
        for name in which:
            t0 = time.perf_counter()
            if name == "walk":
                r = walk_server(agent, mon, walk, stand, walk_cycles)
            elif name == "kick":
                r = kick_server(agent, mon, skills["kick"], stand)
            else:
                r = getup_server(agent, mon, skills[name], limp, name == "getup_front")
            out[name] = {**r, "wall_s": round(time.perf_counter() - t0, 1)}
        if not srv.alive():
            raise RuntimeError(f"rcssservermj died: {srv.log(3)}")
    return out


# --- all places ---------------------------------------------------------------------------

def measure(place: str, P: Params, which=MEASUREMENTS, walk_cycles: int = WALK_CYCLES,
            physics=None) -> dict:
    """{measurement: its numbers (and wall_s)} at ``place``; ``physics``: MJX physics
    options (``envs.booster.tasks.common.resolve_physics``; None: the tasks' own)."""
    (place,), which = check_places([place]), check_measurements(which)
    if place == "server":
        return measure_server(P, which, walk_cycles)
    if place == "c":
        walk, kick, getup = walk_c, kick_c, getup_c
    else:
        kw = {"physics": physics}
        walk, kick, getup = (functools.partial(f, **kw) for f in (walk_mjx, kick_mjx, getup_mjx))
    out = {}
    for name in which:
        t0 = time.perf_counter()
        r = (walk(P, walk_cycles) if name == "walk" else kick(P) if name == "kick"
             else getup(P, name == "getup_front"))
        out[name] = {**r, "wall_s": round(time.perf_counter() - t0, 1)}
    return out


ROWS = (  # (label, measurement, key)
    ("walk: distance along the start heading (m)", "walk", "distance"),
    ("walk: sideways (m, left +)", "walk", "sideways"),
    ("walk: speed over the last half (m/s)", "walk", "speed_last_half"),
    ("walk: fell", "walk", "fell"),
    ("walk: state lost (non-finite) at (s)", "walk", "lost_at"),
    ("kick: ball forward at 3 s (m)", "kick", "ball_forward"),
    ("kick: ball sideways at 3 s (m, left +)", "kick", "ball_sideways"),
    ("kick: robot standing at the end", "kick", "standing_at_end"),
    ("kick: fell after the skill's start", "kick", "fell"),
    ("kick: state lost (non-finite) at (s from the skill's start)", "kick", "lost_at"),
    ("kick: t1_kick task score", "kick", "task_score"),
    ("getup front: getup time (s)", "getup_front", "getup_time"),
    ("getup front: torso z max (m)", "getup_front", "torso_z_max"),
    ("getup front: state lost (non-finite) at (s from the skill's start)", "getup_front",
     "lost_at"),
    ("getup front: standing in the task's 6 s window (s)", "getup_front", "standing_s"),
    ("getup front: standing at 7 s", "getup_front", "standing_at_end"),
    ("getup front: t1_getup_front task score", "getup_front", "task_score"),
    ("getup back: getup time (s)", "getup_back", "getup_time"),
    ("getup back: torso z max (m)", "getup_back", "torso_z_max"),
    ("getup back: state lost (non-finite) at (s from the skill's start)", "getup_back",
     "lost_at"),
    ("getup back: standing in the task's 6 s window (s)", "getup_back", "standing_s"),
    ("getup back: standing at 7 s", "getup_back", "standing_at_end"),
    ("getup back: t1_getup_back task score", "getup_back", "task_score"),
)
TITLES = {"mjx": "MJX (ours)", "c": "MuJoCo C (ours)", "server": "RCSSServerMJ 0.2.1"}


def _cell(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def table(results: dict) -> str:
    """Markdown: one row per number, one column per place measured."""
    places = list(results)
    lines = ["| measurement | " + " | ".join(TITLES[p] for p in places) + " |",
             "|---|" + "---|" * len(places)]
    for label, what, key in ROWS:
        if not any(what in results[p] for p in places):
            continue
        cells = [_cell(results[p][what].get(key)) if key in results[p].get(what, {})
                 else "n/a" for p in places]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def parser():
    import argparse

    p = argparse.ArgumentParser(
        prog="python -m envs.agents.rcssmj.gap",
        description="The T1's walk, kick and getups measured with one parameter set in MJX, "
                    "MuJoCo C and RCSSServerMJ 0.2.1 (started here on loopback).")
    p.add_argument("--params", default=None, help="folder of parameter files as scripts/"
                   "play.py takes (T1_walk.txt, t1_kick.params, t1_getup_front.params, "
                   "t1_getup_back.params; each optional: missing -> the library's)")
    p.add_argument("--places", default=",".join(PLACES), help="comma-separated: mjx,c,server")
    p.add_argument("--only", default=",".join(MEASUREMENTS),
                   help=f"comma-separated measurements ({','.join(MEASUREMENTS)})")
    p.add_argument("--walk-cycles", type=int, default=WALK_CYCLES)
    p.add_argument("--mjx-physics", default=None, metavar="JSON",
                   help='MJX physics options over the tasks\' own, e.g. \'{"iterations": 20}\'')
    p.add_argument("--getup-stand", default="task", choices=("task", "plain"),
                   help="after a getup skill: 'task', the getup tasks' crouched stand with "
                        "ankle feedback; 'plain', the stand (default task)")
    p.add_argument("--json", action="store_true", help="also print every number as JSON")
    return p


def _physics_arg(text):
    import json

    if text is None:
        return None
    try:
        physics = json.loads(text)
    except json.JSONDecodeError as e:
        raise GapError(f"--mjx-physics {text!r} is not JSON ({e.msg})") from None
    if not isinstance(physics, dict):
        raise GapError(f"--mjx-physics {text!r} is not a JSON object")
    from envs.booster.tasks import common

    common.resolve_physics(physics)  # an unknown option: a ValueError naming the known ones
    return physics


def main(argv=None) -> int:
    import json
    import sys

    args = parser().parse_args(argv)
    try:
        places = check_places(args.places.split(","))
        which = check_measurements(args.only.split(","))
        if args.walk_cycles < 2:
            raise GapError(f"--walk-cycles must be >= 2, got {args.walk_cycles}")
        physics = _physics_arg(args.mjx_physics)
        P = load_params(args.params, args.getup_stand)
        if "mjx" in places:
            import jax

            jax.config.update("jax_compilation_cache_dir", os.environ.get(
                "JAX_COMPILATION_CACHE_DIR", os.path.expanduser("~/.cache/oll/jax")))
        results = {p: measure(p, P, which, args.walk_cycles, physics) for p in places}
    except (ValueError, OSError, RuntimeError, ConnectionError) as e:
        print(f"gap: error: {' '.join(str(e).split()) or type(e).__name__}", file=sys.stderr)
        return 2
    print(f"parameters: {json.dumps(P.sources)}")
    if physics:
        print(f"MJX physics options: {json.dumps(physics)}")
    print(table(results))
    if args.json:
        print(json.dumps({"params": P.sources, "mjx_physics": physics, "results": results}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

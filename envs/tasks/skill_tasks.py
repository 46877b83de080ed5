"""The layer-1/2/3 primitive training tasks of the OLL article's Appendix A.

GetUp_Front/Back_Primitive: start lying after a forced fall (a push from standing, varied per
pool entry), run the getup skill, score minus the time not standing over 4 s.
KickOff_Touch / KickOff_Kick / Kick_Fast / Kick_Long / Kick_High / Kick_Low_Primitive: stand
behind a motionless ball at the skill's learned (x, y[, theta]) offset plus beam noise, run
the kick, score it by the article's formula (``envs.tasks.fitness``).

Start poses come from a small pool of states settled once in MuJoCo C when the task is built
(pushed falls of different strengths; a settled stand), then moved rigidly per scenario with
the server's beam noise (+-0.05 m, +-10 deg) and a little joint noise, all from the key.
"""
from __future__ import annotations

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from envs.tasks import common, fitness as F, measure
from envs.rollout import CYCLE
from oll.tasks import Task, register

GETUP_SECONDS = 4.0


def _skill(name, body_type):
    """A library skill by name, or a CompiledSkill given directly (tests, experiments)."""
    if not isinstance(name, str):
        return name
    from envs.skills.compiler import load_skill

    return load_skill(name, body_type)


def _pool_getup(m, body_type, face_down, n):
    """``n`` settled lying states (MuJoCo C): pushed falls of several strengths, topped up
    with placed-lying starts; every entry is checked to be fallen on the right side."""
    from envs.nao.sim import CSim
    from envs.skills import fall as FL, sim as S

    w = S.World(body_type, m, CSim(m))
    L = w.sim.L
    r = int(L.root_qadr.reshape(-1)[0])
    out = []

    def keep():
        q = np.array(w.sim.d.qpos)
        quat, z = q[r + 3:r + 7], q[r + 2]
        if FL.fallen(quat, z) and FL.getup_choice(quat) == (FL.GETUP_FRONT if face_down
                                                             else FL.GETUP_BACK):
            out.append(q)

    for speed in np.linspace(3.0, 6.0, n):
        S.start_pushed(w, face_down, speed=float(speed))
        keep()
    for i in range(n):
        if len(out) >= n:
            break
        S.start_lying(w, face_down, yaw=0.0, settle=0.5 + 0.1 * i)
        keep()
    if not out:
        raise RuntimeError("could not make a fallen start state")
    return np.stack(out[:n])


def _pool_stand(m, body_type, seconds=1.0):
    """A robot standing settled in its stand pose at the origin, heading +x (MuJoCo C)."""
    from envs.nao import stand_pose
    from envs.nao.sim import CSim

    sim = CSim(m)
    pose = stand_pose(body_type)
    sim.beam(np.zeros((1, 3)), joint_q=pose[None], ball=np.array([8.0, 8.0, 0.042]))
    for _ in range(int(round(seconds / CYCLE))):
        sim.step(pose)
    return np.array(sim.d.qpos)[None]


def _mjx():
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        from mujoco import mjx
    return mjx


def _start_data(mx, qpos):
    mjx = _mjx()
    d = mjx.make_data(mx)
    d = d.replace(qpos=qpos, qvel=jnp.zeros_like(d.qvel))
    return mjx.forward(mx, d)


@register("getup_front_primitive")
def getup_front(curriculum, layer, **kw):
    return make_getup(curriculum, layer, face_down=True, **kw)


@register("getup_back_primitive")
def getup_back(curriculum, layer, **kw):
    return make_getup(curriculum, layer, face_down=False, **kw)


def make_getup(curriculum, layer, face_down, body_type=0, block=None, seconds=GETUP_SECONDS,
               pool=8, joint_noise_deg=2.0, skill=None, physics=None):
    """Getup primitive: -time not standing over ``seconds`` after a forced fall."""
    sk = _skill(skill or ("getup_front" if face_down else "getup_back"), body_type)
    name = skill if isinstance(skill, str) else ("getup_front" if face_down else "getup_back")
    block = block or name
    reg = curriculum.registry
    sl = reg.block_slice(block)
    if sl.stop - sl.start != sk.n_params:
        raise ValueError(f"block {block!r} has {sl.stop - sl.start} parameters, skill {name!r} "
                         f"{sk.n_params}")
    m, mx = common.world(body_type, 1, False, physics)
    from envs.nao.layout import layout

    L = layout(m)
    root, qadr = int(L.root_qadr[0]), jnp.asarray(L.qadr[0])
    pool_q = jnp.asarray(_pool_getup(m, body_type, face_down, pool), jnp.float32)
    n_cycles = int(round(seconds / CYCLE))
    noise = math.radians(joint_noise_deg)

    def start(theta, key):
        k1, k2, k3, k4 = jax.random.split(key, 4)
        q = pool_q[jax.random.randint(k1, (), 0, pool_q.shape[0])]
        xy = jax.random.uniform(k2, (2,), minval=-0.05, maxval=0.05)
        q = common.place_robot(q, root, xy, jax.random.uniform(k3, (), minval=-math.pi,
                                                               maxval=math.pi))
        q = q.at[qadr].add(noise * jax.random.normal(k4, qadr.shape))
        d = _start_data(mx, q)
        q0 = d.qpos[qadr]
        st = common.engine.init(sk, theta[sl], q0, body_type=body_type)
        return d, common.SkillPolicyState(st, jnp.float32(0.0), q0)

    def score(rec, theta):
        tns = measure.time_not_standing(rec["standing"])
        return F.getup(tns), {"time_not_standing": tns,
                              "standing_at_end": rec["standing"][-1].astype(jnp.float32)}

    rec = common.Recorder(None, -1)
    ev = common.make_evaluator(mx, n_cycles, start, score, rec, layer.budget.scenarios)
    return Task(layer.task, ev, layer.budget.scenarios,
                {"skill": name, "body_type": body_type, "seconds": seconds})


KICKS = {
    # task: (skill file, fitness, seconds after the skill starts, ball spot)
    "kickoff_touch_primitive": ("kickoff_touch", "touch", 3.0, (0.0, 0.0)),
    "kickoff_kick_primitive": ("kickoff_kick", "kickoff", 8.0, (0.0, 0.0)),
    "kick_fast_primitive": ("kick_fast", "fast", 3.0, (0.0, 0.0)),
    "kick_long_primitive": ("kick_long", "long", 5.0, (0.0, 0.0)),
    "kick_high_primitive": ("kick_long", "high", 5.0, (0.0, 0.0)),
    "kick_low_primitive": ("kick_long", "low", 5.0, (0.0, 0.0)),
}
_DEFAULT_BLOCK = {"kick_high_primitive": "kick_high", "kick_low_primitive": "kick_low"}


def kick_fitness(kind, m):
    """Fitness of one kick trial from its measurements ``m`` (``measure.kick``)."""
    if kind == "touch":
        return F.kickoff_touch(m["fell"], m["n_touches"], m["ball_travel"])
    if kind == "kickoff":
        return F.kickoff_kick(m["kicked"], m["in_goal"], m["dist_forward"], m["dist_in_air"])
    if kind == "fast":
        return F.kick_fast(m["kicked"], m["fell"], m["dist_forward"], m["kick_time"])
    if kind == "long":
        return F.kick_long(m["kicked"], m["dist_forward"], m["kick_time"])
    if kind == "high":
        return F.kick_high(m["kicked"], m["dist_in_air"], m["kick_time"])
    if kind == "low":
        return F.kick_low(m["kicked"], m["above_goal"], m["dist_forward"], m["kick_time"])
    raise ValueError(f"unknown kick fitness {kind!r}")


def make_kick(curriculum, layer, task, body_type=0, block=None, pos_block=None, seconds=None,
              settle=0.2, joint_noise_deg=1.0, beam_noise=True, skill=None, physics=None):
    """A kick primitive task: stand behind the ball at the learned offset, kick, score."""
    skill_name, kind, default_seconds, spot = KICKS[task]
    block = block or _DEFAULT_BLOCK.get(task, skill_name)
    pos_block = pos_block or f"{block}_pos"
    sk = _skill(skill if skill is not None else skill_name, body_type)
    reg = curriculum.registry
    sl, psl = reg.block_slice(block), reg.block_slice(pos_block)
    n_theta = (sl.stop - sl.start) + (psl.stop - psl.start)
    if n_theta != sk.n_params:
        raise ValueError(f"blocks {block!r}+{pos_block!r} have {n_theta} parameters, skill "
                         f"{skill_name!r} {sk.n_params}")
    m, mx = common.world(body_type, 1, True, physics)
    from envs.nao.layout import layout

    L = layout(m)
    root, qadr = int(L.root_qadr[0]), jnp.asarray(L.qadr[0])
    bq = int(L.ball_qadr)
    pool_q = jnp.asarray(_pool_stand(m, body_type), jnp.float32)
    seconds = default_seconds if seconds is None else seconds
    n_cycles = int(round((settle + seconds) / CYCLE))
    ball0 = jnp.array([spot[0], spot[1], 0.042])
    xy_noise = common.BEAM_XY_NOISE if beam_noise else 0.0
    yaw_noise = common.BEAM_YAW_NOISE if beam_noise else 0.0
    jn = math.radians(joint_noise_deg)

    def skill_theta(theta):
        return jnp.concatenate([theta[sl], theta[psl]])

    def start(theta, key):
        k1, k2, k3 = jax.random.split(key, 3)
        th = skill_theta(theta)
        off = sk.ball_offset(th)  # x, y (m), theta (rad) of the robot relative to the ball
        off = jnp.concatenate([off, jnp.zeros(3 - off.shape[0])]) if off.shape[0] < 3 else off
        xy = ball0[:2] + off[:2] + jax.random.uniform(k1, (2,), minval=-xy_noise,
                                                      maxval=xy_noise)
        yaw = off[2] + jax.random.uniform(k2, (), minval=-yaw_noise, maxval=yaw_noise)
        q = common.place_robot(pool_q[0], root, xy, yaw)
        q = q.at[qadr].add(jn * jax.random.normal(k3, qadr.shape))
        q = q.at[bq:bq + 3].set(ball0).at[bq + 3:bq + 7].set(jnp.array([1.0, 0, 0, 0]))
        d = _start_data(mx, q)
        q0 = d.qpos[qadr]
        st = common.engine.init(sk, th, q0, body_type=body_type)
        return d, common.SkillPolicyState(st, jnp.float32(settle), q0)

    def score(rec, theta):
        mm = measure.kick(rec, ball0, settle)
        return kick_fitness(kind, mm), {k: jnp.asarray(v, jnp.float32) for k, v in mm.items()}

    rec = common.Recorder(common.BallGap.of(m), bq)
    ev = common.make_evaluator(mx, n_cycles, start, score, rec, layer.budget.scenarios)
    return Task(task, ev, layer.budget.scenarios,
                {"skill": skill_name, "body_type": body_type, "seconds": seconds})


for _task in KICKS:
    register(_task)(functools.partial(make_kick, task=_task))

"""The T1's kick primitive, t1_kick (the OLL article's Kick_*_Primitive on the Booster T1).

Trial: the ball rests at (1, 0) (``envs.booster.model.BuildOptions.ball_pos``); the robot
stands in its stand pose, soles on the floor, with its torso at the skill's ballpose from
the ball (``x_offset``, ``y_offset``: learned, block ``t1_kick_pos``) plus
+-``xy_noise`` m and +-``yaw_noise_deg``, joints noised by ``joint_noise_deg``, then moved
straight back (along its heading) until every collider is at least ``clearance`` (1.5 cm)
from the ball (``sample_start``; tests/test_t1_curriculum.py checks the gap in MuJoCo C).
It stands for ``settle`` s (stand gains), runs the kick (stand gains, controller scales
folded into the targets as ``envs.booster.skills.command``), then holds the stand pose; the
trial lasts ``seconds`` s from the kick's start.

Fitness (:func:`score`, shared with the MuJoCo C replay ``envs.booster.tasks.replay.kick``):
the Nao's kick measurement ``envs.tasks.measure.kick`` of the T1 record (touches from the
collider-ball gap, ``kicked`` = a touch after the skill's start, a travel above 0.1 m, not
backward, and no gap under 1 cm at or before the start) and Kick_Long_Primitive's formula
(``envs.tasks.fitness.kick_long``: the ball's forward travel minus the kick time past 2 s;
``FAILURE`` (-1) when not kicked), minus ``fall_penalty`` when the robot fell after the
kick started (``common.fallen``: torso tilted past 60 deg or below half its stand height).

The null policy holds the stand pose throughout: the ball stays, so it scores ``FAILURE``.
"""
from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import jax
import jax.numpy as jnp

from envs.booster import skills as CS
from envs.booster.servo import MotorCommand
from envs.booster.tasks import common
from envs.tasks import fitness, measure
from oll import tasks

FAILURE = -1.0


def score(rec, ball0, skill_start, radius: float, fall_penalty: float):
    """(fitness, measurements) of one kick trial from its record (``ball``, ``ball_vel``,
    ``ball_gap``, ``up``, ``torso_pos`` over the trial's cycles), the ball's rest position
    ``ball0`` and the skill's start (s): ``envs.tasks.measure.kick`` and
    ``envs.tasks.fitness.kick_long`` minus ``fall_penalty`` for a fall. Pure ``jnp``: MJX
    trials and MuJoCo C traces alike."""
    m = measure.kick(dict(rec, fallen=common.fallen(rec)), ball0, skill_start, radius)
    f = fitness.kick_long(m["kicked"], m["dist_forward"], m["kick_time"])
    f = f - fall_penalty * (m["kicked"] & m["fell"])
    # a ball the physics lost (non-finite: a candidate that tore the model apart) is a miss
    return jnp.where(jnp.isfinite(f), f, FAILURE), m


@dataclasses.dataclass(frozen=True)
class T1KickConfig(common.T1TaskConfig):
    # the server's air (MuJoCo's inertia-model fluid forces, density 1.2): without it the
    # kicked ball rolls 28-46 % further in 3 s (6-10 m/s), and the library kick sent it 11.9 m
    # in MJX against 9.3 m in MuJoCo C; with it 9.2 m (docs/league.md, the gap table).
    # Self-collision: the kicking leg brushes the standing one; without it the ball went
    # 0.07 m sideways in MJX against C's 1.38 m, with it 1.19 m (the same table); the 48
    # deepest contacts kept, as in the getups
    PHYSICS_DEFAULTS: ClassVar[dict] = {"fluid": True, "self_collision": True,
                                        "mjx_max_contacts": 48}
    skill: str = "t1_kick"
    block: str = ""  # registry block of the keyframe parameters ("" = the skill's name)
    pos_block: str = ""  # of the ballpose offsets ("" = block + "_pos")
    seconds: float = 3.0  # s from the kick's start
    settle: float = 0.2  # s standing before the kick
    xy_noise: float = 0.02  # m, uniform +-
    yaw_noise_deg: float = 5.0  # uniform +-
    joint_noise_deg: float = 1.0  # Gaussian sigma
    clearance: float = 0.015  # m, every start's least collider-ball gap
    fall_penalty: float = 1.0  # m of forward travel

    def resolve(self):
        least = max(measure.START_CLEARANCE, CS.CLEARANCE)
        if self.clearance < least:
            raise ValueError(f"clearance {self.clearance} is below {least} m (a closer start "
                             "voids the trial)")
        if self.settle <= 0 or self.seconds <= 0:
            raise ValueError(f"settle and seconds must be > 0, got {self.settle}, "
                             f"{self.seconds}")
        block = self.block or self.skill
        return dataclasses.replace(super().resolve(), block=block,
                                   pos_block=self.pos_block or f"{block}_pos")

    def skill_blocks(self) -> dict:
        block = self.block or self.skill
        return {block: self.skill, self.pos_block or f"{block}_pos": self.skill}


def build_kick(curriculum, layer, cfg: T1KickConfig):
    from envs.booster.model import BuildOptions
    from envs.skills import engine
    from envs.skills.compiler import load_skill

    sk = load_skill(cfg.skill, robot=common.ROBOT)
    sl = common.check_block(curriculum, cfg.block, sk.n_pose_params, f"skill {cfg.skill!r}")
    psl = common.check_block(curriculum, cfg.pos_block, sk.n_offsets,
                             f"skill {cfg.skill!r} offsets")
    m, mx = common.world(True, cfg.physics)
    L = common.Layout.of(m)
    gap = common.BallGap.of(m)
    kp, kd = common.stand_gains()
    stand_q = jnp.asarray(L.stand_q, jnp.float32)
    stand = stand_q[L.J.qadr]
    ball0 = jnp.array([*BuildOptions().ball_pos, gap.radius])
    n_settle = round(cfg.settle / common.CYCLE)
    n_cycles = n_settle + round(cfg.seconds / common.CYCLE)
    jn, yn = math.radians(cfg.joint_noise_deg), math.radians(cfg.yaw_noise_deg)

    def skill_theta(theta):
        return jnp.concatenate([theta[sl], theta[psl]])

    def gap_at(q):
        from mujoco import mjx

        d = mjx.kinematics(mx, mjx.make_data(mx).replace(qpos=q))
        return gap(d.geom_xpos, d.geom_xmat, q[L.ball_q:L.ball_q + 3])

    def sample_start(theta, key):
        """(qpos, gap to the ball) of one scenario's start."""
        off = sk.ball_offset(skill_theta(theta))
        k = jax.random.split(key, 3)
        dxy = jax.random.uniform(k[0], (2,), minval=-cfg.xy_noise, maxval=cfg.xy_noise)
        yaw = jax.random.uniform(k[1], (), minval=-yn, maxval=yn)
        q = common.place(stand_q, L, ball0[:2] + off[:2] + dxy, yaw)
        q = q.at[L.J.qadr].add(jn * jax.random.normal(k[2], stand.shape))
        q = q.at[L.ball_q:L.ball_q + 3].set(ball0).at[L.ball_q + 3:L.ball_q + 7].set(
            jnp.array([1.0, 0.0, 0.0, 0.0]))
        back = -jnp.array([jnp.cos(yaw), jnp.sin(yaw)])

        def push(_, q):  # move back by the shortfall (plus 2 mm) until clear
            short = jnp.maximum(cfg.clearance - gap_at(q), 0.0)
            step = jnp.where(short > 0, short + 0.002, 0.0)
            return q.at[L.root_q:L.root_q + 2].add(step * back)

        q = jax.lax.fori_loop(0, 4, push, q)
        return q, gap_at(q)

    def policy(obs, ps):
        cyc, st = ps["cycle"], ps["skill"]
        begin = cyc == n_settle
        fresh = engine.init(sk, ps["theta"], obs.q)
        st = jax.tree.map(lambda a, b: jnp.where(begin, a, b), fresh, st)
        active = (cyc >= n_settle) & ps["run"] & ~st.done
        new, tgt, scl = engine.step(st)
        st = jax.tree.map(lambda a, b: jnp.where(active, a, b), new, st)
        skill_cmd = common.skill_command(tgt, scl, obs.q, kp, kd)
        stand_cmd = MotorCommand(q=stand, kp=kp, kd=kd)
        cmd = jax.tree.map(lambda a, b: jnp.where(active, a, b), skill_cmd, stand_cmd)
        return cmd, dict(ps, cycle=cyc + 1, skill=st)

    def one(theta, key, run):
        q, _ = sample_start(theta, key)
        mxs = common.scenario_model(mx, L, key, cfg)
        d0 = common.forward(mxs, q)
        th = skill_theta(theta)
        ps = {"cycle": jnp.int32(0), "run": run, "theta": th,
              "skill": engine.init(sk, th, stand)}

        def record(d, obs, ps):
            return dict(common.body_record(obs), ball=obs.ball, ball_vel=obs.ball_vel,
                        ball_gap=gap(d.geom_xpos, d.geom_xmat, obs.ball))

        rec, _ = common.rollout(mxs, L, d0, policy, ps, n_cycles, record)
        start_gap = gap_at(q)
        f, mm = score(rec, ball0, n_settle * common.CYCLE, gap.radius, cfg.fall_penalty)
        f = jnp.where(start_gap < measure.START_CLEARANCE, FAILURE, f)  # never, by the sampler
        return f, {"dist_forward": mm["dist_forward"], "ball_travel": mm["ball_travel"],
                   "kick_time": mm["kick_time"], "n_touches": mm["n_touches"],
                   "fell": mm["fell"], "kicked": mm["kicked"],
                   "contact_at_start": mm["contact_at_start"], "start_gap": start_gap}

    ev = common.mean_over_scenarios(one, layer.budget.scenarios)
    return tasks.Task(layer.task, ev, layer.budget.scenarios,
                      {"skill": cfg.skill, "robot": common.ROBOT, "cycles": n_cycles,
                       "failure": FAILURE, "sample_start": sample_start, "world": (m, mx),
                       "gap_at": gap_at, "skill_theta": skill_theta})


tasks.declare("t1_kick", T1KickConfig(), build_kick, failure=FAILURE)

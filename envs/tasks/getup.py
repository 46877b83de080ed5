"""The getup primitives of the OLL article's Appendix A: GetUp_Front_Primitive (L1.1) and
GetUp_Back_Primitive (L1.2), one declaration each.

Trial (the fall is simulated inside it, from a fresh start per scenario):

- start: with probability ``push_share`` (0.75) the robot stands (settled stand pose, random
  position +-``xy_noise``, random heading, joint noise) and is tipped over as one rigid body
  about its support edge in a random direction within +-``push_spread_deg`` (45) of straight
  forward (front) / backward (back), at a random rate in ``push_speed`` (2.5-5 rad/s),
  holding its stand pose; otherwise it is placed lying face down / up (random heading,
  pitch and roll tilted by up to +-``tilt_deg``, joint noise) 2 mm above the floor, holding
  that lying pose.
- the scoring window opens when the agent detects the fall, as the release's agent does
  (smoothed accelerometer past its thresholds: ``envs.nao.obs.accel_fallen``): fitness = minus
  the time not standing over the next ``window`` (4) s (``envs.tasks.measure.getup``).
- the getup skill starts inside the window, at the first cycle the torso turns slower than
  ``still_rate`` (0.5 rad/s), at the latest ``max_wait`` (1) s after the detection, from the
  joint angles of that moment (the hand-written getups fail when started mid-tumble).
- the rollout lasts ``max_fall + window`` = 5 s (250 cycles); a fall not detected by
  ``max_fall`` (none of the default distribution: detections come 0.14-0.6 s after the
  start) scores as a failed trial (-``window``) for every candidate alike.

The null policy holds the start pose (stand, or the lying pose) and never runs the skill.
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp

from envs.rollout import CYCLE
from envs.tasks import common, measure, starts
from envs.tasks import fitness as F
from envs.tasks.base import RobotTaskConfig
from envs.tasks.kick import settled_stand
from oll import tasks


@dataclasses.dataclass(frozen=True)
class GetupConfig(RobotTaskConfig):
    face_down: bool = True
    skill: str = "getup_front"  # library skill
    block: str = ""  # registry block of its parameters ("" = the skill's name)
    window: float = measure.GETUP_WINDOW  # s scored from the fall
    max_fall: float = 1.0  # s: the longest fall the rollout waits for
    still_rate: float = 0.5  # rad/s: the getup starts once the torso turns slower ...
    max_wait: float = 1.0  # s: ... or this long after the fall was detected
    push_share: float = 0.75  # of the starts; the rest are placed lying
    push_speed: tuple[float, float] = (2.5, 5.0)  # rad/s, uniform
    push_spread_deg: float = 45.0  # push direction, uniform +- about straight front / back
    tilt_deg: float = 15.0  # placed lying: pitch and roll tilt, uniform +-
    xy_noise: float = 0.05  # m, uniform +-
    joint_noise_deg: float = 2.0  # Gaussian sigma

    def resolve(self):
        if not 0.0 <= self.push_share <= 1.0:
            raise ValueError(f"push_share must be in [0, 1], got {self.push_share}")
        return dataclasses.replace(super().resolve(), block=self.block or self.skill)

    def blocks(self) -> dict:
        return {self.block: self.skill}

    @property
    def failure(self) -> float:
        return -self.window


def declare_getup(name: str, **defaults):
    cfg = GetupConfig(**defaults)
    tasks.declare(name, cfg, build_getup, failure=cfg.failure)


def build_getup(curriculum, layer, cfg: GetupConfig):
    from envs.nao.layout import layout
    from envs.skills import engine
    from envs.skills.compiler import load_skill
    from envs.skills.sim import lying_joint_pose

    sk = load_skill(cfg.skill, cfg.body_type)
    sl = curriculum.registry.block_slice(cfg.block)
    if sl.stop - sl.start != sk.n_params:
        raise ValueError(f"block {cfg.block!r} has {sl.stop - sl.start} parameters, skill "
                         f"{cfg.skill!r} {sk.n_params}")
    m, mx = common.world(cfg.body_type, 1, False, cfg.physics)
    L = layout(m)
    root, rdof, qadr = int(L.root_qadr[0]), int(L.root_dadr[0]), jnp.asarray(L.qadr[0])
    stand_q = jnp.asarray(settled_stand(m, cfg.body_type), jnp.float32)
    lying = jnp.asarray(lying_joint_pose(cfg.body_type), jnp.float32)
    cols = starts.Colliders.of(m)
    n_cycles = round((cfg.max_fall + cfg.window) / CYCLE)
    jn, spread, tilt = (math.radians(cfg.joint_noise_deg), math.radians(cfg.push_spread_deg),
                        math.radians(cfg.tilt_deg))
    back = 0.0 if cfg.face_down else math.pi

    def sample_start(theta, key):
        """(qpos, qvel, pushed) of one scenario."""
        k = jax.random.split(key, 8)
        pushed = jax.random.uniform(k[0]) < cfg.push_share
        xy = jax.random.uniform(k[1], (2,), minval=-cfg.xy_noise, maxval=cfg.xy_noise)
        yaw = jax.random.uniform(k[2], (), minval=-math.pi, maxval=math.pi)
        noise = jn * jax.random.normal(k[3], qadr.shape)
        q_push = common.place_robot(stand_q, root, xy, yaw).at[qadr].add(noise)
        d = starts.kinematics(mx, q_push)
        heading = yaw + back + jax.random.uniform(k[4], (), minval=-spread, maxval=spread)
        speed = jax.random.uniform(k[5], (), minval=cfg.push_speed[0], maxval=cfg.push_speed[1])
        v_push = starts.tipping_velocity(cols, d, root, rdof, jnp.zeros(m.nv), heading, speed)
        tp, tr = jax.random.uniform(k[6], (2,), minval=-tilt, maxval=tilt)
        q_lie = starts.placed_lying(mx, cols, stand_q, root, qadr, lying, cfg.face_down, xy, yaw,
                                    tp, tr, noise)
        return (jnp.where(pushed, q_push, q_lie), jnp.where(pushed, v_push, 0.0), pushed)

    def start(theta, key):
        q, v, pushed = sample_start(theta, key)
        d = starts.forward(mx, q, v)
        hold = jnp.where(pushed, stand_q[qadr], lying)
        st = engine.init(sk, theta[sl], d.qpos[qadr], body_type=cfg.body_type)
        return d, common.policy_state(st, jnp.inf, hold, True, cfg.still_rate, cfg.max_wait)

    def score(rec, theta):
        mm = measure.getup(rec, common.trigger_time(rec, "detected"), cfg.window)
        return F.getup(mm["time_not_standing"]), {k: jnp.asarray(v, jnp.float32)
                                                  for k, v in mm.items()}

    ev = common.make_evaluator(mx, n_cycles, start, score, common.Recorder(None, -1),
                               layer.budget.scenarios)
    return tasks.Task(layer.task, ev, layer.budget.scenarios,
                      {"skill": cfg.skill, "body_type": cfg.body_type, "seconds": cfg.window,
                       "cycles": n_cycles, "failure": cfg.failure,
                       "sample_start": sample_start})


declare_getup("getup_front_primitive", face_down=True, skill="getup_front")
declare_getup("getup_back_primitive", face_down=False, skill="getup_back")

"""The T1's walk layer, t1_walk_to_target (the OLL article's Walk_GoToTarget in spirit, on the
Booster T1): the walk engine (``envs.walk.WalkEngine.for_robot("T1")``, pure JAX) with the
learned walk set (block ``t1_walk``: the 27 parameters of ``envs/walk_params/t1.txt``) walks
the robot to a target.

Trial: the robot stands in the engine's standing pose for the candidate's walk set (soles on
the floor, as ``envs.booster.walk.engine_stand_qpos``) at +-``xy_noise`` m and a heading
within +-``heading_noise_deg``; the target lies ``distance`` m ahead of the start along the
field's +x, +-``lateral`` m to the side. After ``settle`` s of standing (zero request) the
agent requests ``speed`` m/s toward the target, turning toward it (``turn_gain`` rad/s per
rad of bearing, at most ``max_turn``), for ``seconds`` s, with the walk gains of
``envs.booster.walk.walk_gains``.

Fitness: the progress toward the target (start distance minus end distance, m; the one at the
fall where it fell), counted only above ``min_progress`` (a robot standing still sways well
under it), minus ``fall_penalty`` if the robot fell (``common.fallen``, the kick's fall test:
torso tilted past 60 deg or below half its stand height). ``FAILURE`` (0) is no progress and
no fall. :func:`score` is that measurement.

The null policy holds the standing pose (walk gains) and never requests a step: it scores 0.
No getups after a fall yet (a fall ends the trial's progress).
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp

from envs.booster.servo import MotorCommand
from envs.booster.tasks import common
from oll import tasks

FAILURE = 0.0


def score(rec, start_xy, target, min_progress: float, fall_penalty: float):
    """(fitness, measurements) of one walk trial from its record (``up``, ``torso_pos``):
    the progress toward ``target`` from ``start_xy`` up to the end, or to the first fallen
    cycle, counted above ``min_progress``, minus ``fall_penalty`` for a fall (at most the
    start distance: bounded however the physics behaves). Pure ``jnp``."""
    down = common.fallen(rec)
    fell = jnp.any(down)
    end = jnp.where(fell, jnp.argmax(down), down.shape[0] - 1)
    progress = (jnp.linalg.norm(target - start_xy)
                - jnp.linalg.norm(target - rec["torso_pos"][end, :2]))
    counted = jnp.where(progress > min_progress, progress, 0.0)
    f = counted - fall_penalty * fell
    # a state the physics lost (non-finite: a candidate that tore the model apart) is a fall
    f = jnp.where(jnp.isfinite(f), f, -fall_penalty)
    return f, {"progress": jnp.where(jnp.isfinite(progress), progress, 0.0),
               "fell": fell | ~jnp.isfinite(progress), "end": end}


@dataclasses.dataclass(frozen=True)
class T1WalkConfig(common.T1TaskConfig):
    block: str = "t1_walk"  # registry block of the walk set (27 parameters)
    seconds: float = 8.0  # s of walking
    settle: float = 0.2  # s standing first
    distance: float = 4.0  # m: the target ahead of the start
    lateral: float = 0.5  # m, uniform +-: the target's sideways offset
    speed: float = 0.3  # m/s requested (t1.txt's hand-tuned request)
    turn_gain: float = 1.0  # rad/s per rad of bearing
    max_turn: float = 0.3  # rad/s
    xy_noise: float = 0.05  # m, uniform +-
    heading_noise_deg: float = 10.0  # uniform +-
    min_progress: float = 0.05  # m
    fall_penalty: float = 1.0  # m

    def resolve(self):
        for name in ("seconds", "distance", "speed"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        return super().resolve()


def walk_engine():
    """The T1's walk engine (built once per process)."""
    global _ENGINE
    if _ENGINE is None:
        from envs.walk import WalkEngine

        _ENGINE = WalkEngine.for_robot(common.ROBOT)
    return _ENGINE


_ENGINE = None


def engine_stand(eng, params, stand_q, L):
    """qpos of the engine's standing pose for ``params``, soles on the floor, torso level at
    the origin (``envs.booster.walk.engine_stand_qpos`` in JAX)."""
    from envs.booster.legs import legs_fk
    from envs.walk import WalkSensors

    s0 = eng.init()
    sen = WalkSensors(q=jnp.zeros(eng.n_joints), gyro=jnp.zeros(3),
                      accel=jnp.array([0.0, 0.0, common.GRAVITY]))
    _, tgt = eng.step(params, s0, jnp.zeros(3), sen)
    _, tgt = eng.step(params, s0, jnp.zeros(3), sen.replace(q=tgt))
    feet, _ = legs_fk(eng.geom, tgt[eng.leg_idx])
    q = stand_q.at[L.J.qadr].set(tgt)
    root = jnp.array([0.0, 0.0, -jnp.min(feet[:, 2]) + 1e-4, 1.0, 0.0, 0.0, 0.0])
    return q.at[L.root_q:L.root_q + 7].set(root), tgt


def build_walk(curriculum, layer, cfg: T1WalkConfig):
    from envs.booster.walk import walk_gains
    from envs.walk import WALK_PARAM_NAMES, WalkParams, WalkSensors

    sl = common.check_block(curriculum, cfg.block, len(WALK_PARAM_NAMES), "the walk set")
    m, mx = common.world(False, cfg.physics)
    L = common.Layout.of(m)
    eng = walk_engine()
    kp, kd = (jnp.asarray(g, jnp.float32) for g in walk_gains(common.ROBOT))
    stand_q = jnp.asarray(L.stand_q, jnp.float32)
    n_settle = round(cfg.settle / common.CYCLE)
    n_cycles = n_settle + round(cfg.seconds / common.CYCLE)
    hn = math.radians(cfg.heading_noise_deg)

    def sample_start(key):
        """(start xy, heading, target xy) of one scenario."""
        k = jax.random.split(key, 3)
        xy = jax.random.uniform(k[0], (2,), minval=-cfg.xy_noise, maxval=cfg.xy_noise)
        yaw = jax.random.uniform(k[1], (), minval=-hn, maxval=hn)
        side = jax.random.uniform(k[2], (), minval=-cfg.lateral, maxval=cfg.lateral)
        return xy, yaw, xy + jnp.array([cfg.distance, side])

    def policy(obs, ps):
        R = obs.torso_mat
        yaw = jnp.arctan2(R[1, 0], R[0, 0])
        to = ps["target"] - obs.torso_pos[:2]
        bearing = jnp.arctan2(to[1], to[0]) - yaw
        bearing = jnp.arctan2(jnp.sin(bearing), jnp.cos(bearing))
        go = (ps["cycle"] >= n_settle) & ps["run"]
        request = jnp.where(go, jnp.array([cfg.speed * jnp.maximum(jnp.cos(bearing), 0.0), 0.0,
                                           jnp.clip(cfg.turn_gain * bearing, -cfg.max_turn,
                                                    cfg.max_turn)]), 0.0)
        sen = WalkSensors(q=obs.q, gyro=obs.gyro, accel=obs.accel)
        ws, tgt = eng.step(ps["params"], ps["walk"], request, sen)
        walking = ps["run"]
        ws = jax.tree.map(lambda a, b: jnp.where(walking, a, b), ws, ps["walk"])
        cmd = MotorCommand(q=jnp.where(walking, tgt, ps["hold"]), kp=kp, kd=kd)
        return cmd, dict(ps, cycle=ps["cycle"] + 1, walk=ws)

    def record(d, obs, ps):
        return common.body_record(obs)

    def one(theta, key, run):
        params = WalkParams.from_vector(theta[sl])
        xy, yaw, target = sample_start(key)
        q0, hold = engine_stand(eng, params, stand_q, L)
        q0 = common.place(q0, L, xy, yaw)
        ps = {"cycle": jnp.int32(0), "run": run, "params": params, "walk": eng.init(),
              "target": target, "hold": hold}
        mxs = common.scenario_model(mx, L, key, cfg)
        rec, _ = common.rollout(mxs, L, common.forward(mxs, q0), policy, ps, n_cycles, record)
        # the torso's start xy (the root's xy is the torso's: place() moves the free joint)
        f, mm = score(rec, xy, target, cfg.min_progress, cfg.fall_penalty)
        walked = jnp.maximum(mm["end"] - n_settle + 1, 1) * common.CYCLE
        return f, {"progress": mm["progress"], "fell": mm["fell"],
                   "speed": mm["progress"] / walked}

    ev = common.mean_over_scenarios(one, layer.budget.scenarios)
    return tasks.Task(layer.task, ev, layer.budget.scenarios,
                      {"robot": common.ROBOT, "cycles": n_cycles, "failure": FAILURE,
                       "sample_start": sample_start, "world": (m, mx)})


tasks.declare("t1_walk_to_target", T1WalkConfig(), build_walk, failure=FAILURE)

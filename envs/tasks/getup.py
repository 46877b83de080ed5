"""The getup primitives of the OLL article's Appendix A: GetUp_Front_Primitive (L1.1) and
GetUp_Back_Primitive (L1.2), one declaration each.

Trial (the fall is simulated inside it, from a fresh start per scenario), one of three kinds:

- pushed (``push_share``, 0.5): the robot stands (settled stand pose, random position
  +-``xy_noise``, random heading, joint noise) and is tipped over as one rigid body about its
  support edge in a random direction within +-``push_spread_deg`` (45) of straight forward
  (front) / backward (back), at a random rate in ``push_speed`` (2.5-5 rad/s), holding its
  stand pose;
- out of walking (``walk_share``, 0.25): a mid-stride state of the robot walking under a
  random omnidirectional command (``envs.tasks.walking_falls``: simulated in MuJoCo C, stored
  once) is placed at a random position and heading and pushed the same way at a rate in
  ``walk_push_speed`` (1-4 rad/s) on top of its own motion, holding that moment's joint
  targets (the agent stops the walk when hit);
- placed lying (the rest): face down / up (random heading, pitch and roll tilted by up to
  +-``tilt_deg``, joint noise) 2 mm above the floor, holding that lying pose.

Each scenario's kind comes from one uniform number ``u`` (pushed below ``push_share``, then
walking, then lying). By default ``u`` is drawn from the scenario's key, so a generation's
few scenarios may all be of one kind; with ``stratified`` the ``n`` scenarios of an
evaluation take ``u_j = (j + u0) / n`` (one random ``u0`` per evaluation): each kind's count
is its share of ``n`` rounded up or down (4 scenarios: 2 pushed, 1 walking, 1 lying), and
the ``u_j`` together are still uniform, so the evaluation's mean stays an unbiased estimate
of the mixture's. The candidates of a generation share their
scenarios either way, so stratifying removes the generation-to-generation swing of the mix.

- the scoring window opens when the agent detects the fall, as the release's agent does
  (smoothed accelerometer past its thresholds: ``envs.nao.obs.accel_fallen``): fitness = minus
  the time not standing over the next ``window`` (4) s (``envs.tasks.measure.getup``).
- the getup skill starts inside the window, at the first cycle the torso turns slower than
  ``still_rate`` (0.5 rad/s), at the latest ``max_wait`` (1) s after the detection, from the
  joint angles of that moment (the hand-written getups fail when started mid-tumble).
- the rollout lasts ``max_fall + window`` = 5 s (250 cycles); a fall not detected by
  ``max_fall`` scores as a failed trial (-``window``) for every candidate alike.

The null policy holds the start pose (stand, walking moment or lying pose) and never runs
the skill.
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


START_KINDS = ("placed lying", "pushed", "out of walking")


@dataclasses.dataclass(frozen=True)
class GetupConfig(RobotTaskConfig):
    face_down: bool = True
    skill: str = "getup_front"  # library skill
    block: str = ""  # registry block of its parameters ("" = the skill's name)
    window: float = measure.GETUP_WINDOW  # s scored from the fall
    max_fall: float = 1.0  # s: the longest fall the rollout waits for
    still_rate: float = 0.5  # rad/s: the getup starts once the torso turns slower ...
    max_wait: float = 1.0  # s: ... or this long after the fall was detected
    push_share: float = 0.5  # of the starts: pushed from standing
    walk_share: float = 0.25  # of the starts: pushed out of walking; the rest placed lying
    push_speed: tuple[float, float] = (2.5, 5.0)  # rad/s, uniform
    walk_push_speed: tuple[float, float] = (1.0, 4.0)  # rad/s, uniform, on top of the walk
    walking_states: str = ""  # digest of envs.tasks.walking_falls' file (filled in)
    push_spread_deg: float = 45.0  # push direction, uniform +- about straight front / back
    tilt_deg: float = 15.0  # placed lying: pitch and roll tilt, uniform +-
    xy_noise: float = 0.05  # m, uniform +-
    joint_noise_deg: float = 2.0  # Gaussian sigma
    stratified: bool = False  # each evaluation's start kinds in proportion (module docstring)

    def resolve(self):
        from envs.tasks import walking_falls

        for name in ("push_share", "walk_share"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        if self.push_share + self.walk_share > 1.0 + 1e-9:
            raise ValueError(f"push_share + walk_share must be at most 1, got "
                             f"{self.push_share} + {self.walk_share}")
        for name in ("push_speed", "walk_push_speed"):
            lo, hi = getattr(self, name)
            if not 0.0 <= lo <= hi:
                raise ValueError(f"{name} must be (low, high) with 0 <= low <= high, got "
                                 f"{getattr(self, name)}")
        states = walking_falls.digest() if self.walk_share > 0 else "unused"
        if self.walking_states and self.walking_states != states:
            raise ValueError(f"walking_states: the file's digest is {states}, the config "
                             f"names {self.walking_states}")
        return dataclasses.replace(super().resolve(), block=self.block or self.skill,
                                   walking_states=states)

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
    from envs.tasks import walking_falls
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
    if cfg.walk_share > 0:
        pool = walking_falls.load(cfg.body_type, m.nq, m.nv, len(lying))
    else:  # one placeholder state, never drawn
        pool = {"qpos": stand_q[None], "qvel": jnp.zeros((1, m.nv)), "hold": stand_q[qadr][None]}
    pool = {k: jnp.asarray(v, jnp.float32) for k, v in pool.items()}
    n_cycles = round((cfg.max_fall + cfg.window) / CYCLE)
    jn, spread, tilt = (math.radians(cfg.joint_noise_deg), math.radians(cfg.push_spread_deg),
                        math.radians(cfg.tilt_deg))
    back = 0.0 if cfg.face_down else math.pi

    def kind_of(u):
        """The kind of start a uniform number picks: an index into START_KINDS."""
        return jnp.where(u < cfg.push_share, 1, jnp.where(u < cfg.push_share + cfg.walk_share,
                                                          2, 0))

    def start_kind(key):
        """Which kind of start a scenario key draws when its kind is not given."""
        return kind_of(jax.random.uniform(jax.random.split(key, 11)[0]))

    def scenarios(key, n):
        """The ``n`` scenarios of one evaluation: (keys, kind uniforms), stratified or
        drawn from each key (see the module docstring)."""
        keys = common.scenario_keys(key, n)
        if cfg.stratified:
            u0 = jax.random.uniform(jax.random.fold_in(key, n))
            u = (jnp.arange(n) + u0) / n
        else:
            u = jax.vmap(lambda k: jax.random.uniform(jax.random.split(k, 11)[0]))(keys)
        return keys, u

    def scenario_kinds(key, n):
        """The kinds (indices into START_KINDS) of one evaluation's ``n`` scenarios."""
        return kind_of(scenarios(key, n)[1])

    def sample_start(theta, key, u=None):
        """(qpos, qvel, hold) of one scenario: the start state and the joint angles held
        until the getup starts; ``u`` picks the kind (default: drawn from ``key``)."""
        k = jax.random.split(key, 11)
        kind = start_kind(key) if u is None else kind_of(u)
        pushed, walking = kind == 1, kind == 2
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
        i = jax.random.randint(k[7], (), 0, pool["qpos"].shape[0])
        q_walk, v_walk = starts.place_state(pool["qpos"][i], pool["qvel"][i], root, rdof, xy,
                                            yaw)
        d_walk = starts.kinematics(mx, q_walk)
        w_speed = jax.random.uniform(k[8], (), minval=cfg.walk_push_speed[0],
                                     maxval=cfg.walk_push_speed[1])
        tip = starts.tipping_velocity(cols, d_walk, root, rdof, jnp.zeros(m.nv), heading, w_speed)
        v_walk = v_walk + tip
        q = jnp.where(pushed, q_push, jnp.where(walking, q_walk, q_lie))
        v = jnp.where(pushed, v_push, jnp.where(walking, v_walk, 0.0))
        hold = jnp.where(pushed, stand_q[qadr], jnp.where(walking, pool["hold"][i], lying))
        return q, v, hold

    def start(theta, scenario):
        q, v, hold = sample_start(theta, *scenario)
        d = starts.forward(mx, q, v)
        st = engine.init(sk, theta[sl], d.qpos[qadr], body_type=cfg.body_type)
        return d, common.policy_state(st, jnp.inf, hold, True, cfg.still_rate, cfg.max_wait)

    def score(rec, theta):
        mm = measure.getup(rec, common.trigger_time(rec, "detected"), cfg.window)
        return F.getup(mm["time_not_standing"]), {k: jnp.asarray(v, jnp.float32)
                                                  for k, v in mm.items()}

    ev = common.make_evaluator(mx, n_cycles, start, score, common.Recorder(None, -1),
                               layer.budget.scenarios, scenarios_fn=scenarios)
    return tasks.Task(layer.task, ev, layer.budget.scenarios,
                      {"skill": cfg.skill, "body_type": cfg.body_type, "seconds": cfg.window,
                       "cycles": n_cycles, "failure": cfg.failure,
                       "sample_start": sample_start, "start_kind": start_kind,
                       "start_kinds": START_KINDS, "scenarios": scenarios,
                       "scenario_kinds": scenario_kinds})


declare_getup("getup_front_primitive", face_down=True, skill="getup_front")
declare_getup("getup_back_primitive", face_down=False, skill="getup_back")

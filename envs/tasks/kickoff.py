"""KickOff_Kick_Behavior (L2.2, CILB + PCLL): two robots in one world score from the kickoff,
one touching the ball before the other kicks it (a kickoff goal needs a touch by one robot
and a kick by another: the taker touching twice hands the kickoff over).

Trial:
- The ball rests at the centre spot. Robot 0 (the toucher) runs the learned
  KickOff_Touch_Primitive, robot 1 (the kicker) the learned KickOff_Kick_Primitive, from
  the same settled stand pose as the primitives, each at its own (x, y, theta) ball offset
  (the ``_pos`` blocks this layer reopens) with the primitives' beam and joint noise.
- The kicker stands behind the ball as in its primitive (the offset in the frame whose x
  axis points at the opponent goal). The toucher stands beside it: its offset is turned by
  ``touch_bearing_deg`` about the ball (-90: on the ball's left, facing the right touch
  line), so it keeps the stance it learned relative to the ball without standing where
  the kicker stands. Every start is physically valid (``envs.tasks.starts.kickoff_pair``):
  both robots ``clearance`` clear of the ball, then the toucher pushed away from the ball
  until the two robots' colliders are ``robot_clearance`` apart.
- Both hold the stand pose for ``settle`` s, the primitives' settle. Then the kicker starts
  its kick at once, as in its primitive: the kickoff. The toucher waits ``touch_wait`` s
  (the ``kickoff_sync`` block, the new parameter this layer opens) and then runs its
  touch. So the kicker's clock is the kickoff's and the learned wait times the touch
  against the kick's fixed swing, as the article describes the parameter: "how long the
  first robot should wait before touching the ball ... so that the second robot does not
  accidentally try and kick the ball before the first robot has touched it". A kicker
  that waited to see the touch would make that parameter pointless.
- The trial ends ``seconds`` after the kick started (the kickoff kick primitive's 8 s).

Fitness (Appendix A, f_kickoff), over ``envs.tasks.measure.kickoff`` (the kickoff kick
primitive's ``measure.kick`` for the kicker, with each contact counted for the robot that
made it):
- -1 if the first robot failed its touch: no touch in a cycle before the kicker's first
  contact, a second touch before it (the double touch), or a start touching the ball;
  this includes the kicker touching the ball first;
- -1 if the second robot failed its kick (``measure.kick``'s ``kicked``);
- 0 if the ball missed the goal (judged where it first is wholly past the goal line:
  between the posts and under the bar; the goal's posts and bar collide with the ball);
- else 100 + distBallForward + 2 distBallInAir.

The null policy (both robots stand still) never touches the ball and scores -1 in every
scenario, the task's failure value.
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
from flax import struct

from envs import field
from envs.rollout import CYCLE, JointCommand
from envs.tasks import common, measure, starts
from envs.tasks import fitness as F
from envs.tasks.base import RobotTaskConfig
from oll import tasks

FAILURE = -1.0
TOUCHER, KICKER = 0, 1


@dataclasses.dataclass(frozen=True)
class KickoffBehaviorConfig(RobotTaskConfig):
    touch_skill: str = "kickoff_touch"  # library skills (envs/skills/library/<skill>.skl)
    kick_skill: str = "kickoff_kick"
    sync_block: str = "kickoff_sync"  # [touch_wait] (s)
    seconds: float = 8.0  # s scored after the kick starts (the kickoff kick's own)
    settle: float = 0.2  # s both robots stand still first (the primitives' own)
    touch_bearing_deg: float = -135.0  # the toucher's offset turned about the ball by this
    beam_xy_noise: float = common.BEAM_XY_NOISE  # m, uniform +-
    beam_yaw_noise_deg: float = 10.0  # uniform +-
    joint_noise_deg: float = 1.0  # Gaussian sigma
    clearance: float = 0.015  # m: each robot's gap to the ball at the start
    robot_clearance: float = 0.02  # m: the robots' sampled gap at the start (RobotGap)

    def resolve(self):
        if self.clearance < measure.START_CLEARANCE:
            raise ValueError(f"clearance {self.clearance} is below the {measure.START_CLEARANCE}"
                             " m that voids a trial")
        for name in ("seconds", "robot_clearance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if not (math.isfinite(self.settle) and self.settle >= 0):
            raise ValueError(f"settle must be a finite number >= 0, got {self.settle!r}")
        return super().resolve()

    def blocks(self) -> dict:
        """{registry block: library skill} of the skill blocks this task reads (the two
        primitives' blocks: their offsets reopened, their keyframes used)."""
        out = {}
        for skill in (self.touch_skill, self.kick_skill):
            out.update({skill: skill, f"{skill}_pos": skill})
        return out


@struct.dataclass
class PairPolicyState:
    """Each robot's skill policy (``common.SkillPolicyState``): hold, then its skill."""

    touch: common.SkillPolicyState
    kick: common.SkillPolicyState


_PER_ROBOT = ("q", "qd", "gyro", "accel", "foot_force", "foot_cop", "torso_pos", "torso_quat",
              "torso_up", "torso_vel")


def robot_obs(obs, i: int):
    """Robot ``i``'s observation out of a several-robot one (ball and time shared)."""
    return obs.replace(**{k: getattr(obs, k)[i] for k in _PER_ROBOT})


def pair_policy(params, obs, s: PairPolicyState):
    """Robot 0 runs the touch's skill policy, robot 1 the kick's (pure; vmap-safe)."""
    c0, touch = common.skill_policy(params, robot_obs(obs, TOUCHER), s.touch)
    c1, kick = common.skill_policy(params, robot_obs(obs, KICKER), s.kick)
    return (JointCommand(jnp.stack([c0.targets, c1.targets]),
                         jnp.stack([c0.scale, c1.scale])),
            PairPolicyState(touch, kick))


def _two_robot_stand(m1, m2, body_type):
    """qpos of the two-robot world with both robots in the settled stand pose at the origin
    (``kick.settled_stand``, rigidly placed per scenario) and the ball at the centre spot."""
    import numpy as np

    from envs.nao.layout import layout
    from envs.tasks.kick import settled_stand

    q1 = settled_stand(m1, body_type)
    L1, L2 = layout(m1), layout(m2)
    q = np.array(m2.qpos0, np.float64)
    r1 = int(L1.root_qadr[0])
    for i in range(2):
        r = int(L2.root_qadr[i])
        q[r:r + 7] = q1[r1:r1 + 7]
        q[L2.qadr[i]] = q1[L1.qadr[0]]
    return q


def build_kickoff_behavior(curriculum, layer, cfg: KickoffBehaviorConfig):
    from envs.nao.layout import layout
    from envs.nao.obs import fallen
    from envs.rollout import init_state, rollout_world, substeps
    from envs.skills import engine
    from envs.skills.compiler import load_skill

    reg = curriculum.registry
    skills = (load_skill(cfg.touch_skill, cfg.body_type), load_skill(cfg.kick_skill,
                                                                      cfg.body_type))
    slices = []
    for name, sk in zip((cfg.touch_skill, cfg.kick_skill), skills):
        sl, psl = reg.block_slice(name), reg.block_slice(f"{name}_pos")
        if (sl.stop - sl.start) + (psl.stop - psl.start) != sk.n_params:
            raise ValueError(f"blocks {name!r}+{name + '_pos'!r} have "
                             f"{(sl.stop - sl.start) + (psl.stop - psl.start)} parameters, "
                             f"skill {name!r} {sk.n_params}")
        slices.append((sl, psl))
    wsl = reg.block_slice(cfg.sync_block)
    if wsl.stop - wsl.start != 1:
        raise ValueError(f"block {cfg.sync_block!r} must hold one parameter (touch_wait)")
    m1, _ = common.world(cfg.body_type, 1, True, cfg.physics)
    m, mx = common.world(cfg.body_type, 2, True, cfg.physics)
    L = layout(m)
    roots = [int(r) for r in L.root_qadr]
    qadrs = [jnp.asarray(L.qadr[i]) for i in range(2)]
    bq = int(L.ball_qadr)
    stand_q = jnp.asarray(_two_robot_stand(m1, m, cfg.body_type), jnp.float32)
    gaps = [common.BallGap.of(m, i) for i in range(2)]
    robot_gap = common.RobotGap.of(m, TOUCHER, KICKER)
    ball0 = jnp.array([0.0, 0.0, field.BALL_RADIUS])
    n_cycles = round((cfg.settle + cfg.seconds) / CYCLE)
    noise = (cfg.beam_xy_noise, math.radians(cfg.beam_yaw_noise_deg),
             math.radians(cfg.joint_noise_deg))
    bearing = math.radians(cfg.touch_bearing_deg)
    n = layer.budget.scenarios
    n_sub = substeps(mx)
    f32 = jnp.float32

    def skill_theta(theta, i):
        sl, psl = slices[i]
        return jnp.concatenate([theta[sl], theta[psl]])

    def touch_wait(theta):
        return jnp.maximum(theta[wsl][0], 0.0)

    def offsets(theta):
        off = [skills[i].ball_offset(skill_theta(theta, i)) for i in range(2)]
        return [starts.rotate_offset(off[TOUCHER], bearing), off[KICKER]]

    def sample_start(theta, key):
        """(qpos, (2,) ball gaps, robot gap) of one scenario."""
        return starts.kickoff_pair(mx, gaps, robot_gap, stand_q, roots, qadrs, bq, ball0,
                                   offsets(theta), key, *noise, cfg.clearance,
                                   cfg.robot_clearance)

    def make_agent(theta, q, run=True):
        def one(i, start_time):
            q0 = q[qadrs[i]]
            st = engine.init(skills[i], skill_theta(theta, i), q0, body_type=cfg.body_type)
            return common.policy_state(st, start_time, q0).replace(run=jnp.asarray(run, bool))

        return PairPolicyState(one(TOUCHER, cfg.settle + touch_wait(theta)),
                               one(KICKER, cfg.settle))

    def state_start(theta, key, run=True):
        """(qpos, qvel, agent state) of one scenario (the MuJoCo C replay's start too)."""
        q, _, _ = sample_start(theta, key)
        return q, jnp.zeros(mx.nv, f32), make_agent(theta, q, run)

    def record(s):
        o = s.obs
        ps = s.policy_state
        return {"ball": o.ball_pos, "ball_vel": o.ball_vel, "time": s.time,
                "fallen": fallen(o),
                "ball_gaps": jnp.stack([g(s.data.geom_xpos, s.data.geom_xmat, o.ball_pos)
                                        for g in gaps]),
                "touch_started": jnp.asarray(ps.touch.started, bool),
                "kick_started": jnp.asarray(ps.kick.started, bool)}

    def score(rec):
        touch_at = common.trigger_time(rec, "touch_started")
        kick_at = common.trigger_time(rec, "kick_started")
        mm = measure.kickoff(rec, ball0, jnp.where(touch_at >= 0, touch_at, 1e6),
                             jnp.where(kick_at >= 0, kick_at, 1e6))
        f = kickoff_fitness(mm)
        return f, {k: jnp.asarray(v, f32) for k, v in mm.items()}

    def one(theta, key, run):
        q, v, ps = state_start(theta, key, run)
        d = starts.forward(mx, q, v)
        _, rec = rollout_world(mx, pair_policy, None, init_state(mx, d, ps), n_cycles,
                               record=record, n_substeps=n_sub)
        return score(rec)

    evaluate = common.mean_over_scenarios(one, n)
    info = {"body_type": cfg.body_type, "cycles": n_cycles, "failure": FAILURE,
            "n_robots": 2, "with_ball": True, "sample_start": sample_start,
            "state_start": jax.jit(state_start),  # (the C replay calls it outside jit)
            "make_agent": make_agent, "policy": pair_policy,
            "record": record, "score": score, "skill": cfg.kick_skill,
            "skills": (cfg.touch_skill, cfg.kick_skill), "touch_wait": touch_wait}
    return tasks.Task(layer.task, evaluate, n, info)


def kickoff_fitness(m):
    """Appendix A's f_kickoff over ``measure.kickoff``'s measurements."""
    return F.kickoff_behavior(m["touched_first"], m["kicked"], m["in_goal"],
                              m["dist_forward"], m["dist_in_air"])


tasks.declare("kickoff_kick_behavior", KickoffBehaviorConfig(), build_kickoff_behavior,
              failure=FAILURE)

"""The walking agent of the walk tasks: walk engine, go-to-target, walk-set switching and the
learned getups after a fall, as one pure policy for ``envs.rollout`` (MJX, batched) and for
MuJoCo C replays (the same function, jitted per cycle).

Per cycle (``walk_agent``):

- walking: the active course segment gives a target (``envs.behaviors.go_to_target``) or a
  stop (zero command); the walk set is picked per cycle (``envs.behaviors.select_walk_set``:
  Walk_Sprint within 15 degrees of a target more than 1 m away, PositionToDribble near the
  ball when dribbling, ApproachToKick near the ball when approaching, Walk_GoToTarget
  otherwise) from the sets the task maps to registry blocks;
- a fall is detected as the getup tasks detect it (smoothed accelerometer,
  ``envs.nao.obs.accel_fallen``); the robot holds its joints until the torso is still (or
  ``max_wait`` s), runs Getup_Front or Getup_Back (face down / up from the accelerometer),
  waits ``recover`` s in its final pose and walks on with a fresh walk-engine state;
- the null policy (``run`` False) holds the engine's standing pose and never walks.

Walk sets are built from the parameter vector: a registry block of the 27 walk parameters
over the body type's hand-tuned set (type 4 keeps its toe terms); with ``tie_step_xy``
(Appendix A, H2,1: one learned value for both limits) ``max_step_size_y`` takes
``step_y_ratio`` times ``max_step_size_x``'s value (1, Appendix A's tie, by default).
"""
from __future__ import annotations

import dataclasses
import math
import typing

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from envs import behaviors as B
from envs import walk as W
from envs.nao.obs import accel_fallen
from envs.rollout import CYCLE, JointCommand
from envs.skills import engine
from envs.tasks import common
from envs.tasks.base import RobotTaskConfig

WALK = 0  # modes
FALLEN = 1
GETTING_UP = 2
RECOVERING = 3
HELD = 4  # a trial that starts falling: hold ``hold`` until the fall is detected


@struct.dataclass
class WalkAgentState:
    walk: W.WalkState
    sets: W.WalkParams  # stacked (4,): DEFAULT, SPRINT, POSITIONING, APPROACH
    front: engine.SkillState  # getups, tables from the parameter vector
    back: engine.SkillState
    getup: engine.SkillState  # the one running
    mode: jax.Array  # int32
    accel: jax.Array  # (3,) smoothed accelerometer
    since: jax.Array  # s: time the current mode began
    falls: jax.Array  # int32: falls detected
    cycle: jax.Array  # int32: course cycle (negative while settling)
    kind: jax.Array  # (S,) int32 course segments (0 target, 1 stop, -1 padding)
    target: jax.Array  # (S, 2) world xy
    start: jax.Array  # (S,) int32 cycles
    end: jax.Array  # (S,) int32
    hold: jax.Array  # (H,) standing joint targets
    dribble: jax.Array = False  # bool: dribble the ball toward ``goal`` (not the course)
    goal: jax.Array = (0.0, 0.0)  # (2,) world xy
    approach: jax.Array = False  # bool: approach the kick position behind the ball
    approach_params: jax.Array = (0.0,) * 7  # APPROACH_PARAMS
    kick_offset: jax.Array = (0.0, 0.0)  # (2,) m, kick position in the ball-goal frame
    run: jax.Array = True


@dataclasses.dataclass(frozen=True)
class AgentConfig:
    still_rate: float = 0.5  # rad/s: a getup starts once the torso turns slower ...
    max_wait: float = 1.0  # s: ... or this long after the fall was detected
    recover: float = 0.3  # s: held in the getup's final pose before walking on
    goto: B.GotoConfig = B.GotoConfig()


def walk_set(theta, block_slice, base: np.ndarray, tie: bool,
             ratio: float = 1.0) -> W.WalkParams:
    """A walk set: ``theta[block_slice]`` (27 values, Table B.6 order) over ``base`` (the
    body type's full hand-tuned set, 27 or 33 values); with ``tie``, max_step_size_y =
    ``ratio`` * max_step_size_x."""
    v = jnp.asarray(base, jnp.float32)
    if block_slice is not None:
        v = v.at[:len(W.WALK_PARAM_NAMES)].set(theta[block_slice])
    if tie:
        i, j = W.ALL_PARAM_NAMES.index("max_step_size_x"), W.ALL_PARAM_NAMES.index(
            "max_step_size_y")
        v = v.at[j].set(v[i] * ratio)
    return W.WalkParams.from_vector(v)


def stack_sets(sets) -> W.WalkParams:
    return jax.tree.map(lambda *x: jnp.stack(x), *sets)


def stand_pose(eng: W.WalkEngine, params: W.WalkParams) -> np.ndarray:
    """The engine's standing joint targets for ``params`` (as ``WalkSim.reset`` beams)."""
    st = eng.init()
    sens = W.WalkSensors(q=jnp.zeros(eng.n_joints), gyro=jnp.zeros(3),
                         accel=jnp.array([0.0, 0.0, 9.81]))
    step = jax.jit(eng.step)
    for _ in range(3):
        st, _ = step(params, st, jnp.zeros(3), sens.replace(q=st.desired))
    return np.asarray(st.desired)


def make_walk_agent(eng: W.WalkEngine, cfg: AgentConfig = AgentConfig()):
    """``policy(params, obs, state) -> (JointCommand, state)`` (params unused: the state
    carries everything). Pure, vmappable, branch-free."""
    goto = cfg.goto

    def policy(_params, obs, s: WalkAgentState):
        t = obs.time
        accel = common.FALL_SMOOTHING * s.accel + (1 - common.FALL_SMOOTHING) * obs.accel.reshape(3)
        # -- walking
        seg = jnp.clip(jnp.sum(s.cycle >= s.start) - 1, 0, s.kind.shape[0] - 1)
        active = (s.cycle >= 0) & (s.cycle >= s.start[seg]) & (s.cycle < s.end[seg])
        k = jnp.where(active, s.kind[seg], -1)
        pose = B.pose_from_obs(obs)
        g_course = s.target[seg]
        cmd_course, _ = B.go_to_target(pose, g_course, goto)
        cmd_course = jnp.where(k == 0, cmd_course, jnp.zeros(3))
        ball = obs.ball_pos[:2]
        g_drib, h_drib, aligned = dribble_target(pose, ball, jnp.asarray(s.goal))
        cmd_drib, _ = B.go_to_target(pose, g_drib, goto, heading=h_drib)
        cmd_drib = jnp.where(s.cycle >= 0, cmd_drib, jnp.zeros(3))
        cmd_app, g_app = approach_command(pose, obs.torso_vel.reshape(-1)[:2], ball,
                                          jnp.asarray(s.goal), jnp.asarray(s.approach_params),
                                          jnp.asarray(s.kick_offset), goto)
        cmd_app = jnp.where(s.cycle >= 0, cmd_app, jnp.zeros(3))
        cmd = jnp.where(s.dribble, cmd_drib, jnp.where(s.approach, cmd_app, cmd_course))
        g = jnp.where(s.dribble, g_drib, jnp.where(s.approach, g_app, g_course))
        with_ball = s.dribble | s.approach
        idx = B.select_walk_set(pose, g, jnp.where(with_ball, ball, jnp.full(2, 1e3)),
                                s.dribble & ~aligned, s.approach, goto)
        ws, q_walk = eng.step(jax.tree.map(lambda x: x[idx], s.sets), s.walk, cmd, obs)
        # -- falls and getups (a HELD start's fall is detected, not counted in ``falls``)
        walking = s.mode == WALK
        new_fall = walking & s.run & accel_fallen(accel)
        held_fall = (s.mode == HELD) & accel_fallen(accel)
        still = jnp.linalg.norm(obs.gyro.reshape(3)) < cfg.still_rate
        begin = (s.mode == FALLEN) & s.run & (still | (t - s.since >= cfg.max_wait - 1e-6))
        face_down = accel[0] < 0.0
        chosen = jax.tree.map(lambda a, b: jnp.where(face_down, a, b), s.front, s.back)
        getup = jax.tree.map(lambda a, b: jnp.where(begin, a, b),
                             common.restart(chosen, obs.q), s.getup)
        gst, g_targets, g_scales = engine.step(getup)
        done = (s.mode == GETTING_UP) & getup.done
        recovered = (s.mode == RECOVERING) & (t - s.since >= cfg.recover - 1e-6)
        mode = jnp.where(new_fall | held_fall, FALLEN, s.mode)
        mode = jnp.where(begin, GETTING_UP, mode)
        mode = jnp.where(done, RECOVERING, mode)
        mode = jnp.where(recovered, WALK, mode)
        since = jnp.where(mode != s.mode, t, s.since)
        fresh = eng.init()
        walk_state = jax.tree.map(lambda f, n, o: jnp.where(recovered, f, jnp.where(walking, n, o)),
                                  fresh, ws, s.walk)
        accel = jnp.where(recovered, jnp.asarray(common.STAND_ACCEL, accel.dtype), accel)
        # -- command
        in_getup = (s.mode == GETTING_UP) | (s.mode == RECOVERING) | begin
        targets = jnp.where(walking, q_walk, jnp.where(in_getup, g_targets, obs.q))
        targets = jnp.where(s.mode == HELD, s.hold, targets)
        scales = jnp.where(in_getup & ~walking, g_scales, jnp.ones_like(g_scales))
        targets = jnp.where(s.run, targets, s.hold)
        scales = jnp.where(s.run, scales, jnp.ones_like(scales))
        new = s.replace(walk=walk_state, getup=jax.tree.map(
            lambda a, b: jnp.where(in_getup, a, b), gst, getup), mode=mode, accel=accel,
            since=since, falls=s.falls + new_fall.astype(jnp.int32), cycle=s.cycle + 1)
        return JointCommand(targets, scales), new

    return policy


def agent_state(eng, sets, front, back, course, settle_cycles: int, hold, run=True,
                dribble=False, goal=(0.0, 0.0), approach=False, approach_params=(0.0,) * 7,
                kick_offset=(0.0, 0.0), held=False) -> WalkAgentState:
    """A fresh agent state; ``course`` holds one leg's ``kind``, ``target`` (world xy),
    ``start``, ``end`` (course cycles; the course begins after ``settle_cycles``), or is
    None (no course: the ball tasks, which ``dribble`` or ``approach`` instead). ``held``:
    the trial starts falling (the getup behaviours); the agent holds ``hold`` until it
    detects the fall, then gets up as after any fall (the null policy never gets up)."""
    f = jnp.float32
    if course is None:  # one padding segment: never active
        course = {"kind": jnp.full((1,), -1, jnp.int32), "target": jnp.zeros((1, 2), f),
                  "start": jnp.zeros((1,), jnp.int32), "end": jnp.zeros((1,), jnp.int32)}
    return WalkAgentState(
        walk=eng.init(), sets=sets, front=front, back=back, getup=front,
        mode=jnp.int32(HELD if held else WALK), accel=jnp.asarray(common.STAND_ACCEL, f), since=f(0.0),
        falls=jnp.int32(0), cycle=jnp.int32(-settle_cycles),
        kind=jnp.asarray(course["kind"], jnp.int32), target=jnp.asarray(course["target"], f),
        start=jnp.asarray(course["start"], jnp.int32), end=jnp.asarray(course["end"], jnp.int32),
        hold=jnp.asarray(hold, f), dribble=jnp.bool_(dribble), goal=jnp.asarray(goal, f),
        approach=jnp.bool_(approach), approach_params=jnp.asarray(approach_params, f),
        kick_offset=jnp.asarray(kick_offset, f), run=jnp.bool_(run))


DRIBBLE_BEHIND = 0.18  # m: the positioning point behind the ball (facts 1.1)
DRIBBLE_ALIGN = np.deg2rad(10.0)  # walk through the ball when lined up within this


def dribble_target(pose, ball, goal):
    """(target xy, final heading, aligned) of the dribble behaviour: line up
    ``DRIBBLE_BEHIND`` behind the ball on the ball-goal line (going round the ball's side when
    the robot is level with or ahead of it), then, lined up within ``DRIBBLE_ALIGN``, walk
    through the ball toward the goal."""
    to_goal = goal - ball
    u = to_goal / jnp.maximum(jnp.linalg.norm(to_goal), 1e-6)
    n = jnp.stack([-u[1], u[0]])
    rel = pose[:2] - ball
    along, across = rel @ u, rel @ n
    to_ball = ball - pose[:2]
    angle = jnp.arccos(jnp.clip(to_ball @ u / jnp.maximum(jnp.linalg.norm(to_ball), 1e-6),
                                -1.0, 1.0))
    aligned = (along < -0.05) & (angle < DRIBBLE_ALIGN)
    behind = ball - DRIBBLE_BEHIND * u
    side = ball + jnp.where(across >= 0, 1.0, -1.0) * 0.35 * n - 0.2 * u
    target = jnp.where(aligned, ball + 0.5 * u,
                       jnp.where((along > -0.12) & (jnp.abs(across) < 0.3), side, behind))
    return target, jnp.arctan2(u[1], u[0]), aligned


# The approach behaviour's learned parameters (the curriculum's ``approach`` block, facts 1.4)
APPROACH_PARAMS = ("turn_dist", "buff", "est_vel_correction", "nav_ball_collision",
                   "nav_ball_angle", "max_decel_x", "max_decel_y")
APPROACH_MAX_SPEED = (0.8, 0.3)  # m/s, x and y (fixed in the release)
APPROACH_DIST = 1.0  # m: within this of the ball the approach controller takes over


def approach_slice(registry, block: str) -> slice:
    """The registry slice of the approach controller's block (``APPROACH_PARAMS``), checked."""
    sl = registry.block_slice(block)
    if sl.stop - sl.start != len(APPROACH_PARAMS):
        raise ValueError(f"params_block {block!r} has {sl.stop - sl.start} parameters, the "
                         f"approach {len(APPROACH_PARAMS)}")
    return sl


def kick_position(ball, goal, offset):
    """World xy of the kick position: ``offset`` (x back, y left, m) in the frame whose x
    axis points from the ball to the goal, and that frame's heading."""
    to_goal = goal - ball
    h = jnp.arctan2(to_goal[1], to_goal[0])
    c, s = jnp.cos(h), jnp.sin(h)
    return ball + jnp.stack([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]]), h


def approach_command(pose, vel, ball, goal, params, offset, goto: B.GotoConfig):
    """(walk command, current target) of the approach to the kick position.

    Beyond ``APPROACH_DIST`` of the ball: go-to-target to the kick position. Within it:
    when the robot is more than ``nav_ball_angle`` (deg) off the ball-goal line behind the
    ball, not yet ``nav_ball_collision`` behind it, and the straight path would pass within
    ``nav_ball_collision`` of the ball, it heads for a waypoint that far beside and behind
    the ball on its own side; otherwise for the kick position. Speeds per axis (robot frame)
    are those that can still stop in time, sqrt(2 a d) with a = ``max_decel_x`` /
    ``max_decel_y`` and d the distance less half of ``buff``, capped at
    ``APPROACH_MAX_SPEED``, after shifting the target by ``est_vel_correction`` times the
    robot's velocity (overshoot the controller expects); it faces the target beyond
    ``turn_dist`` and the kick heading within; inside ``buff`` it stops."""
    turn_dist, buff, k_vel, collide, nav_angle, dx, dy = (params[i] for i in range(7))
    target, heading = kick_position(ball, goal, offset)
    u = jnp.stack([jnp.cos(heading), jnp.sin(heading)])
    rel_ball = pose[:2] - ball
    dist_ball = jnp.linalg.norm(rel_ball)
    behind = -rel_ball @ u / jnp.maximum(dist_ball, 1e-6)  # cos of the angle off the line
    off_line = (behind < jnp.cos(jnp.deg2rad(nav_angle))) & (rel_ball @ u > -jnp.abs(collide))
    # does the straight path to the target pass the ball closer than ``collide``?
    seg = target - pose[:2]
    t = jnp.clip((ball - pose[:2]) @ seg / jnp.maximum(seg @ seg, 1e-9), 0.0, 1.0)
    blocked = jnp.linalg.norm(pose[:2] + t * seg - ball) < collide
    n = jnp.stack([-u[1], u[0]])
    side = jnp.where(rel_ball @ n >= 0, 1.0, -1.0)
    waypoint = ball + side * jnp.abs(collide) * n - 1.05 * jnp.abs(collide) * u
    goal_pt = jnp.where(off_line & blocked, waypoint, target)
    # robot-frame error, corrected for the current velocity
    c, s = jnp.cos(pose[2]), jnp.sin(pose[2])
    err_w = goal_pt - pose[:2] - k_vel * vel
    err = jnp.stack([c * err_w[0] + s * err_w[1], -s * err_w[0] + c * err_w[1]])
    dist = jnp.linalg.norm(goal_pt - pose[:2])
    room = jnp.maximum(jnp.abs(err) - 0.5 * jnp.abs(buff), 0.0)
    decel = jnp.maximum(jnp.abs(jnp.stack([dx, dy])), 1e-3)
    speed = jnp.minimum(jnp.sqrt(2.0 * decel * room), jnp.asarray(APPROACH_MAX_SPEED))
    v = jnp.sign(err) * speed
    face = jnp.where(dist > jnp.abs(turn_dist), jnp.arctan2(err_w[1], err_w[0]), heading)
    h_err = jnp.arctan2(jnp.sin(face - pose[2]), jnp.cos(face - pose[2]))
    w = jnp.clip(goto.turn_gain * h_err, -goto.max_turn, goto.max_turn)
    near = jnp.concatenate([v, w[None]])
    near = jnp.where((dist < jnp.abs(buff)) & (jnp.abs(h_err) < 0.1), jnp.zeros(3), near)
    far, _ = B.go_to_target(pose, target, goto, heading=heading)
    return jnp.where(dist_ball > APPROACH_DIST, far, near), goal_pt


# ----------------------------------------------------------------------------------------
# What every walk task shares: its config fields and its built parts

SLOTS = B.SET_NAMES  # walk-set slots: default, sprint, positioning, approach


@dataclasses.dataclass(frozen=True)
class WalkTaskConfig(RobotTaskConfig):
    # walk-set slot -> registry block ("" = the body type's hand-tuned set of that slot)
    sets: dict = dataclasses.field(default_factory=lambda: {
        "default": "walk_goto", "sprint": "walk_goto", "positioning": "", "approach": ""})
    getups: tuple[str, str] = ("getup_front", "getup_back")  # registry blocks
    tie_step_xy: bool = True  # max_step_size_y tied to max_step_size_x (Appendix A, H2,1)
    # the tie's y/x ratio: 1 is Appendix A's (y = x); the hand-tuned type-0 set has 0.770079
    # (77.0079 / 100 mm), which keeps learned sideways steps in its envelope (docs/results.md)
    step_y_ratio: float = 1.0
    # options added after runs were recorded: absent from a run's identity at these values
    LEGACY_OPTIONS: typing.ClassVar[dict] = {"step_y_ratio": 1.0}
    settle: float = 0.5  # s standing before the task starts
    heading_noise_deg: float = 180.0  # start heading, uniform +-
    xy_noise: float = 0.1  # m, start position, uniform +-
    still_rate: float = 0.5  # rad/s, getups after a fall
    max_wait: float = 1.0  # s
    recover: float = 0.3  # s

    def resolve(self):
        sets = dict(self.sets)
        unknown = sorted(set(sets) - set(SLOTS))
        if unknown:
            raise ValueError(f"sets: unknown walk-set slot(s) {unknown}; known: {list(SLOTS)}")
        sets = {s: str(sets.get(s, "")) for s in SLOTS}
        if not sets["default"]:
            raise ValueError("sets: the default slot needs a registry block")
        for name in ("settle", "still_rate", "max_wait", "recover", "xy_noise",
                     "heading_noise_deg"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        W.check_step_y_ratio(self.step_y_ratio)
        return dataclasses.replace(super().resolve(), sets=sets)

    def blocks(self) -> dict:
        """Skill blocks this task opens: none (walk blocks come from ``envs.walk``)."""
        return {}


class WalkParts:
    """The built pieces of a walk task: world, engine, walking agent, walk sets and getups
    from the parameter vector, the standing start."""

    def __init__(self, curriculum, cfg: WalkTaskConfig, with_ball: bool):
        from mujoco import mjx

        from envs.nao.layout import layout
        from envs.rollout import substeps
        from envs.skills.compiler import load_skill

        bt = self.body_type = cfg.body_type
        reg = curriculum.registry
        self.m, self.mx = common.world(bt, 1, with_ball, cfg.physics)
        self.eng = W.WalkEngine.from_model(self.m, bt)
        self.sources = []
        for slot in SLOTS:
            block = cfg.sets[slot]
            sl = reg.block_slice(block) if block else None
            if sl is not None and sl.stop - sl.start != len(W.WALK_PARAM_NAMES):
                raise ValueError(f"sets.{slot}: block {block!r} has {sl.stop - sl.start} "
                                 f"parameters, a walk set {len(W.WALK_PARAM_NAMES)}")
            self.sources.append((sl, W.walk_defaults(bt, slot)))
        skills = [load_skill(s, bt) for s in ("getup_front", "getup_back")]
        self.bank = engine.SkillBank(skills)  # one keyframe count: selectable per trial
        self.g_slices = [reg.block_slice(b) for b in cfg.getups]
        for sk, sl, b in zip(skills, self.g_slices, cfg.getups):
            if sl.stop - sl.start != sk.n_params:
                raise ValueError(f"getups: block {b!r} has {sl.stop - sl.start} parameters, "
                                 f"skill {sk.name!r} {sk.n_params}")
        self.tie, self.ratio = cfg.tie_step_xy, float(cfg.step_y_ratio)
        self.stand = jnp.asarray(stand_pose(self.eng, W.load_walk_params(bt)), jnp.float32)
        self.settle = round(cfg.settle / CYCLE)
        self.policy = make_walk_agent(self.eng, AgentConfig(cfg.still_rate, cfg.max_wait,
                                                            cfg.recover))
        self.n_sub = substeps(self.mx)
        self.d0 = mjx.make_data(self.mx)
        L = layout(self.m)
        self.qadr = jnp.asarray(L.qadr[0])
        self.ball_qadr = int(L.ball_qadr) if L.has_ball else -1
        self.heading = math.radians(cfg.heading_noise_deg)
        self.xy_noise = cfg.xy_noise

    def sets(self, theta) -> W.WalkParams:
        return stack_sets([walk_set(theta, sl, base, self.tie, self.ratio)
                           for sl, base in self.sources])

    def getups(self, theta, q0):
        thetas = tuple(theta[sl] for sl in self.g_slices)
        return tuple(self.bank.init(thetas, i, q0, body_type=self.body_type) for i in (0, 1))

    def ball_start(self, key, ball_noise: float, start_dist):
        """(robot pose (x, y, heading), ball xy) of a ball task's scenario: the ball uniform
        +-``ball_noise`` about the centre spot, the robot ``start_dist`` (low, high) m from
        it in a uniformly random direction, its heading +- the heading noise."""
        k = jax.random.split(key, 4)
        ball = jax.random.uniform(k[0], (2,), minval=-ball_noise, maxval=ball_noise)
        dist = jax.random.uniform(k[1], (), minval=start_dist[0], maxval=start_dist[1])
        bearing = jax.random.uniform(k[2], (), minval=-math.pi, maxval=math.pi)
        yaw = jax.random.uniform(k[3], (), minval=-self.heading, maxval=self.heading)
        xy = ball + dist * jnp.stack([jnp.cos(bearing), jnp.sin(bearing)])
        return jnp.concatenate([xy, yaw[None]]), ball

    def ball_evaluator(self, sample_start, make_agent, record, score, n_cycles: int,
                       n_scenarios: int, policy=None):
        """``evaluate(theta, key, run=True)`` of a ball task: per scenario a start from
        ``sample_start(key) -> (pose, ball)``, the agent ``make_agent(theta, q0, run)``, a
        rollout of ``policy`` (default: the walking agent) recorded by ``record`` and
        ``score(rec) -> (f, metrics)``; means over the scenarios plus ``fitness_min`` /
        ``fitness_max``."""
        from envs import field
        from envs.rollout import init_state, rollout_world

        mx = self.mx
        policy = self.policy if policy is None else policy

        def one(theta, key, run):
            pose, ball = sample_start(key)
            d = field.beam_mjx(mx, self.d0, pose[None], self.stand[None], ball)
            ps = make_agent(theta, d.qpos[self.qadr], run)
            _, rec = rollout_world(mx, policy, None, init_state(mx, d, ps), n_cycles,
                                   record=record, n_substeps=self.n_sub)
            return score(rec)

        return common.mean_over_scenarios(one, n_scenarios)

    def start_pose(self, key, centre=(0.0, 0.0)):
        """(x, y, heading) of a start: ``centre`` +- ``xy_noise``, heading +- the noise."""
        k1, k2 = jax.random.split(key)
        xy = jnp.asarray(centre, jnp.float32) + jax.random.uniform(
            k1, (2,), minval=-self.xy_noise, maxval=self.xy_noise)
        yaw = jax.random.uniform(k2, (), minval=-self.heading, maxval=self.heading)
        return jnp.concatenate([xy, yaw[None]])

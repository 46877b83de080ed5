"""What a trial measured, from its per-cycle record: the ONE definition of every task
measurement, shared by training (MJX, inside jit/vmap), ``scripts/eval_layer.py`` and the
MuJoCo C replays (numpy trajectories: every function takes plain arrays and uses ``jnp``).

Record (a dict of arrays over the T agent cycles of a trial; entry i is the state at the END
of cycle i, 20 ms apart):

=============  ========  =====================================================================
key            shape     meaning
=============  ========  =====================================================================
``time``       (T,)      s since the trial began (0.02, 0.04, ...); optional, this default
``standing``   (T,) bool upright and high (``envs.skills.fall.standing``): getups
``fallen``     (T,) bool the release's fallen rule (``envs.nao.obs.fallen``): kicks
``ball``       (T, 3)    ball centre, m (world frame, kick direction +x)
``ball_vel``   (T, 3)    ball velocity, m/s
``ball_gap``   (T,)      m between the ball's surface and the nearest robot collider,
                         negative when they overlap (``envs.tasks.common.BallGap``)
``ball_gaps``  (T, R)    the same per robot, in a world of R robots (the kickoff)
``pose``       (T, 3)    the robot's torso x, y (m) and heading (rad): dribbling
=============  ========  =====================================================================

Entry points: :func:`kick` (``rec, ball0, skill_start``), :func:`kickoff` (two robots:
``rec, ball0, touch_start, kick_start``), :func:`getup` (``rec, start, window``) and
:func:`dribble` (``rec, goal, start``: the ball's gain and Leottau et al.'s indices); the
fitness functions of ``envs.tasks.fitness`` read their dicts.

Dribbling (Leottau, Ruiz-del-Solar, MacAlpine, Stone; ``../shared/papers/002``, Section
5.1), over the cycles from ``start`` (the end of the settle time) to the trial's end:
- ``speed_forward``: S_Favg, the ball's gain toward the goal's centre per second of
  dribbling (m/s; the paper's "average dribbling forward speed", measured on the ball);
- ``pct_speed_max``: %S_Fmax = 100 S_Favg / ``DRIBBLE_SPEED_MAX``, clipped to [0, 100];
  S_Fmax is a fixed constant, the hand-tuned default walk set's measured full-speed
  forward speed (type 0, 0.374 m/s: docs/walk.md "Measured speeds"), the paper's
  v_x,max adapted (its robot's maximum forward speed);
- ``pct_fault``: %T_FS, the percentage of cycles in the fault state, the paper's
  rho > rho_th or |gamma| > gamma_th or |phi| > phi_th with rho the robot-ball distance
  (torso to ball centre, horizontal), gamma the ball's bearing from the robot's heading and
  phi the angle between the robot-to-ball and ball-to-goal directions; thresholds the
  paper's 0.5 m, 15 and 15 degrees (``FAULT_DIST``, ``FAULT_ANGLE``);
- ``leottau_F``: F = (100 - %S_Fmax + %T_FS) / 2, 0 the best, 100 the worst.

Kicks. Touches are counted from the ball gap with hysteresis: a touch starts when the gap
falls below ``TOUCH_GAP`` after it had been above ``RELEASE_GAP`` (one contact that flickers
between cycles is one touch; a second, separate contact is a double touch). The 20 ms sample
can miss a kick's few milliseconds of contact, so a cycle also counts as contact when the
ball's horizontal speed rose by more than ``TOUCH_DV`` while it was within ``NEAR_GAP``
(rolling friction and bounces never speed it up, so they make no touches). The kick
time runs from the skill's start to the end of the first touch cycle. A gap below
``START_CLEARANCE`` at or before the skill starts (a start touching or inside the ball) makes
the trial a failure (``contact_at_start``). A ball that crosses an end line (wholly past
x = +-15 m) stops there: the trajectory is held at its first crossing, so distances end at
the goal line.
"""
from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from envs import field
from envs.rollout import CYCLE

TOUCH_GAP = 0.0  # m: colliders overlap, MuJoCo's contact is on (a foot hovering off the ball is no touch)
RELEASE_GAP = 0.01  # m
START_CLEARANCE = 0.01  # m: a closer ball at or before the skill's start voids the trial
TOUCH_DV = 0.02  # m/s: a horizontal speed rise this large near the robot is a contact
NEAR_GAP = 0.06  # m: a foot moves up to ~4 cm in one cycle
MIN_KICK_TRAVEL = 0.1  # m: less is "failed to kick" (as the release's FixedKick task)
BACKWARD_LIMIT = -0.25  # m: ball ending this far behind its start is a failure too
OPPONENT_HEIGHT = 0.5  # m: "in the air above opponents" (a standing Nao is about 0.6 m)
GOAL_HEIGHT = field.GOAL_HEIGHT
GETUP_WINDOW = 4.0  # s scored after the fall (Appendix A)
DRIBBLE_SPEED_MAX = 0.374  # m/s: S_Fmax, the hand-tuned default set's full forward speed
FAULT_DIST = 0.5  # m: rho_th (Leottau et al. 5.1)
FAULT_ANGLE = math.radians(15.0)  # rad: gamma_th = phi_th
_EPS = 1e-6


def times(rec):
    """Cycle end times (s) of a record: ``rec["time"]``, else 0.02, 0.04, ..."""
    if "time" in rec:
        return jnp.asarray(rec["time"], jnp.float32)
    n = next(iter(rec.values())).shape[0]
    return (jnp.arange(n) + 1) * CYCLE


def time_not_standing(standing, window_cycles=None):
    s = jnp.asarray(standing) if window_cycles is None else jnp.asarray(standing)[:window_cycles]
    return CYCLE * jnp.sum(~s)


def getup(rec, start, window=GETUP_WINDOW):
    """Measurements of a getup trial whose scoring window opened at ``start`` (s, the moment
    the robot was first fallen and the getup began; negative: it never fell, a failure):
    time not standing over the cycles ending in (start, start + window], cycles the record
    lacks counting as not standing."""
    t, st = times(rec), jnp.asarray(rec["standing"], bool)
    start = jnp.asarray(start, jnp.float32)
    n_win = round(window / CYCLE)
    inwin = (t > start + _EPS) & (t <= start + window + _EPS)
    missing = jnp.maximum(n_win - jnp.sum(inwin), 0)
    tns = CYCLE * (jnp.sum(inwin & ~st) + missing)
    fell = start >= 0
    last = jnp.argmax(jnp.where(inwin, t, -1.0))
    return {"time_not_standing": jnp.where(fell, tns, jnp.float32(window)),
            "standing_at_end": fell & st[last] & (missing == 0),
            "fall_time": start, "fell": fell}


def _speed_rise(ball_vel):
    """(T,) bool: cycles in which the ball's horizontal speed rose by more than ``TOUCH_DV``."""
    speed = jnp.linalg.norm(jnp.asarray(ball_vel)[:, :2], axis=-1)
    return jnp.diff(speed, prepend=jnp.zeros_like(speed[:1])) > TOUCH_DV  # a hit speeds it up


def _recent_gap(gap):
    """(..., T): the smaller of each cycle's gap and the previous cycle's."""
    return jnp.minimum(gap, jnp.concatenate([gap[..., :1], gap[..., :-1]], axis=-1))


def contact_cycles(gap, ball_vel=None):
    """(T,) bool: cycles with robot-ball contact (gap below ``TOUCH_GAP``, or the ball's
    horizontal speed jumping up near the robot, see the module docstring)."""
    gap = jnp.asarray(gap)
    contact = gap < TOUCH_GAP
    if ball_vel is not None:
        contact = contact | (_speed_rise(ball_vel) & (_recent_gap(gap) < NEAR_GAP))
    return contact


def shared_contact_cycles(gaps, ball_vel):
    """(R, T) bool: :func:`contact_cycles` of R robots around one ball (``gaps`` (R, T)),
    a speed rise counted for the nearest robot only (one touch is not one of each robot
    standing within ``NEAR_GAP``)."""
    gaps = jnp.asarray(gaps)
    recent = _recent_gap(gaps)
    nearest = recent <= jnp.min(recent, axis=0, keepdims=True)
    return (gaps < TOUCH_GAP) | (_speed_rise(ball_vel)[None] & (recent < NEAR_GAP) & nearest)


def touches(gap, start_time=0.0, ball_vel=None, t=None, contact=None):
    """(number of touches, end time of the first touch cycle or -1) after ``start_time``.

    ``contact``: the (T,) contact cycles if already known (:func:`shared_contact_cycles`),
    else :func:`contact_cycles` of ``gap`` and ``ball_vel``. A contact already on when the
    skill starts is not a touch until the gap has opened once (such a trial is void anyway:
    see ``contact_at_start``)."""
    gap = jnp.asarray(gap)
    t = (jnp.arange(gap.shape[0]) + 1) * CYCLE if t is None else jnp.asarray(t)
    contact = contact_cycles(gap, ball_vel) if contact is None else jnp.asarray(contact, bool)

    def body(c, x):
        in_contact, n, first = c
        on, g, ti = x
        begins = ~in_contact & on
        start = begins & (ti > start_time + _EPS)
        in_contact = jnp.where(begins, True, jnp.where((g > RELEASE_GAP) & ~on, False,
                                                      in_contact))
        first = jnp.where(start & (n == 0), ti, first)
        return (in_contact, n + start, first), None

    init = (jnp.array(False), jnp.int32(0), jnp.float32(-1.0))
    (_, n, first), _ = jax.lax.scan(body, init, (contact, gap, t))
    return n, first


def clip_at_end_line(ball, radius=field.BALL_RADIUS):
    """The ball trajectory held at its first sample wholly past either end line (x clamped
    to the line), so nothing after a crossing counts as distance."""
    ball = jnp.asarray(ball)
    line = field.HALF_LENGTH + radius
    past = jnp.abs(ball[:, 0]) > line
    i = jnp.where(jnp.any(past), jnp.argmax(past), ball.shape[0] - 1)
    held = ball[jnp.minimum(jnp.arange(ball.shape[0]), i)]
    return held.at[:, 0].set(jnp.clip(held[:, 0], -line, line))


def path_length(ball):
    """Horizontal length of the ball's path (m)."""
    return jnp.sum(jnp.linalg.norm(jnp.diff(jnp.asarray(ball)[:, :2], axis=0), axis=-1))


def _up(ball, height, radius):
    up = (ball[:, 2] - radius) > height
    return up[1:] & up[:-1]


def distance_in_air(ball, height=OPPONENT_HEIGHT, radius=field.BALL_RADIUS):
    """Horizontal distance the ball covered while its bottom was above ``height``."""
    ball = jnp.asarray(ball)
    step = jnp.linalg.norm(jnp.diff(ball[:, :2], axis=0), axis=-1)
    return jnp.sum(jnp.where(_up(ball, height, radius), step, 0.0))


def forward_in_air(ball, height=OPPONENT_HEIGHT, radius=field.BALL_RADIUS):
    """Forward (+x) distance the ball covered while its bottom was above ``height``: only
    forward progress counts (sideways or backward flight adds nothing)."""
    ball = jnp.asarray(ball)
    dx = jnp.maximum(jnp.diff(ball[:, 0]), 0.0)
    return jnp.sum(jnp.where(_up(ball, height, radius), dx, 0.0))


def crossed_in_goal(ball, radius=field.BALL_RADIUS):
    """True if the ball first crossed the +x goal line between the posts and below the bar
    (judged at the first cycle it is wholly past the line, so a ball that flies over the
    bar and drops behind it is not a goal)."""
    ball = jnp.asarray(ball)
    past = ball[:, 0] > field.HALF_LENGTH + radius
    at = ball[jnp.argmax(past)]
    ok = (jnp.abs(at[1]) < field.GOAL_WIDTH / 2) & (at[2] + radius < field.GOAL_HEIGHT)
    return jnp.any(past) & ok


def kick(rec, ball0, skill_start, radius=field.BALL_RADIUS, contact=None):
    """Measurements of a kick trial whose skill started at ``skill_start`` (s), the ball at
    rest at ``ball0`` before it (see the fitness functions in ``envs.tasks.fitness``).
    ``contact``: the kicker's (T,) contact cycles where several robots share the ball
    (:func:`shared_contact_cycles`); else from ``rec["ball_gap"]``."""
    t = times(rec)
    raw = jnp.asarray(rec["ball"])
    ball = clip_at_end_line(raw, radius)
    gap = jnp.asarray(rec["ball_gap"])
    ball0 = jnp.asarray(ball0)
    n, first = touches(gap, skill_start, rec["ball_vel"], t, contact)
    pre = jnp.any((gap < START_CLEARANCE) & (t <= skill_start + _EPS))
    travel = jnp.linalg.norm(ball[-1, :2] - ball0[:2])
    forward = ball[-1, 0] - ball0[0]
    kicked = ~pre & (n >= 1) & (travel > MIN_KICK_TRAVEL) & (forward > BACKWARD_LIMIT)
    top = jnp.max(raw[:, 2] + radius)
    return {
        "kicked": kicked, "n_touches": n, "contact_at_start": pre,
        "kick_time": jnp.where(first >= 0, first - skill_start, 0.0),
        "dist_forward": forward, "ball_travel": travel, "ball_path": path_length(ball),
        "dist_in_air": distance_in_air(ball, OPPONENT_HEIGHT, radius),
        "dist_in_air_forward": forward_in_air(ball, OPPONENT_HEIGHT, radius),
        "max_height": top, "above_goal": top > GOAL_HEIGHT,
        "in_goal": crossed_in_goal(raw, radius),
        "fell": jnp.any(jnp.asarray(rec["fallen"], bool) & (t > skill_start + _EPS)),
    }


def kickoff(rec, ball0, touch_start, kick_start, radius=field.BALL_RADIUS):
    """Measurements of a two-robot kickoff (KickOff_Kick_Behavior): robot 0 touches, robot 1
    kicks. ``rec["ball_gaps"]`` (T, 2) and ``rec["fallen"]`` (T, 2) hold both robots' gaps
    and falls; ``touch_start`` / ``kick_start`` (s) are the two skills' starts.

    The kick's measurements are :func:`kick`'s for the kicker (its contacts only, a speed
    rise counted for the nearer robot), with ``fell`` the kicker's. Added:
    - ``touch_time`` / ``kicker_first_contact``: end of each robot's first contact cycle
      (-1: none), counted from the trial's start;
    - ``touches_before_kicker``: the toucher's separate touches before the kicker's first
      contact (a second one is the taker's double touch, which hands the kickoff over);
    - ``touch_contact_at_start``: the toucher within ``START_CLEARANCE`` of the ball at or
      before its skill's start;
    - ``touched_first``: the toucher touched the ball exactly once, in a cycle before the
      kicker's first contact, from a clear start (so ``kicked`` with ``touched_first`` is
      a touch by one robot, then a kick by another).
    """
    t = times(rec)
    gaps = jnp.asarray(rec["ball_gaps"])
    contact = shared_contact_cycles(gaps.T, rec["ball_vel"])
    _, first_kicker = touches(gaps[:, 1], 0.0, t=t, contact=contact[1])
    before = (first_kicker < 0) | (t < first_kicker - _EPS)
    n_touch, first_touch = touches(gaps[:, 0], 0.0, t=t, contact=contact[0] & before)
    pre = jnp.any((gaps[:, 0] < START_CLEARANCE) & (t <= touch_start + _EPS))
    kicker = {**rec, "ball_gap": gaps[:, 1], "fallen": jnp.asarray(rec["fallen"])[:, 1]}
    mm = kick(kicker, ball0, kick_start, radius, contact=contact[1])
    touched_first = ~pre & (n_touch == 1) & (first_touch >= 0)
    return {**mm, "touched_first": touched_first, "touch_time": first_touch,
            "kicker_first_contact": first_kicker, "touches_before_kicker": n_touch,
            "touch_contact_at_start": pre,
            "toucher_fell": jnp.any(jnp.asarray(rec["fallen"])[:, 0])}


def _wrap(a):
    return jnp.arctan2(jnp.sin(a), jnp.cos(a))


def fault_state(pose, ball, goal, dist=FAULT_DIST, angle=FAULT_ANGLE):
    """(T,) bool: Leottau et al.'s fault state (ball not in possession) per cycle, from the
    robot's ``pose`` (T, 3: x, y, heading), the ``ball`` (T, 2+) and the ``goal`` (2,):
    rho > ``dist`` or |gamma| > ``angle`` or |phi| > ``angle`` (module docstring)."""
    pose, ball = jnp.asarray(pose), jnp.asarray(ball)[:, :2]
    goal = jnp.asarray(goal)
    to_ball = ball - pose[:, :2]
    rho = jnp.linalg.norm(to_ball, axis=-1)
    bearing = jnp.arctan2(to_ball[:, 1], to_ball[:, 0])
    gamma = _wrap(bearing - pose[:, 2])
    to_goal = goal[None] - ball
    phi = _wrap(jnp.arctan2(to_goal[:, 1], to_goal[:, 0]) - bearing)
    return (rho > dist) | (jnp.abs(gamma) > angle) | (jnp.abs(phi) > angle)


def leottau_fitness(pct_speed_max, pct_fault):
    """Leottau et al.'s global fitness F = (100 - %S_Fmax + %T_FS) / 2 (lower is better)."""
    return 0.5 * (100.0 - pct_speed_max + pct_fault)


def dribble(rec, goal, start: int, speed_max=DRIBBLE_SPEED_MAX):
    """Measurements of a dribble trial whose dribbling began after cycle ``start`` (the
    settle cycles): the ball's gain toward ``goal`` (m) from the ball at the end of cycle
    ``start - 1`` (its first entry if ``start`` is 0) to the last, and Leottau et al.'s
    indices over cycles ``start``..T-1 (module docstring). ``rec`` needs ``ball`` and
    ``pose``."""
    ball = jnp.asarray(rec["ball"])[:, :2]
    goal = jnp.asarray(goal, ball.dtype)
    b0 = ball[start - 1] if start > 0 else ball[0]
    gain = jnp.linalg.norm(b0 - goal) - jnp.linalg.norm(ball[-1] - goal)
    seconds = (ball.shape[0] - start) * CYCLE
    speed = gain / seconds
    pct_speed = 100.0 * jnp.clip(speed / speed_max, 0.0, 1.0)
    fault = fault_state(jnp.asarray(rec["pose"])[start:], ball[start:], goal)
    pct_fault = 100.0 * jnp.mean(fault.astype(jnp.float32))
    return {"ball_to_goal": gain, "speed_forward": speed, "pct_speed_max": pct_speed,
            "pct_fault": pct_fault, "leottau_F": leottau_fitness(pct_speed, pct_fault)}

"""The fitness functions of the OLL article's Appendix A, as pure functions of what a trial
measured (one scenario; ``jnp.where`` for every case, so they vmap and jit).

Every failure case of the article is a branch here; the measurements come from
``envs.tasks.measure``. Distances are metres, times seconds.
"""
from __future__ import annotations

import jax.numpy as jnp


def getup(time_not_standing):
    """GetUp_*_Primitive: f = -timeNotStanding (over the 4 s window)."""
    return -jnp.asarray(time_not_standing, jnp.float32)


def kickoff_touch(fell, n_touches, ball_travel):
    """KickOff_Touch_Primitive: -1 on fall, miss (no touch) or double touch; else 10 - the
    distance the ball travelled."""
    failure = fell | (n_touches != 1)
    return jnp.where(failure, -1.0, 10.0 - ball_travel)


def kickoff_kick(kicked, in_goal, dist_forward, dist_in_air):
    """KickOff_Kick_Primitive: -1 if the ball was not kicked; 0 if it missed the goal (out, or
    over the bar); else 100 + forward distance + 2 x distance in the air."""
    score = 100.0 + dist_forward + 2.0 * dist_in_air
    return jnp.where(~kicked, -1.0, jnp.where(in_goal, score, 0.0))


def kickoff_behavior(touched_first, kicked, in_goal, dist_forward, dist_in_air):
    """KickOff_Kick_Behavior: as the kickoff kick, and -1 if the first robot did not touch the
    ball before the second robot kicked it."""
    return jnp.where(~touched_first, -1.0,
                     kickoff_kick(kicked, in_goal, dist_forward, dist_in_air))


def kick_fast(kicked, fell, dist_forward, kick_time):
    """Kick_Fast_Primitive: -1 on failure or fall; else forward distance minus the time past
    0.25 s."""
    return jnp.where(~kicked | fell, -1.0,
                     dist_forward - jnp.maximum(kick_time - 0.25, 0.0))


def kick_long(kicked, dist_forward, kick_time):
    """Kick_Long_Primitive: -1 on failure; else forward distance minus the time past 2 s."""
    return jnp.where(~kicked, -1.0, dist_forward - jnp.maximum(kick_time - 2.0, 0.0))


def kick_high(kicked, dist_in_air, kick_time):
    """Kick_High_Primitive: -1 on failure; else distance in the air above the opponents'
    height minus the time past 2 s."""
    return jnp.where(~kicked, -1.0, dist_in_air - jnp.maximum(kick_time - 2.0, 0.0))


def kick_low(kicked, above_goal, dist_forward, kick_time):
    """Kick_Low_Primitive: -1 on failure or if the ball rose above the goal's height; else
    forward distance minus the time past 2 s."""
    return jnp.where(~kicked | above_goal, -1.0,
                     dist_forward - jnp.maximum(kick_time - 2.0, 0.0))


def kick_behavior(ok, distance, approach_and_kick_time):
    """Kick_*_Behavior (T6.1-T6.4): -1 on failure (no kick; for the fast kick also a fall,
    for the low kick a ball above the goal's height); else the kick's distance minus
    max(2 t - 10, 0), t the approach-and-kick time."""
    return jnp.where(~ok, -1.0,
                     distance - jnp.maximum(2.0 * approach_and_kick_time - 10.0, 0.0))

"""Keyframe skills (envs.skills) on the Booster T1 / K1 in MuJoCo C: starts, runs, metrics.

A skill compiled for a Booster table (``load_skill("t1_kick")``: effector names are the
server's actuator names) gives joint targets and controller scales per 20 ms cycle
(envs.skills.engine); here they become one MotorCommand per cycle, the scale folded into
the target as the engine does for the Nao (q + s (t - q)), with our stand gains times
``gain_scale``. After the skill the robot holds the stand pose (stand gains).

Starts (all physical, nothing placed in a pose it could not reach):
- :func:`lie_down`: stand, pitch the robot forward (face down) or backward (face up), by
  default at 2 rad/s, optionally with a sideways roll rate, and let it fall and settle for
  3 s under a limp stand pose (gains x0.2 / x0.5); :data:`FALLS` are the (pitch rate, roll
  rate) starts the getups are measured from;
- :func:`stand_behind_ball`: stand with the torso at the skill's ``ballpose`` from the
  ball, soles on the floor; refuses a ballpose whose foot comes within 1 cm of the ball.

Metrics:
- :func:`getup_time`: the first time the torso is upright (its z axis within 30 deg of
  vertical) and above 85 % of its stand height, and stays so for 1 s; None if never;
- :func:`kick_result`: the ball's travel (x forward, y left, m) from its start.

``python -m envs.booster.skills`` prints these for the library's T1 skills.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from envs.booster import constants as BC
from envs.booster.model import BALL, TORSO, robot_colliders, stand_qpos
from envs.booster.servo import MotorCommand, stand_command
from envs.booster.sim import CYCLE, CSim

UPRIGHT_DEG = 30.0  # torso z axis within this of vertical
HEIGHT_FRACTION = 0.85  # torso origin above this share of its stand height
STAY_UP = 1.0  # s the robot must stay standing for a getup to count
CLEARANCE = 0.01  # m: foot-ball gap a kick's start must leave


def skill_targets(skill, theta=None, q0=None):
    """(targets (T, H) rad, scales (T, H)) of a compiled skill from joint angles q0 (engine
    order = actuator order): the cycles a run with ``theta`` commands
    (``envs.skills.engine.skill_table``), as in the MJX trials and the agent."""
    from envs.skills import engine as E

    t, s = E.skill_table(skill, theta, q0)
    return np.asarray(t, np.float64), np.asarray(s, np.float64)


def command(robot: str, target, scale, q, gain_scale: float = 1.0) -> MotorCommand:
    """One cycle's command: the scale folded into the target, stand gains x gain_scale."""
    base = stand_command(robot)
    return base.replace(q=q + scale * (target - q), kp=base.kp * gain_scale,
                        kd=base.kd * gain_scale)


def torso_up(sim: CSim) -> float:
    """z component of the torso's z axis (1: upright)."""
    return float(sim.d.xmat[sim.torso][8])


# (pitch rate, roll rate) rad/s of the falls the getups start from: pushes of different
# strength, straight and with a sideways tilt either way
FALLS = ((2.0, 0.0), (1.0, 0.0), (3.0, 0.0), (2.0, 1.0), (2.0, -1.0),
         (1.5, 0.5), (2.5, -0.5), (3.0, 1.0))


def lie_down(sim: CSim, face_down: bool, seconds: float = 3.0, pitch_rate: float = 2.0,
             roll_rate: float = 0.0) -> None:
    """Fall from the stand onto the front or the back and come to rest (see module doc)."""
    sim.reset()
    sim.d.qvel[4] = pitch_rate if face_down else -pitch_rate  # torso free joint: about y
    sim.d.qvel[3] = roll_rate  # about x: a sideways tilt
    base = stand_command(sim.robot)
    sim.run(seconds, base.replace(kp=base.kp * 0.2, kd=base.kd * 0.5))
    fwd_z = sim.d.xmat[sim.torso][6]  # z component of the torso's x (forward) axis
    if abs(torso_up(sim)) > 0.5 or (fwd_z < 0) != face_down:
        raise RuntimeError(f"{sim.robot} did not come to lie face {'down' if face_down else 'up'}"
                           f" (torso up {torso_up(sim):.2f}, forward z {fwd_z:.2f})")


def _ball_adr(m) -> int:
    return int(m.jnt_qposadr[m.joint("ball-root").id])


def ball_pos(sim: CSim) -> np.ndarray:
    return sim.d.xpos[sim.m.body(BALL).id].copy()


def foot_ball_gap(sim: CSim) -> float:
    """Smallest distance (m) between the ball and any robot collider."""
    m, d = sim.m, sim.d
    ball = m.geom(BALL).id
    return min(mujoco.mj_geomDistance(m, d, g, ball, 1.0, None) for g in robot_colliders(m))


def stand_behind_ball(sim: CSim, offset, ball_xy=(1.0, 0.0)) -> None:
    """Stand pose, soles on the floor, torso at ball + (x, y) facing yaw theta (offset =
    the skill's ball_offset: m, m, rad); the ball at rest on the floor at ball_xy."""
    x, y, th = (float(v) for v in offset)
    q = stand_qpos(sim.m, sim.robot)
    root = sim.m.jnt_qposadr[sim.m.body(TORSO).jntadr[0]]
    q[root:root + 2] = (ball_xy[0] + x, ball_xy[1] + y)
    q[root + 3:root + 7] = (math.cos(th / 2), 0.0, 0.0, math.sin(th / 2))
    b = _ball_adr(sim.m)
    q[b:b + 3] = (ball_xy[0], ball_xy[1], 0.11)
    q[b + 3:b + 7] = (1.0, 0.0, 0.0, 0.0)
    sim.reset(q)
    gap = foot_ball_gap(sim)
    if gap < CLEARANCE:
        raise ValueError(f"ballpose ({x:.3f}, {y:.3f}) puts the robot {gap * 100:.1f} cm from "
                         f"the ball: at least {CLEARANCE * 100:.0f} cm needed")


def run_skill(sim: CSim, skill, theta=None, hold: float = 2.0, gain_scale: float = 1.0,
              null: bool = False, after=None) -> dict:
    """Run a skill from the current state, then hold the stand pose for `hold` s. null=True
    holds the stand pose throughout instead (the null policy, same length). ``after``:
    the command after the skill instead, ``after(sim) -> MotorCommand`` each cycle. Per
    cycle: time, torso position, torso up (z of its z axis), ball position (if any)."""
    tgt, scl = skill_targets(skill, theta, sim.q)
    n_hold = round(hold / CYCLE)
    has_ball = any(sim.m.body(i).name == BALL for i in range(sim.m.nbody))
    out = {"t": [], "torso_pos": [], "up": [], "ball": []}
    for k in range(len(tgt) + n_hold):
        if null or (k >= len(tgt) and after is None):
            cmd = stand_command(sim.robot)
        elif k >= len(tgt):
            cmd = after(sim)
        else:
            cmd = command(sim.robot, tgt[k], scl[k], sim.q, gain_scale)
        sim.step(cmd)
        out["t"].append((k + 1) * CYCLE)
        out["torso_pos"].append(sim.torso_pos)
        out["up"].append(torso_up(sim))
        out["ball"].append(ball_pos(sim) if has_ball else np.zeros(3))
    out = {k: np.array(v) for k, v in out.items()}
    out["skill_cycles"] = len(tgt)
    return out


def standing(trace: dict, robot: str) -> np.ndarray:
    """Per cycle: torso upright and above the height band."""
    z0 = stand_height(robot)
    return (trace["up"] >= math.cos(math.radians(UPRIGHT_DEG))) & (
        trace["torso_pos"][:, 2] >= HEIGHT_FRACTION * z0)


def getup_time(trace: dict, robot: str):
    """First time (s) from which the robot stands for STAY_UP s without a break; None."""
    ok = standing(trace, robot)
    n = round(STAY_UP / CYCLE)
    for k in range(len(ok) - n + 1):
        if ok[k:k + n].all():
            return float(trace["t"][k])
    return None


def kick_result(trace: dict, start) -> dict:
    """Ball travel from `start` at the end of the trace: x forward, y left, distance (m)."""
    d = trace["ball"][-1] - np.asarray(start)
    return {"x": float(d[0]), "y": float(d[1]), "distance": float(np.hypot(d[0], d[1]))}


_STAND_Z: dict = {}


def stand_height(robot: str) -> float:
    """Torso origin height (m) of our stand pose, soles on the floor."""
    if robot not in _STAND_Z:
        from envs.booster.model import build_model

        m = build_model(robot)
        d = mujoco.MjData(m)
        d.qpos[:] = stand_qpos(m, robot)
        mujoco.mj_kinematics(m, d)
        _STAND_Z[robot] = float(d.xpos[m.body(TORSO).id][2])
    return _STAND_Z[robot]


def measure_getup(robot: str, name: str, face_down: bool, theta=None, null=False,
                  hold: float = 2.0, fall=(2.0, 0.0), skill=None, sim=None) -> dict:
    """Lie down after the fall `fall` (pitch rate, roll rate), run the library getup `name`
    (or the compiled `skill`), report the getup time and the trace."""
    from envs.booster.model import build_model
    from envs.skills.compiler import load_skill

    skill = load_skill(name, robot=robot) if skill is None else skill
    sim = CSim(build_model(robot), robot) if sim is None else sim
    lie_down(sim, face_down, pitch_rate=fall[0], roll_rate=fall[1])
    tr = run_skill(sim, skill, theta, hold=hold, null=null)
    return {"getup_time": getup_time(tr, robot), "skill_s": tr["skill_cycles"] * CYCLE,
            "trace": tr}


def measure_kick(robot: str, name: str, theta=None, null=False, hold: float = 2.0,
                 which: str | None = None) -> dict:
    """Stand at the kick's ballpose, run it, report the ball's travel and whether the robot
    is still standing at the end."""
    from envs.booster.model import build_model
    from envs.skills.compiler import load_skill

    skill = load_skill(name, robot=robot, which=which)
    sim = CSim(build_model(robot, with_ball=True), robot)
    th = skill.defaults if theta is None else np.asarray(theta)
    stand_behind_ball(sim, skill.tables_numpy(th)[1])
    start = ball_pos(sim)
    tr = run_skill(sim, skill, th, hold=hold, null=null)
    return {**kick_result(tr, start), "standing_at_end": bool(standing(tr, robot)[-1]),
            "gap_at_start": foot_ball_gap_at(robot, skill, th), "trace": tr}


def foot_ball_gap_at(robot: str, skill, theta=None) -> float:
    """The start gap (m) between the robot and the ball at the skill's ballpose."""
    from envs.booster.model import build_model

    sim = CSim(build_model(robot, with_ball=True), robot)
    th = skill.defaults if theta is None else np.asarray(theta)
    sim.reset()
    off = skill.tables_numpy(th)[1]
    try:
        stand_behind_ball(sim, off)
    except ValueError:
        pass
    return foot_ball_gap(sim)


GETUP_WINDOW = 6.0  # s: lying -> standing (for STAY_UP s) within this


def getup_times(robot: str, name: str, face_down: bool, falls=FALLS, theta=None) -> list:
    """Getup time (s, or None) from each fall; traces run to GETUP_WINDOW + STAY_UP s."""
    from envs.booster.model import build_model
    from envs.skills.compiler import load_skill

    skill = load_skill(name, robot=robot)
    sim = CSim(build_model(robot), robot)
    n = len(skill_targets(skill, theta, sim.q)[0])
    hold = max(GETUP_WINDOW + STAY_UP - n * CYCLE, 0.0)
    return [measure_getup(robot, name, face_down, theta, hold=hold, fall=f, skill=skill,
                          sim=sim)["getup_time"] for f in falls]


if __name__ == "__main__":
    import time

    for rob in BC.ACTUATORS:
        for nm, down in ((f"{rob.lower()}_getup_front", True), (f"{rob.lower()}_getup_back", False)):
            try:
                t0 = time.time()
                ts = getup_times(rob, nm, down)
            except FileNotFoundError:
                continue
            print(nm, "getup times (s) from the falls", FALLS, ":", ts, "wall",
                  round(time.time() - t0, 2), "s")
        try:
            t0 = time.time()
            r = measure_kick(rob, f"{rob.lower()}_kick")
        except FileNotFoundError:
            continue
        print(f"{rob.lower()}_kick", {k: v for k, v in r.items() if k != "trace"}, "wall",
              round(time.time() - t0, 2), "s")

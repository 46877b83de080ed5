"""MuJoCo C replays of the T1 getup and kick tasks: the held-out check of a learned skill
outside MJX, scored by the SAME functions as the training trials (``getup.score``,
``kick.score``), so a replay's fitness is the task's fitness measured in MuJoCo C.

The starts are ``envs.booster.skills``' own: :func:`getup` lies the robot down with
``skills.lie_down`` (the fall simulated from the stand, as the MJX trial does, here at
lie_down's default push) and runs the skill with ``skills.run_skill``; :func:`kick` stands
it at the skill's ballpose with ``skills.stand_behind_ball`` (which refuses a start closer
than 1 cm to the ball), stands still for the task's ``settle`` s, then kicks with
``skills.command`` (the controller scale folded into the target), recording what
``envs.tasks.measure.kick`` reads (ball, its velocity, the collider-ball gap from
``skills.foot_ball_gap``). ``null=True`` holds the stand pose instead: the null policy.

Skill parameters ``theta`` are the skill's own vector (``load_skill(...).defaults`` layout:
for the kick the keyframe values then the ballpose offsets), e.g. a run's learned block
values.
"""
from __future__ import annotations

import numpy as np

from envs.booster import skills as CS
from envs.booster.tasks import common


def getup(face_down: bool = True, theta=None, null: bool = False, window: float | None = None,
          skill: str | None = None) -> dict:
    """Lie down (``skills.lie_down``), run the getup (or hold the stand: ``null``) for the
    task's window, score it with ``getup.score``; {fitness, measurements, trace}."""
    from envs.booster.model import build_model
    from envs.booster.sim import CSim
    from envs.booster.tasks import getup as G
    from envs.skills.compiler import load_skill

    window = G.WINDOW if window is None else window
    name = skill or ("t1_getup_front" if face_down else "t1_getup_back")
    sk = load_skill(name, robot=common.ROBOT)
    sim = CSim(build_model(common.ROBOT), common.ROBOT)
    CS.lie_down(sim, face_down)
    n_skill = len(CS.skill_targets(sk, theta, sim.q)[0])
    hold = max(window - n_skill * common.CYCLE, 0.0) + common.CYCLE
    trace = CS.run_skill(sim, sk, theta, hold=hold, null=null)
    f, m = G.score(common.standing(trace), 0.0, window)
    return {"fitness": float(f), **{k: np.asarray(v).item() for k, v in m.items()},
            "trace": trace}


def kick(theta=None, null: bool = False, settle: float = 0.2, seconds: float = 3.0,
         fall_penalty: float = 1.0, skill: str = "t1_kick") -> dict:
    """Stand behind the ball at the skill's ballpose, settle, kick (or hold: ``null``) for
    ``seconds``, score it with ``kick.score``; {fitness, measurements, start_gap, record}."""
    from envs.booster.model import BALL, build_model
    from envs.booster.servo import stand_command
    from envs.booster.sim import CSim
    from envs.booster.tasks import kick as K
    from envs.skills.compiler import load_skill

    sk = load_skill(skill, robot=common.ROBOT)
    th = sk.defaults if theta is None else np.asarray(theta, np.float64)
    sim = CSim(build_model(common.ROBOT, with_ball=True), common.ROBOT)
    CS.stand_behind_ball(sim, sk.tables_numpy(th)[1])
    ball_v = int(sim.m.jnt_dofadr[sim.m.joint("ball-root").id])
    radius = float(sim.m.geom_size[sim.m.geom(BALL).id][0])
    ball0, start_gap = CS.ball_pos(sim), CS.foot_ball_gap(sim)
    n_settle = round(settle / common.CYCLE)
    n_kick = round(seconds / common.CYCLE)
    stand = stand_command(common.ROBOT)
    rec = {k: [] for k in ("ball", "ball_vel", "ball_gap", "up", "torso_pos")}
    tgt = scl = None
    for k in range(n_settle + n_kick):
        if k == n_settle:
            tgt, scl, _ = CS.skill_targets(sk, th, sim.q)
        i = k - n_settle
        if null or tgt is None or i >= len(tgt):
            cmd = stand
        else:
            cmd = CS.command(common.ROBOT, tgt[i], scl[i], sim.q)
        sim.step(cmd)
        rec["ball"].append(CS.ball_pos(sim))
        rec["ball_vel"].append(sim.d.qvel[ball_v:ball_v + 3].copy())
        rec["ball_gap"].append(CS.foot_ball_gap(sim))
        rec["up"].append(CS.torso_up(sim))
        rec["torso_pos"].append(sim.torso_pos)
    rec = {k: np.asarray(v, np.float32) for k, v in rec.items()}
    f, m = K.score(rec, ball0, n_settle * common.CYCLE, radius, fall_penalty)
    return {"fitness": float(f), **{k: np.asarray(v).item() for k, v in m.items()},
            "start_gap": start_gap, "record": rec}

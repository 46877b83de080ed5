"""MuJoCo C replays of the T1 getup and kick tasks: the held-out check of a learned skill
outside MJX, scored by the SAME functions as the training trials (``getup.score``,
``kick.score``), so a replay's fitness is the task's fitness measured in MuJoCo C.

:func:`getup_task` replays the getup task's own scenarios trial for trial (the MJX
sampler's starts and model draws, the MJX trial's policy: :func:`getup_trial`);
``scripts/eval_layer.py --mujoco-c`` prints it beside the MJX evaluation.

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

import concurrent.futures
import functools
import multiprocessing
import os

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

    window = G.WINDOW if window is None else window
    name = skill or ("t1_getup_front" if face_down else "t1_getup_back")
    sk = library_skill(name)
    sim = CSim(build_model(common.ROBOT), common.ROBOT)
    CS.lie_down(sim, face_down)
    n_skill = len(CS.skill_targets(sk, theta, sim.q)[0])
    hold = max(window - n_skill * common.CYCLE, 0.0) + common.CYCLE
    trace = CS.run_skill(sim, sk, theta, hold=hold, null=null)
    f, m = G.score(common.standing(trace), 0.0, window)
    return {"fitness": float(f), **{k: np.asarray(v).item() for k, v in m.items()},
            "trace": trace}


def getup_trial(cfg, theta, qpos, qvel, model=None, null: bool = False,
                trace: bool = False, after=None) -> dict:
    """One getup task trial in MuJoCo C from a start of the MJX task's sampler (the pushed
    stand, before the fall), with the MJX trial's policy: limp until the torso turns slower
    than ``cfg.still_rate`` (no sooner than ``min_fall`` s, at the latest ``max_fall`` s),
    then the skill (``theta``: its own vector; ``null``: no skill), then the task's
    after-skill stand; scored by ``getup.score`` over the same cycles. ``cfg``: the task's
    resolved ``T1GetupConfig``; ``model``: a MuJoCo C model (default: the server's). ``trace``: also
    return the per-cycle record (``up``, ``torso_pos``, ``forward_tilt``: the torso z axis'
    horizontal component along its heading, positive leaning forward; ``skill``: the skill
    was commanding) and the cycle the skill ended (``skill_end``), for :func:`anatomy`.
    ``after``: the command once the skill has ended, ``after(sim) -> MotorCommand`` (default:
    the task's, ``common.after_skill_targets`` with the config's crouch and ankle gains), to
    try other ways of staying up in C."""
    from envs.booster.model import build_model
    from envs.booster.servo import stand_command
    from envs.booster.sim import CSim
    from envs.booster.tasks import getup as G

    sk = library_skill(cfg.skill)
    th = sk.defaults if theta is None else np.asarray(theta, np.float64)
    sim = CSim(model if model is not None else build_model(common.ROBOT), common.ROBOT)
    sim.reset(np.asarray(qpos, np.float64))
    sim.d.qvel[:] = np.asarray(qvel, np.float64)
    n_fall, n_min = round(cfg.max_fall / common.CYCLE), round(cfg.min_fall / common.CYCLE)
    n_cycles = n_fall + round(cfg.window / common.CYCLE)
    stand = stand_command(common.ROBOT)
    limp = stand.replace(kp=stand.kp * cfg.fall_kp_scale, kd=stand.kd * cfg.fall_kd_scale)
    root_v = int(sim.m.jnt_dofadr[sim.m.body(sim.torso).jntadr[0]])
    start, lying, tgt, k = n_fall, False, None, 0
    rec = {"up": [], "torso_pos": [], "forward_tilt": [], "skill": []}
    for cyc in range(n_cycles):
        if tgt is None:
            still = np.linalg.norm(sim.d.qvel[root_v + 3:root_v + 6]) < cfg.still_rate
            if (cyc >= n_min and still) or cyc >= n_fall:
                start, lying = cyc, abs(CS.torso_up(sim)) < G.LYING_UP
                tgt, scl = CS.skill_targets(sk, th, sim.q)
        skilled = tgt is not None and not null and k < len(tgt)
        if tgt is None:
            cmd = limp
        elif not skilled:
            cmd = after(sim) if after is not None and not null else (
                common.after_skill_command_c(sim, cfg.after_crouch_deg, cfg.after_lean_gain,
                                             cfg.after_rate_gain))
        else:
            cmd, k = CS.command(common.ROBOT, tgt[k], scl[k], sim.q), k + 1
        sim.step(cmd)
        rec["up"].append(CS.torso_up(sim))
        rec["torso_pos"].append(sim.torso_pos)
        rec["forward_tilt"].append(_forward_tilt(sim.d.xmat[sim.torso]))
        rec["skill"].append(skilled)
    rec = {key: np.asarray(v, np.float32) for key, v in rec.items()}
    f, m = G.score(common.standing(rec), start * common.CYCLE if lying else -1.0, cfg.window)
    out = {"fitness": float(f), "time_not_standing": float(m["time_not_standing"]),
           "standing_at_end": float(m["standing_at_end"]), "lying_at_start": float(lying),
           "skill_start": start * common.CYCLE}  # the MJX trial's measurements
    if trace:
        out["trace"] = dict(rec, skill=rec["skill"] > 0.5, standing=np.asarray(
            common.standing(rec)), start=start, skill_end=start + int(rec["skill"].sum()))
    return out


def _forward_tilt(xmat) -> float:
    """``common.forward_tilt`` of a MuJoCo C body's flat ``xmat``."""
    return float(common.forward_tilt(np.asarray(xmat).reshape(3, 3)))


def getup_task(cfg, sample_start, block: slice, theta, key, n_scenarios: int,
               null: bool = False, processes: int | None = None, trace: bool = False,
               after=None) -> dict:
    """The getup task's scenarios replayed in MuJoCo C, trial for trial: the keys
    ``common.mean_over_scenarios`` splits from ``key``, each scenario's start from the MJX
    task's ``sample_start`` and its model draws (``common.scenario_noise``) applied to the
    server's model. ``theta``: the registry vector (``block`` its skill's slice). Returns
    the MJX evaluation's keys (means; ``fitness_min`` / ``fitness_max``) and ``per_scenario``
    fitness. ``processes``: trials run in that many spawned processes (default: one per CPU
    core, at most one per scenario; 1: in this process); the result is the same. ``trace``:
    also ``anatomy``, :func:`anatomy` of each trial. ``after``: as :func:`getup_trial`'s (a
    picklable callable, e.g. a ``functools.partial`` of a module-level function)."""
    return getup_task_population(cfg, sample_start, block, np.asarray(theta)[None], key,
                                 n_scenarios, null, processes, trace, after)[0]


def getup_task_population(cfg, sample_start, block: slice, thetas, key, n_scenarios: int,
                          null: bool = False, processes: int | None = None,
                          trace: bool = False, after=None, pool=None) -> list[dict]:
    """:func:`getup_task` for each row of ``thetas`` (P, n), every candidate on the same
    scenarios (as an MJX generation), all P x n_scenarios trials in one map; ``pool``: an
    executor to reuse (e.g. a search's, spawned once), else one is made as
    :func:`getup_task` says. One dict per candidate."""
    import jax

    thetas = np.atleast_2d(np.asarray(thetas, np.float64))
    keys = jax.random.split(key, n_scenarios)
    start = jax.jit(sample_start)
    starts = []
    for k in keys:
        q, v = (np.asarray(a, np.float64) for a in start(k))
        f, s = (float(a) for a in common.scenario_noise(k, cfg))
        starts.append((q, v, f, s))
    jobs = [(cfg, th[block], q, v, f, s, null, trace, after)
            for th in thetas for q, v, f, s in starts]
    n = min(processes or os.cpu_count() or 1, len(jobs))
    if pool is not None:
        trials = list(pool.map(_getup_job, jobs))
    elif n <= 1:
        trials = [_getup_job(j) for j in jobs]
    else:
        ctx = multiprocessing.get_context("spawn")  # never fork a process that holds jax
        with concurrent.futures.ProcessPoolExecutor(n, mp_context=ctx) as own:
            trials = list(own.map(_getup_job, jobs))
    results = []
    for i in range(len(thetas)):
        mine = trials[i * n_scenarios:(i + 1) * n_scenarios]
        out = {k: float(np.mean([t[k] for t in mine])) for k in mine[0] if k != "trace"}
        per = [t["fitness"] for t in mine]
        if trace:
            out["anatomy"] = [anatomy(t["trace"], cfg.window) for t in mine]
        results.append(dict(out, fitness_min=min(per), fitness_max=max(per),
                            per_scenario=per))
    return results


def anatomy(trace: dict, window: float) -> dict:
    """How one traced getup trial went, in s from the skill's start: when the robot first
    stood in the scoring window (``first_standing``; None: never), when the skill ended,
    when it first stopped standing after first standing (``lost``; None: never), its
    forward tilt then (sin of the lean, negative: backward), and the longest standing
    stretch. Why: a getup that never rises and one that rises and topples need different
    fixes."""
    st, start = trace["standing"], trace["start"]
    n = len(st)
    win = np.zeros(n, bool)
    win[start:min(start + round(window / common.CYCLE), n)] = True
    up = st & win

    def rel(i):  # cycle i ends at (i + 1) CYCLE
        return round((i + 1 - start) * common.CYCLE, 2)

    first = int(np.argmax(up)) if up.any() else None
    lost = None
    if first is not None:
        down = np.flatnonzero(win[first:] & ~st[first:])
        lost = first + int(down[0]) if len(down) else None
    longest, run = 0, 0
    for v in up[win]:
        run = run + 1 if v else 0
        longest = max(longest, run)
    return {"first_standing": None if first is None else rel(first),
            "skill_end": round((trace["skill_end"] - start) * common.CYCLE, 2),
            "lost": None if lost is None else rel(lost),
            "tilt_when_lost": (None if lost is None
                               else round(float(trace["forward_tilt"][lost]), 3)),
            "longest_standing": round(longest * common.CYCLE, 2),
            "standing_at_end": bool(up[win][-1]) if win.any() else False}


@functools.cache
def library_skill(name: str):
    """The T1 library skill ``name``, loaded once per process: the engine compiles its
    target table once per skill object, so a fresh load per trial compiled (and kept) a
    new program every trial (memory that grows with every trial). Read only:
    ``theta`` is passed beside it."""
    from envs.skills.compiler import load_skill

    return load_skill(name, robot=common.ROBOT)


@functools.cache
def _server_model():
    from envs.booster.model import build_model

    return build_model(common.ROBOT)


def _getup_job(job) -> dict:
    """One :func:`getup_trial` of ``getup_task``, in the server's model with the scenario's
    friction and mass factors (a top-level function: spawned workers import it)."""
    cfg, th, q, v, f, s, null, trace, after = job
    base = _server_model()
    model = base if f == s == 1.0 else common.perturbed_model_c(base, f, s)
    return getup_trial(cfg, th, q, v, model=model, null=null, trace=trace, after=after)


def kick(theta=None, null: bool = False, settle: float = 0.2, seconds: float = 3.0,
         fall_penalty: float = 1.0, skill: str = "t1_kick") -> dict:
    """Stand behind the ball at the skill's ballpose, settle, kick (or hold: ``null``) for
    ``seconds``, score it with ``kick.score``; {fitness, measurements, start_gap, record}."""
    from envs.booster.model import BALL, build_model
    from envs.booster.servo import stand_command
    from envs.booster.sim import CSim
    from envs.booster.tasks import kick as K

    sk = library_skill(skill)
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
            tgt, scl = CS.skill_targets(sk, th, sim.q)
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

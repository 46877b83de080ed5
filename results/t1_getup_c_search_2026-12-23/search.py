"""Exploration record (not project code): CMA-ES (evosax) over a T1 getup's 40 keyframe
values in MuJoCo C, scored by the task's own measurement (envs.booster.tasks.getup.score),
and the replay check of a candidate. See README.md for the three phases run with it.

    python search.py search back|front GENS POP STARTS [--from FILE.json] [--sigma S]
    python search.py check back|front STARTS [FILE.json [theta|mean]]   (no file: library)

STARTS: rested3 (phase 1's lie_down falls), rested6 / rested8 (the first 6 / all 8 of
envs.booster.skills.FALLS), taskN:SEED (N of the T1 task's own starts: a push under the
limp pose, the skill from the first cycle after 1 s with the torso slower than 0.5 rad/s).
"""
import argparse
import json
import os
import time

import mujoco
import numpy as np

from envs.booster import constants as C
from envs.booster import skills as CS
from envs.booster.model import build_model
from envs.booster.servo import MotorCommand
from envs.booster.sim import CSim
from envs.booster.tasks import common
from envs.booster.tasks import getup as G
from envs.skills.compiler import load_skill

HERE = os.path.dirname(os.path.abspath(__file__))
PHASE1_FALLS = [(2.0, 0.0), (1.0, 0.0), (3.0, 0.5)]


def make_starts(m, face, kind):
    """[(label, qpos, qvel)] of the lying (or falling) states a getup starts from."""
    out = []
    if kind.startswith("rested"):
        falls = {"rested3": PHASE1_FALLS, "rested6": list(CS.FALLS[:6]),
                 "rested8": list(CS.FALLS)}[kind]
        for p, r in falls:
            sim = CSim(m, "T1")
            CS.lie_down(sim, face, pitch_rate=p, roll_rate=r)
            out.append((f"lie_down {p}/{r}", sim.d.qpos.copy(), sim.d.qvel.copy()))
        return out
    n, seed = kind[len("task"):].split(":")
    rng = np.random.default_rng(int(seed))
    kp, kd = C.stand_gains("T1")
    limp = MotorCommand(q=C.stand_pose("T1"), kp=kp * 0.2, kd=kd * 0.5)
    for _ in range(int(n)):
        sim = CSim(m, "T1")
        sim.reset()
        pitch, roll = rng.uniform(1.5, 3.0), rng.uniform(-0.8, 0.8)
        sim.d.qvel[4] = pitch if face else -pitch
        sim.d.qvel[3] = roll
        for k in range(100):
            sim.step(limp)
            if k + 1 >= 50 and np.linalg.norm(sim.d.qvel[3:6]) < 0.5:
                break
        out.append((f"push {pitch:.2f}/{roll:.2f}, skill at {(k + 1) * 0.02:.2f} s",
                    sim.d.qpos.copy(), sim.d.qvel.copy()))
    return out


def trial(m, sk, theta, qpos, qvel):
    """(fitness, standing at the end, getup time) of the skill from one start."""
    sim = CSim(m, "T1")
    sim.d.qpos[:], sim.d.qvel[:] = qpos, qvel
    mujoco.mj_forward(sim.m, sim.d)
    n_skill = len(CS.skill_targets(sk, theta, sim.q)[0])
    tr = CS.run_skill(sim, sk, theta, hold=max(G.WINDOW - n_skill * common.CYCLE, 0.0)
                      + common.CYCLE)
    f, mm = G.score(common.standing(tr), 0.0, G.WINDOW)
    return float(f), bool(mm["standing_at_end"]), CS.getup_time(tr, "T1")


def search(sk, m, starts, gens, pop, d0, sigma, out_path):
    import jax
    import jax.numpy as jnp
    from evosax.algorithms import CMA_ES

    def score(theta):
        per = [trial(m, sk, theta, q, v)[0] for _, q, v in starts]
        return float(np.mean(per)), per

    lo, hi, sc = sk.lower, sk.upper, sk.scales
    es = CMA_ES(population_size=pop, solution=jnp.zeros(len(d0)))
    params = es.default_params.replace(std_init=sigma)
    key = jax.random.PRNGKey(0)
    state = es.init(key, jnp.zeros(len(d0)), params)
    f0, per0 = score(d0)
    print("start", f0, per0, flush=True)
    best, t = (f0, d0, per0), time.time()
    for g in range(gens):
        key, ka, kt = jax.random.split(key, 3)
        z, state = es.ask(ka, state, params)
        raw = d0 + np.asarray(z) * sc
        th = np.clip(raw, lo, hi)
        fs = []
        for i in range(pop):
            f, per = score(th[i])
            fs.append(f)
            if f > best[0]:
                best = (f, th[i].copy(), per)
        pen = np.sum((raw - th) ** 2 / sc ** 2, axis=1)  # outside the box: penalised
        state, _ = es.tell(kt, z, -(np.asarray(fs) - pen), state, params)
        mean_th = np.clip(d0 + np.asarray(state.mean) * sc, lo, hi)
        print(g, round(float(np.mean(fs)), 3), round(max(fs), 3), "best", round(best[0], 3),
              best[2], round(time.time() - t), flush=True)
        with open(out_path, "w") as f:
            json.dump({"best": best[0], "per": best[2], "theta": best[1].tolist(),
                       "mean": mean_th.tolist(), "names": list(sk.param_names)}, f)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["search", "check"])
    p.add_argument("getup", choices=["back", "front"])
    p.add_argument("rest", nargs="*")
    p.add_argument("--from", dest="start_file")
    p.add_argument("--sigma", type=float, default=1.0)
    a = p.parse_args()
    name = f"t1_getup_{a.getup}"
    sk, m, face = load_skill(name, robot="T1"), build_model("T1"), a.getup == "front"
    if a.mode == "search":
        gens, pop, kind = int(a.rest[0]), int(a.rest[1]), a.rest[2]
        d0 = sk.defaults if a.start_file is None else \
            np.asarray(json.load(open(a.start_file))["theta"])
        search(sk, m, make_starts(m, face, kind), gens, pop, d0, a.sigma,
               os.path.join(HERE, f"out_{name}.json"))
        return
    kind = a.rest[0]
    theta = sk.defaults if len(a.rest) < 2 else \
        np.asarray(json.load(open(a.rest[1]))[a.rest[2] if len(a.rest) > 2 else "theta"])
    res = [(label, *trial(m, sk, theta, q, v)) for label, q, v in make_starts(m, face, kind)]
    for r in res:
        print(r)
    print("mean", round(float(np.mean([r[1] for r in res])), 3), "standing at end",
          sum(r[2] for r in res), "of", len(res))


if __name__ == "__main__":
    main()

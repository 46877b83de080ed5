"""Exploration record (not project code): CMA-ES (evosax) over some of the K1 walk set's
values in MuJoCo C (envs.booster.walk.walk_in_c: the engine, the server's PD law, our
model), scored by forward progress under a forward request, to find a hand-tuned starting
set that walks forward (envs/walk_params/k1.txt did not: it pitched over within 2-5 s).

    python search.py search GENS POP [--seed S] [--vx V] [--cycles N] [--out FILE.json]
    python search.py check FILE.json [--vx V] [--cycles N]

Score of one trial (maximised; evosax minimises its negative): the torso's forward
progress along the start heading (m) until the end or the first cycle the torso is below
Z_MIN (then -1 and the progress so far), minus 0.5 |sideways drift| (m) and 0.3 |yaw drift|
(rad). Two requests per candidate (VX and VX / 2) are averaged. With --turn, a third trial
(0.5 rad/s turn on the spot for 4 s) adds min(yaw turned, 2 rad) / 2 minus the drift (m),
-1 if it fell. --from FILE.json starts the search at that search's mean (--sigma scales the
initial step).
"""
import argparse
import json
import os
import time

import numpy as np

from envs import walk
from envs.booster import walk as bw
from envs.booster.model import build_model

HERE = os.path.dirname(os.path.abspath(__file__))
Z_MIN = 0.40  # the K1's torso stands at 0.50 m
# the searched values and their ranges (release units: mm, rad, s; BOUNDS-style scales)
SPACE = {
    "walk_height": (380.0, 450.0, 10.0),
    "step_height": (5.0, 50.0, 8.0),
    "shift_amount": (0.0, 25.0, 4.0),
    "phase_length": (0.08, 0.22, 0.02),
    "default_com_pos_x": (-40.0, 40.0, 8.0),
    "fwd_offset": (-25.0, 25.0, 5.0),
    "swing_ankle_offset": (-0.15, 0.15, 0.03),
    "pid_tilt": (-0.6, 0.6, 0.1),
    "pid_com_x": (-0.5, 1.5, 0.3),
    "fraction_moving": (0.3, 0.9, 0.1),
    "fraction_in_air": (0.5, 1.2, 0.1),
}
NAMES = list(SPACE)
LO = np.array([SPACE[k][0] for k in NAMES])
HI = np.array([SPACE[k][1] for k in NAMES])
SCALE = np.array([SPACE[k][2] for k in NAMES])


def params_of(base: dict, x) -> walk.WalkParams:
    d = dict(base)
    d.update({k: float(v) for k, v in zip(NAMES, np.clip(x, LO, HI))})
    return walk.WalkParams.from_dict(d)


def trial(m, eng, p, vx, cycles):
    out = bw.walk_in_c("K1", p, np.tile((vx, 0.0, 0.0), (cycles, 1)), eng=eng, m=m)
    z = out["pos"][:, 2]
    low = np.flatnonzero(z < Z_MIN)
    end = int(low[0]) if low.size else len(z) - 1
    yaw0 = out["start_yaw"]
    fwd = np.array([np.cos(yaw0), np.sin(yaw0)])
    d = out["pos"][end, :2] - out["start_pos"][:2]
    progress = float(d @ fwd)
    side = float(d @ np.array([-fwd[1], fwd[0]]))
    dyaw = float(out["yaw"][end] - yaw0)
    score = progress - 0.5 * abs(side) - 0.3 * abs(dyaw) - (1.0 if low.size else 0.0)
    return score, {"progress": progress, "side": side, "dyaw": dyaw, "fell": bool(low.size),
                   "fell_at_s": float(out["t"][end]) if low.size else None}


def turn_trial(m, eng, p):
    out = bw.walk_in_c("K1", p, np.tile((0.0, 0.0, 0.5), (200, 1)), eng=eng, m=m)
    s = bw.summary(out, Z_MIN)
    drift = float(np.hypot(s["dx"], s["dy"]))
    score = min(s["dyaw"], 2.0) / 2.0 - drift - (0.0 if s["upright"] else 1.0)
    return score, {"dyaw": s["dyaw"], "drift": drift, "fell": not s["upright"]}


def evaluate(m, eng, base, x, vx, cycles, turn=False):
    p = params_of(base, x)
    rows = [trial(m, eng, p, v, cycles) for v in (vx, vx / 2)]
    if turn:
        rows.append(turn_trial(m, eng, p))
    return float(np.mean([r[0] for r in rows])), [r[1] for r in rows]


def search(args):
    import jax
    import jax.numpy as jnp
    from evosax.algorithms import CMA_ES

    m, eng = build_model("K1"), walk.WalkEngine.for_robot("K1")
    base = walk.walk_param_dict("K1")
    x0 = np.array([base[k] for k in NAMES], np.float64)
    if args.start:
        with open(args.start) as f:
            x0 = np.array(json.load(f)["mean"], np.float64)
    # search in scaled units: z = (x - x0) / SCALE
    strat = CMA_ES(population_size=args.pop, solution=jnp.zeros(len(NAMES)))
    sp = strat.default_params
    key = jax.random.PRNGKey(args.seed)
    key, k0 = jax.random.split(key)
    sp = sp.replace(std_init=args.sigma)
    state = strat.init(k0, jnp.zeros(len(NAMES)), sp)
    best, log = (-np.inf, None, None), []
    for g in range(args.gens):
        t0 = time.time()
        key, ka, kt = jax.random.split(key, 3)
        z, state = strat.ask(ka, state, sp)
        xs = x0 + np.asarray(z, np.float64) * SCALE
        fits = []
        for x in xs:
            f, info = evaluate(m, eng, base, x, args.vx, args.cycles, args.turn)
            # the bound penalty: distance outside the box in scaled units
            f -= float(np.sum((np.maximum(x - HI, 0) + np.maximum(LO - x, 0)) / SCALE))
            fits.append(f)
            if f > best[0]:
                best = (f, np.clip(x, LO, HI), info)
        state, _ = strat.tell(kt, z, -jnp.asarray(fits), state, sp)
        mean_x = x0 + np.asarray(state.mean, np.float64) * SCALE
        row = {"gen": g + 1, "best": float(max(fits)), "median": float(np.median(fits)),
               "best_so_far": best[0], "sigma": float(state.std), "s": round(time.time() - t0, 1)}
        log.append(row)
        print(json.dumps(row), flush=True)
        rec = {"names": NAMES, "best_fitness": best[0], "best": best[1].tolist(),
                   "best_info": best[2], "mean": np.clip(mean_x, LO, HI).tolist(),
                   "vx": args.vx, "cycles": args.cycles, "seed": args.seed, "turn": args.turn,
               "from": args.start, "sigma": args.sigma, "log": log}
        with open(args.out, "w") as fh:
            json.dump(rec, fh, indent=1)


def check(args):
    m, eng = build_model("K1"), walk.WalkEngine.for_robot("K1")
    base = walk.walk_param_dict("K1")
    with open(args.file) as f:
        r = json.load(f)
    for which in ("best", "mean"):
        x = np.array(r[which])
        for vx in (args.vx, args.vx / 2, 0.0):
            print(which, vx, trial(m, eng, params_of(base, x), vx, args.cycles))
        print(which, "turn", turn_trial(m, eng, params_of(base, x)))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("search")
    s.add_argument("gens", type=int)
    s.add_argument("pop", type=int)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--vx", type=float, default=0.3)
    s.add_argument("--cycles", type=int, default=250)
    s.add_argument("--out", default=os.path.join(HERE, "search.json"))
    s.add_argument("--turn", action="store_true")
    s.add_argument("--from", dest="start", default=None)
    s.add_argument("--sigma", type=float, default=1.0)
    c = sub.add_parser("check")
    c.add_argument("file")
    c.add_argument("--vx", type=float, default=0.3)
    c.add_argument("--cycles", type=int, default=500)
    a = ap.parse_args()
    search(a) if a.cmd == "search" else check(a)

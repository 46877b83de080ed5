"""Exploration (not project code; phase 3: from the T1 task's own starts): CMA-ES (evosax) over a T1 getup's 40 keyframe values,
scored by the task's own measurement (envs.booster.tasks.getup.score) in MuJoCo C after
lie_down falls of several strengths."""
import sys, os, copy, json, time, math
HERE = os.path.dirname(os.path.abspath(__file__))
import numpy as np, jax, jax.numpy as jnp
from evosax.algorithms import CMA_ES
from envs.booster.model import build_model
from envs.booster.sim import CSim
from envs.booster import skills as CS
from envs.booster.tasks import common, getup as G
from envs.skills.compiler import load_skill

face = sys.argv[1] == "front"
gens = int(sys.argv[2]); pop = int(sys.argv[3])
name = "t1_getup_front" if face else "t1_getup_back"
sk = load_skill(name, robot="T1")
FALLS = list(CS.FALLS[:6])
m = build_model("T1")
from envs.booster import constants as C
from envs.booster.servo import MotorCommand
rng = np.random.default_rng(1)
kp, kd = C.stand_gains("T1")
starts = []
for i in range(int(os.environ.get("N_STARTS", "4"))):  # the T1 task's own start kind
    sim = CSim(m, "T1"); sim.reset()
    pitch = rng.uniform(1.5, 3.0); roll = rng.uniform(-0.8, 0.8)
    sim.d.qvel[4] = pitch if face else -pitch; sim.d.qvel[3] = roll
    limp = MotorCommand(q=C.stand_pose("T1"), kp=kp * 0.2, kd=kd * 0.5)
    for k in range(100):
        sim.step(limp)
        if k + 1 >= 50 and np.linalg.norm(sim.d.qvel[3:6]) < 0.5:
            break
    starts.append((sim.d.qpos.copy(), sim.d.qvel.copy(), sim.d.time))

def score(theta):
    out = []
    for qp, qv, t0 in starts:
        sim = CSim(m, "T1"); sim.d.qpos[:] = qp; sim.d.qvel[:] = qv
        import mujoco; mujoco.mj_forward(sim.m, sim.d)
        n_skill = len(CS.skill_targets(sk, theta, sim.q)[0])
        hold = max(G.WINDOW - n_skill * common.CYCLE, 0.0) + common.CYCLE
        tr = CS.run_skill(sim, sk, theta, hold=hold)
        f, _ = G.score(common.standing(tr), 0.0, G.WINDOW)
        out.append(float(f))
    return float(np.mean(out)), out

lo, hi, sc, d0 = sk.lower, sk.upper, sk.scales, sk.defaults
if len(sys.argv) > 4:
    d0 = np.asarray(json.load(open(sys.argv[4]))["theta"])
es = CMA_ES(population_size=pop, solution=jnp.zeros(len(d0)))
params = es.default_params.replace(std_init=float(sys.argv[5]) if len(sys.argv) > 5 else 1.0)
key = jax.random.PRNGKey(0)
state = es.init(key, jnp.zeros(len(d0)), params)
f0, per0 = score(d0)
print("start", f0, per0, flush=True)
best = (f0, d0, per0)
t = time.time()
for g in range(gens):
    key, ka, kt = jax.random.split(key, 3)
    z, state = es.ask(ka, state, params)
    th = np.clip(d0 + np.asarray(z) * sc, lo, hi)
    fs = []
    for i in range(pop):
        f, per = score(th[i]); fs.append(f)
        if f > best[0]:
            best = (f, th[i].copy(), per)
    pen = np.sum(((d0 + np.asarray(z) * sc) - th) ** 2 / sc ** 2, axis=1)  # outside the box
    state, _ = es.tell(kt, z, -(np.asarray(fs) - pen), state, params)
    mean_th = np.clip(d0 + np.asarray(state.mean) * sc, lo, hi)
    print(g, round(float(np.mean(fs)), 3), round(max(fs), 3), 'best', round(best[0], 3), best[2], round(time.time() - t), flush=True)
    json.dump({"best": best[0], "per": best[2], "theta": best[1].tolist(), "mean": mean_th.tolist(), "names": list(sk.param_names)}, open(os.path.join(HERE, f"out_{name}.json"), "w"))

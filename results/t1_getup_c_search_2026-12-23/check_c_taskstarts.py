"""The T1 getup task's own start (push from the stand under the limp pose, the skill begins at
the first cycle after 1 s with the torso turning slower than 0.5 rad/s, at the latest 2 s) in
MuJoCo C, then the skill: does the C-found candidate stand from these starts?"""
import sys, os, json, math
import numpy as np, mujoco
from envs.booster.model import build_model
from envs.booster.sim import CSim
from envs.booster import skills as CS, constants as C
from envs.booster.servo import MotorCommand, stand_command
from envs.booster.tasks import common, getup as G
from envs.skills.compiler import load_skill
name, which = sys.argv[1], sys.argv[2]
face = "front" in name
sk = load_skill(name, robot="T1")
HERE = os.path.dirname(os.path.abspath(__file__))
th = sk.defaults if which == "default" else np.asarray(
    json.load(open(os.path.join(HERE, f"search_{name.split('_')[-1]}.json")))["theta"])
m = build_model("T1")
rng = np.random.default_rng(0)
kp, kd = C.stand_gains("T1")
res = []
for i in range(8):
    sim = CSim(m, "T1"); sim.reset()
    pitch = rng.uniform(1.5, 3.0); roll = rng.uniform(-0.8, 0.8)
    sim.d.qvel[4] = pitch if face else -pitch; sim.d.qvel[3] = roll
    limp = MotorCommand(q=C.stand_pose("T1"), kp=kp * 0.2, kd=kd * 0.5)
    start = None
    for k in range(100):
        sim.step(limp)
        if k + 1 >= 50 and np.linalg.norm(sim.d.qvel[3:6]) < 0.5:
            start = k + 1; break
    n_skill = len(CS.skill_targets(sk, th, sim.q)[0])
    tr = CS.run_skill(sim, sk, th, hold=max(G.WINDOW - n_skill * 0.02, 0) + 0.02)
    f, mm = G.score(common.standing(tr), 0.0, G.WINDOW)
    res.append((round(pitch, 2), round(roll, 2), start, round(float(f), 2), bool(mm["standing_at_end"])))
for r in res: print(r)
print("mean", round(np.mean([r[3] for r in res]), 3), "standing at end", sum(r[4] for r in res), "of 8")

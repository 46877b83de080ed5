import sys, json
import os
HERE = os.path.dirname(os.path.abspath(__file__))
import numpy as np, mujoco
from envs.booster.model import build_model
from envs.booster.sim import CSim
from envs.booster import skills as CS
from envs.booster.tasks import common, getup as G
from envs.skills.compiler import load_skill
name = sys.argv[1]; which = sys.argv[2]
sk = load_skill(name, robot="T1")
d = json.load(open(os.path.join(HERE, f"search_{name.split('_')[-1]}.json")))
th = np.asarray(d[which]) if which != "default" else sk.defaults
face = "front" in name
m = build_model("T1")
res = []
for p, r in CS.FALLS:
    sim = CSim(m, "T1"); CS.lie_down(sim, face, pitch_rate=p, roll_rate=r)
    n_skill = len(CS.skill_targets(sk, th, sim.q)[0])
    tr = CS.run_skill(sim, sk, th, hold=max(G.WINDOW - n_skill * 0.02, 0) + 0.02)
    f, mm = G.score(common.standing(tr), 0.0, G.WINDOW)
    res.append((p, r, round(float(f), 2), bool(mm["standing_at_end"]), CS.getup_time(tr, "T1")))
for x in res: print(x)
print("mean", np.mean([x[2] for x in res]), "standing at end", sum(x[3] for x in res), "of", len(res))

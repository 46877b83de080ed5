"""Exploration record (not project code): how much a T1 back getup's MuJoCo C score moves
under small changes of the server's model, to tell a model gap from chaos.

    LEARNED=a.txt,b.txt python results/t1_getups_gpu/sensitivity_c.py [STARTS]

Each candidate (the library skill, the start candidate, the LEARNED files) runs from the
same STARTS (default task32:1: 32 of the task's pushed falls in the server's model, as in
replay_c.py) in the
server's model and in four perturbed copies (floor friction x0.95 and x1.05, torso mass
+2 %, the sole boxes 5 mm smaller in length and width: the MJX sole spheres' inset). Per
model: the mean score and how many starts stand at the end; per perturbation: on how many
starts the candidate's outcome (standing at the end or not) differs from the base model.
"""
import os
import sys

import mujoco
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from replay_c import SEARCH, theta_from_file
from search import make_starts, trial

from envs.booster.model import FEET, build_model
from envs.booster.tasks.common import perturbed_model_c
from envs.skills.compiler import load_skill


def variants():
    """name -> MjModel: the server's model and its perturbed copies."""
    out = {"c": build_model("T1")}
    for name, scale in (("friction-5%", 0.95), ("friction+5%", 1.05)):
        out[name] = perturbed_model_c(out["c"], scale, 1.0)
    m = build_model("T1")
    m.body_mass[m.body("torso").id] *= 1.02
    out["torso+2%"] = m
    m = build_model("T1")
    for i in range(m.ngeom):
        if (m.body(m.geom_bodyid[i]).name in FEET["T1"]
                and m.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX):
            m.geom_size[i, :2] -= 0.005
    out["soles-5mm"] = m
    return out


def main():
    starts = sys.argv[1] if len(sys.argv) > 1 else "task32:1"
    sk = load_skill("t1_getup_back", robot="T1")
    cands = {"library": sk.defaults,
             "start": theta_from_file(sk, os.path.join(SEARCH,
                                      "t1_getup_back.taskstarts.best.txt"), "t1_getup_back")}
    for f in filter(None, os.environ.get("LEARNED", "").split(",")):
        cands[os.path.basename(f).removesuffix(".txt")] = theta_from_file(sk, f, "t1_getup_back")
    models = variants()
    st = make_starts(models["c"], False, starts)  # the same lying states in every model
    base = {}
    for v, m in models.items():
        for c, th in cands.items():
            res = [trial(m, sk, th, q, qv) for _, q, qv in st]
            up = np.array([r[1] for r in res], bool)
            flips = "" if v == "c" else f"  outcome differs from c on {int((up != base[c]).sum())}"
            base.setdefault(c, up)
            print(f"{v:12s} {c:24s} mean {np.mean([r[0] for r in res]):7.3f}  standing at end "
                  f"{int(up.sum())}/{len(res)}{flips}", flush=True)


if __name__ == "__main__":
    main()

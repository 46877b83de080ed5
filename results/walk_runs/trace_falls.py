"""Trace the cycles before a learned walk's first fall on one held-out leg, in MuJoCo C.

    python results/walk_runs/trace_falls.py LEG SEED[,SEED...] WALK_PARAMS

The same agent, starts and physics as `scripts/evaluate.py course --course heldout --seed S`
(envs.tasks.course_cli); prints, every 4th cycle over the 0.8 s before the first cycle the
course's recorder counts as fallen (or the agent's getup starts), the walk engine's
filtered step (x, y m, theta rad per phase), its torso pitch/roll estimate (rad), the torso
height (m) and the recorder's fallen flag. The getups are the learned GetUp_Back of
2026-12-23 and the hand-written front, as in training.
"""
import sys

import jax
import jax.numpy as jnp
import numpy as np

from envs.nao.sim import CSim
from envs.tasks import common
from envs.tasks.build import build_layer
from envs.tasks.course import load_course
from envs.tasks.course_cli import _jitted, _Obs

course = "heldout"; leg_name = sys.argv[1]; seeds = [int(s) for s in sys.argv[2].split(",")]
files = ["results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt", sys.argv[3]]
c = load_course(course)
cur, lay, options, task = build_layer("configs/curriculum/oll2014.yaml", "Walk_GoToTarget", task_options={"course": course}, scenarios=len(c.legs))
theta = cur.registry.read_param_files(files)
m = common.world(0, 1, False, options.get("physics"))[0]
info = task.info
i = [l.name for l in c.legs].index(leg_name)
policy = _jitted(info["policy"])
for seed in seeds:
    pose = np.asarray(info["start_pose"](jax.random.fold_in(jax.random.PRNGKey(seed), i)))
    sim = CSim(m); sim.beam(np.asarray([pose], float), joint_q=np.asarray(info["stand"])[None])
    L = sim.L
    q0 = jnp.asarray(sim.d.qpos[L.qadr.reshape(-1)], jnp.float32)
    ps = info["make_agent"](jnp.asarray(theta, jnp.float32), i, jnp.asarray(pose, jnp.float32), q0)
    obs = sim.obs; rows = []
    for k in range(info["cycles"]):
        cmd, ps = policy(None, obs, ps)
        obs = sim.step(np.asarray(cmd.targets), scale=np.asarray(cmd.scale))
        rec = info["record"](_Obs(obs))
        w = ps.walk
        z = obs.torso_pos[0][2] if np.ndim(obs.torso_pos) > 1 else obs.torso_pos[2]
        rows.append({"t": round(float(ps.cycle) * 0.02, 2), "mode": int(ps.mode),
                     "falls": int(ps.falls),
                     "step": [round(float(x), 3) for x in np.asarray(w.step)],
                     "imu": [round(float(x), 3) for x in np.asarray(w.imu)],
                     "z": round(float(z), 3), "fallen": bool(rec["fallen"])})
    first = next((r for r in rows if r["falls"] > 0 or r["fallen"]), None)
    print("seed", seed, "first fall at", first and first["t"])
    if first:
        j = rows.index(first)
        for r in rows[max(0, j - 40):j + 1:4]:
            print("  ", r)

"""Trace the cycles before a learned walk's first fall on one held-out leg, in MuJoCo C.

    python results/walk_runs/trace_falls.py LEG SEED[,SEED...] WALK_PARAMS [PHYSICS]

The replay is `scripts/evaluate.py course --course heldout --seed S`'s own
(envs.tasks.course_cli.replay_leg: the same agent, starts and physics); this prints, every
4th cycle over the 0.8 s before the first cycle the course's recorder counts as fallen (or
the agent's getup starts), the walk engine's filtered step (x, y m, theta rad per phase),
its torso pitch/roll estimate (rad), the torso height (m) and the recorder's fallen flag.
The getups are the learned GetUp_Back of 2026-12-23 and the hand-written front, as in
training. PHYSICS (``key=value,...``, e.g. ``iterations=20``) changes the C model, as
``scripts/evaluate.py course --physics``.
"""
import sys

import jax
import numpy as np

from envs.tasks import common
from envs.tasks.build import build_layer
from envs.tasks.course import load_course
from envs.tasks.course_cli import replay_leg

GETUP = "results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt"


def main():
    leg_name, seeds, params = sys.argv[1], [int(s) for s in sys.argv[2].split(",")], sys.argv[3]
    physics = sys.argv[4] if len(sys.argv) > 4 else ""
    course = load_course("heldout")
    cur, _, options, task = build_layer("configs/curriculum/oll2014.yaml", "Walk_GoToTarget",
                                        physics=physics, task_options={"course": "heldout"},
                                        scenarios=len(course.legs))
    theta = cur.registry.read_param_files([GETUP, params])
    m = common.world(0, 1, False, options.get("physics"))[0]
    leg = [l.name for l in course.legs].index(leg_name)
    for seed in seeds:
        pose = np.asarray(task.info["start_pose"](jax.random.fold_in(jax.random.PRNGKey(seed),
                                                                     leg)))
        rows = []

        def on_cycle(_i, obs, ps, rec, rows=rows):
            z = obs.torso_pos[0][2] if np.ndim(obs.torso_pos) > 1 else obs.torso_pos[2]
            rows.append({"t": round(float(ps.cycle) * 0.02, 2), "mode": int(ps.mode),
                         "falls": int(ps.falls),
                         "step": [round(float(x), 3) for x in np.asarray(ps.walk.step)],
                         "imu": [round(float(x), 3) for x in np.asarray(ps.walk.imu)],
                         "z": round(float(z), 3), "fallen": bool(rec["fallen"])})

        replay_leg(task, m, theta, leg, pose, on_cycle=on_cycle)
        first = next((r for r in rows if r["falls"] > 0 or r["fallen"]), None)
        print("seed", seed, "first fall at", first and first["t"])
        if first:
            j = rows.index(first)
            for r in rows[max(0, j - 40):j + 1:4]:
                print("  ", r)


if __name__ == "__main__":
    main()

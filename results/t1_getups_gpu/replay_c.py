"""Exploration record (not project code): the GPU run's learned T1 getups replayed in
MuJoCo C, against their start candidates, in the server's model and in model variants that
each take one of the MJX model's differences, to find what the MJX learning exploited.

    python results/t1_getups_gpu/replay_c.py front|back [STARTS] [VARIANT ...]
    RUN=runs/t1_getups/run python results/t1_getups_gpu/replay_c.py ...   (another run)
    LEARNED=a.txt,b.txt python results/t1_getups_gpu/replay_c.py ...   (other learned values)

STARTS as in results/t1_getup_c_search_2026-12-23/search.py (default task8:0: eight of the
task's own pushed falls; rested8: the eight lie_down falls). VARIANTs (default: all):
  c            the server's model (MuJoCo C, what the league runs)
  mjx          the MJX model (envs.booster.model mjx=True) at the task's 20 / 20 iterations,
               as the 2026-12-24 run learned in (no self-collision, no air)
  mjx_task     the getup tasks' MJX model today (T1GetupConfig.PHYSICS_DEFAULTS: with
               self-collision and air)
  mjx_task_box the getup tasks' MJX model with box soles instead of the sole spheres
  mjx_task_it  the getup tasks' MJX model at C's 100 / 50 iterations
  mjx_fluid    the MJX model with the server's air
  mjx_box      the MJX model with MJX's box soles instead of the sole spheres
  c_noself     the server's model without robot self-collision (the MJX model has none)
  c_noair      the server's model without air
Candidates: the library skill, the start candidate (the C search's best for the task's
starts, the run's init_params) and the run's stored values (the search mean) from
``$RUN/params`` (default: this folder's t1_getups, the 2026-12-24 run), or instead the
parameter files that LEARNED lists (e.g. an unfinished run's scripts/export_run.py files),
each named by its file name.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
SEARCH = os.path.join(ROOT, "results", "t1_getup_c_search_2026-12-23")
RUN = os.environ.get("RUN", os.path.join(HERE, "t1_getups"))
sys.path.insert(0, SEARCH)

from search import make_starts, trial

from envs.booster.model import build_model
from envs.skills.compiler import load_skill
from oll.params import read_param_file


def theta_from_file(sk, path, block):
    """The skill's theta from a param file's `block.name value` lines."""
    values = {n.split(".", 1)[1]: v for n, v, *_ in read_param_file(path)
              if n.startswith(block + ".")}
    missing = [n for n in sk.param_names if n not in values]
    if missing:
        raise ValueError(f"{path}: no value for {missing[:3]}")
    return np.array([values[n] for n in sk.param_names], np.float64)


def model(variant):
    """The MjModel of a variant (see the module docstring)."""
    if variant == "c":
        return build_model("T1")
    if variant == "c_noair":
        return build_model("T1", fluid=False)
    if variant == "c_noself":
        return build_model("T1", self_collision=False)
    if variant.startswith("mjx_task"):
        from envs.booster.tasks.common import resolve_physics
        from envs.booster.tasks.getup import T1GetupConfig

        kw = resolve_physics(T1GetupConfig.PHYSICS_DEFAULTS)
        if variant == "mjx_task_box":
            kw["mjx_soles"] = "box"
        elif variant == "mjx_task_it":
            kw["iterations"], kw["ls_iterations"] = 100, 50
        elif variant != "mjx_task":
            raise ValueError(f"unknown variant {variant!r}")
        return build_model("T1", mjx=True, **kw)
    kw = {"mjx": True, "iterations": 20, "ls_iterations": 20}
    if variant == "mjx_fluid":
        kw["fluid"] = True
    elif variant == "mjx_box":
        kw["mjx_soles"] = "box"
    elif variant != "mjx":
        raise ValueError(f"unknown variant {variant!r}")
    return build_model("T1", **kw)


def main():
    face = sys.argv[1]
    if face not in ("front", "back"):
        raise SystemExit("first argument: front or back")
    starts = sys.argv[2] if len(sys.argv) > 2 else "task8:0"
    variants = sys.argv[3:] or ["c", "mjx", "mjx_fluid", "mjx_box", "c_noself", "c_noair",
                                "mjx_task"]
    name = f"t1_getup_{face}"
    layer = f"T1_GetUp_{face.capitalize()}"
    sk = load_skill(name, robot="T1")
    cands = {"library": sk.defaults,
             "start": theta_from_file(sk, os.path.join(SEARCH, f"{name}.taskstarts.best.txt"),
                                      name)}
    learned = [f for f in os.environ.get("LEARNED", "").split(",") if f]
    for f in learned or [os.path.join(RUN, "params", f"{layer}.txt")]:
        label = os.path.basename(f).removesuffix(".txt") if learned else "learned"
        cands[label] = theta_from_file(sk, f, name)
    for v in variants:
        m = model(v)
        st = make_starts(m, face == "front", starts)
        for c, th in cands.items():
            res = [trial(m, sk, th, q, qv) for _, q, qv in st]
            print(f"{name} {starts} {v:10s} {c:8s} mean {np.mean([r[0] for r in res]):7.3f}"
                  f"  standing at end {sum(r[1] for r in res)}/{len(res)}", flush=True)


if __name__ == "__main__":
    main()

"""Wall and compile time of a stage of independent layers learned one at a time or
concurrently (``run_curriculum(concurrent=...)``, ``oll/stage.py``), each in a fresh process.

    python scripts/bench_stage.py                        # synthetic: Sub_A + Sub_B, 150 gens x 16
    python scripts/bench_stage.py --repeats 3 --json

Per mode and repeat: ``call`` (seconds of the run_curriculum call: compile, generations,
checkpoints, exports), ``compile`` (one at a time: the sum over the layers' programs;
concurrently: the one program's, the layers' budgets being equal) and ``generations`` (the
sum of the generations' wall time; concurrently, one layer's rows, since each row carries
the stage's time). The persistent compilation cache is off, so every compile is paid.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time


def one(curriculum, layers, concurrent, seed):
    from oll.config import build_curriculum
    from oll.curriculum import Curriculum
    from oll.runner import run_curriculum

    cur = build_curriculum(Curriculum.from_yaml(curriculum).spec)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        r = run_curriculum(cur, d, seed=seed, layers=layers, progress=False,
                           tensorboard=False, concurrent=concurrent)
        call = time.perf_counter() - t0
    comp = [r.results[n]["compile_time"] for n in layers]
    gens = [sum(row["wall_time"] for row in r.history[n]) for n in layers]
    return {"call": call, "compile": max(comp) if concurrent else sum(comp),
            "generations": max(gens) if concurrent else sum(gens),
            "best": {n: r.results[n]["best_fitness"] for n in layers}}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--curriculum", default="configs/curriculum/synthetic.yaml")
    p.add_argument("--layers", default="Sub_A,Sub_B")
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.add_argument("--one", choices=["sequential", "concurrent"], help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    layers = a.layers.split(",")
    if a.one:
        print(json.dumps(one(a.curriculum, layers, a.one == "concurrent", a.seed)))
        return
    env = {k: v for k, v in os.environ.items() if k != "JAX_COMPILATION_CACHE_DIR"}
    out = {"sequential": [], "concurrent": []}
    for _ in range(a.repeats):
        for mode in out:
            res = subprocess.run([sys.executable, __file__, "--one", mode, "--curriculum",
                                  a.curriculum, "--layers", a.layers, "--seed", str(a.seed)],
                                 env=env, capture_output=True, text=True, check=True)
            out[mode].append(json.loads(res.stdout.strip().splitlines()[-1]))
    assert out["sequential"][0]["best"] == out["concurrent"][0]["best"]
    if a.json:
        print(json.dumps(out, indent=1))
        return
    for mode, runs in out.items():
        for k in ("call", "compile", "generations"):
            print(f"{mode:<11} {k:<12} " + "  ".join(f"{r[k]:7.2f}" for r in runs) + " s")


if __name__ == "__main__":
    main()

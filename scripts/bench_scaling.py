"""Generations per second of one real layer on 1..N devices (strong and weak scaling).

    python scripts/bench_scaling.py --layer GetUp_Front_Primitive --population 150 \
        --scenarios 32 --devices 1,2,4,8 --generations 5 --json

For each device count the layer's optimiser is built with ``devices=N`` (population x
scenarios sharded over a mesh of the first N devices, optimiser state replicated), one epoch
of ``--generations`` is compiled and timed twice; the best time gives generations/s.
Strong scaling keeps the population fixed; ``--weak`` multiplies it by N. Prints the card
names. Multi-GPU runs need ``NCCL_NVLS_ENABLE=0`` (set here) on shared hosts.
"""
import argparse
import contextlib
import io
import json
import os
import sys
import time

os.environ.setdefault("NCCL_NVLS_ENABLE", "0")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--curriculum", default="configs/curriculum/oll2014.yaml")
    p.add_argument("--layer", default="GetUp_Front_Primitive")
    p.add_argument("--population", type=int, default=150)
    p.add_argument("--scenarios", type=int, default=32)
    p.add_argument("--devices", default="1")
    p.add_argument("--generations", type=int, default=5)
    p.add_argument("--weak", action="store_true", help="population x N on N devices")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    with contextlib.redirect_stdout(io.StringIO()):
        import jax
        import yaml

        from oll import tasks
        from oll.curriculum import Curriculum
        from oll.optimize import LayerOptimizer, Problem
    rows = []
    for n in [int(x) for x in a.devices.split(",")]:
        if n > len(jax.devices()):
            rows.append({"devices": n, "skipped": f"{len(jax.devices())} visible"})
            continue
        pop = a.population * (n if a.weak else 1)
        spec = yaml.safe_load(open(a.curriculum))
        spec["layers"] = [dict(l, scenarios=a.scenarios, population=pop)
                          if l["name"] == a.layer else l for l in spec["layers"]]
        cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
        layer = cur.layers[a.layer]
        task = tasks.make(layer.task, cur, layer, **dict(layer.task_options))
        opt = LayerOptimizer(Problem(cur.registry, cur.info[a.layer].H, cur.registry.defaults),
                             task.evaluate, pop, {"devices": n})
        state = opt.init(jax.random.PRNGKey(0))
        epoch = opt.epoch_fn(a.generations, state)
        times = []
        for _ in range(2):
            t0 = time.perf_counter()
            state, m = epoch(state)
            jax.block_until_ready(m)
            times.append(time.perf_counter() - t0)
        rows.append({"devices": n, "population": pop, "scenarios": a.scenarios,
                     "compile_s": opt.compile_times[a.generations],
                     "gens_per_s": a.generations / min(times),
                     "evals_per_s": a.generations * pop * a.scenarios / min(times)})
    out = {"layer": a.layer, "cards": sorted({d.device_kind for d in jax.devices()}),
           "weak": a.weak, "rows": rows}
    for r in rows:
        if "gens_per_s" in r:
            base = rows[0].get("gens_per_s")
            r["efficiency"] = (r["gens_per_s"] / base if a.weak else
                               r["gens_per_s"] / (base * r["devices"])) if base else None
    print(json.dumps(out, indent=None if a.json else 1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Where the milliseconds of one batched MJX physics step go (envs.nao.profile).

    python scripts/profile_step.py --batch 2100 4800 --json --out profile.json
    python scripts/profile_step.py --batch 8 --physics iterations=1    # CPU, a smoke run

Prints per batch a table of the step's stages (kinematics, mass matrix, collision,
constraint rows, transmission, velocity, servo + actuation + acceleration, solve,
integrate), each compiled and timed on its own, with the whole step and one agent cycle
(substeps + observation + metrics), and the device it ran on.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys

os.environ.setdefault("XLA_FLAGS", "")
if "xla_cpu_enable_concurrency_optimized_scheduler" not in os.environ["XLA_FLAGS"]:
    os.environ["XLA_FLAGS"] += " --xla_cpu_enable_concurrency_optimized_scheduler=false"


def physics_options(text: str) -> dict:
    """``--physics k=v,k=v`` (as eval_layer.py's) checked against envs.nao.BuildOptions."""
    from envs.nao.model import BuildOptions
    from envs.tasks.build import parse_physics

    opts = parse_physics(text)
    unknown = sorted(set(opts) - set(BuildOptions.__dataclass_fields__))
    if unknown:
        raise SystemExit(f"error: --physics: unknown option(s) {unknown}; BuildOptions has "
                         f"{sorted(BuildOptions.__dataclass_fields__)}")
    return opts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batch", type=int, nargs="+", default=[2100, 4800])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ball", action="store_true", help="with the ball (its 13 pairs)")
    ap.add_argument("--physics", default="", metavar="K=V,K=V",
                    help="envs.nao.BuildOptions fields, e.g. iterations=1,floor_contacts=legs")
    ap.add_argument("--json", action="store_true", help="print JSON only")
    ap.add_argument("--out", default="", help="also write the JSON here (after every batch)")
    a = ap.parse_args(argv)
    if min(a.batch) < 1 or a.repeats < 1:
        ap.error("--batch values and --repeats must be >= 1")
    options = physics_options(a.physics)
    with contextlib.redirect_stdout(io.StringIO()):  # import mujoco.mjx prints
        import jax
        from mujoco import mjx

        from envs.nao import build_model
        from envs.nao.profile import profile_step, standing_states
    dev = jax.devices()[0]
    m = build_model(0, with_ball=a.ball, **options)
    mm = mjx.put_model(m)
    report = {"device": f"{dev.platform}:{getattr(dev, 'device_kind', '')}",
              "options": options, "ball": a.ball, "rows": []}
    for b in a.batch:
        row = profile_step(mm, standing_states(m, mm, b), a.repeats)
        report["rows"].append(row)
        if a.out:
            with open(a.out, "w") as f:
                json.dump(report, f, indent=1)
        if not a.json:
            print(f"\n{report['device']}  batch {b}  options {options or 'default'}"
                  f"{'  ball' if a.ball else ''}")
            print(f"{'stage':30s} {'ms':>9s} {'share':>6s} {'compile s':>9s}")
            for r in row["stages"]:
                print(f"{r['stage']:30s} {r['ms']:9.3f} {r['share']:6.1%} {r['compile_s']:9.1f}")
            print(f"{'sum of stages':30s} {row['sum_of_stages_ms']:9.3f}")
            print(f"{'whole step (fused)':30s} {row['step_ms']:9.3f}")
            print(f"{'agent cycle':30s} {row['cycle_ms']:9.3f}  ({row['substeps']} substeps;"
                  f" observation + metrics {row['cycle_overhead_ms']:.3f} ms)")
    if a.json:
        print(json.dumps(report))
    return report


if __name__ == "__main__":
    sys.exit(0 if main() else 1)

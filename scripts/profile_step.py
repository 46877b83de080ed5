"""Where the milliseconds of one batched MJX physics step go (envs.nao.profile).

    python scripts/profile_step.py --batch 2100 4800 --json --out profile.json
    python scripts/profile_step.py --batch 8 --option iterations=1     # CPU, a smoke run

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


def _parse_options(items):
    from envs.nao.model import BuildOptions

    fields = BuildOptions.__dataclass_fields__
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in fields:
            raise SystemExit(f"--option {item!r}: expected KEY=VALUE with KEY one of "
                             f"{sorted(fields)}")
        kind = type(getattr(BuildOptions(), key))
        out[key] = value if kind is str else (value.lower() in ("1", "true")
                                              if kind is bool else kind(value))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batch", type=int, nargs="+", default=[2100, 4800])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ball", action="store_true", help="with the ball (its 13 pairs)")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="envs.nao.BuildOptions field, e.g. iterations=1")
    ap.add_argument("--json", action="store_true", help="print JSON only")
    ap.add_argument("--out", default="", help="also write the JSON here (after every batch)")
    a = ap.parse_args(argv)
    options = _parse_options(a.option)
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

"""The T1 world's ball launched rolling (no slip) at 3, 6 and 10 m/s: its travel in 3 s in
MuJoCo C on the server's physics (our C model, with the air) and without the air, and in
the MJX variant without and with the air, stepped by MuJoCo C and by MJX. Prints one line
per model; docs/league.md (the gap table) quotes it.

    python results/t1_gap_2026-12-24/ball_roll.py
"""
import contextlib
import io
import os

if "xla_cpu_enable_concurrency_optimized_scheduler" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                               + " --xla_cpu_enable_concurrency_optimized_scheduler=false")
import jax

with contextlib.redirect_stdout(io.StringIO()):
    from mujoco import mjx
from envs.booster.model import build_model
from envs.booster.tasks import common

SECONDS = 3.0
SPEEDS = (3.0, 6.0, 10.0)


def travel_mjx(m, mx, speed):
    bq, d = common.Layout.of(m).ball_q, common.rolling_ball(m, speed)
    n = round(SECONDS / m.opt.timestep)
    dx = jax.jit(lambda x: jax.lax.fori_loop(0, n, lambda i, y: mjx.step(mx, y), x))(
        mjx.put_data(m, d))
    return float(dx.qpos[bq]) - d.qpos[bq]


def main():
    rows = [("C model (the server's physics, air)", build_model("T1", with_ball=True), None),
            ("C model without the air", build_model("T1", with_ball=True, fluid=False), None)]
    for fluid in (False, True):
        m, mx = common.world(True, {"fluid": fluid})
        rows.append((f"MJX variant, fluid={fluid}, stepped by MuJoCo C", m, None))
        rows.append((f"MJX variant, fluid={fluid}, stepped by MJX", m, mx))
    for name, m, mx in rows:
        out = [common.ball_travel_c(m, v, SECONDS) if mx is None else travel_mjx(m, mx, v)
               for v in SPEEDS]
        print(f"{name}: " + ", ".join(f"{v:g} m/s -> {x:.3f} m" for v, x in zip(SPEEDS, out)))


if __name__ == "__main__":
    main()

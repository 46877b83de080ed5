"""Offscreen video (mp4) and PNG strip of a Nao rollout.

    MUJOCO_GL=osmesa python scripts/render.py --out docs/img/nao_demo.mp4 \
        --strip docs/img/nao_strip.png
    python scripts/render.py --engine mjx --body-type 4 --seconds 3   # through envs.rollout

The demo scenario: beamed in the stand pose with a ball in front; head and arm swing,
a squat, a step of the right leg into the ball, then a shove from behind at t = 4.5 s, and
the fall. `--engine c` steps MuJoCo C with the same servo as the rollout (no compile);
`--engine mjx` runs the batched harness for one world and renders its recorded qpos.
Rendering is offscreen: MUJOCO_GL=osmesa (CPU) or egl (GPU); osmesa is the default here.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
if "xla_cpu_enable_concurrency_optimized_scheduler" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                               + " --xla_cpu_enable_concurrency_optimized_scheduler=false")

import mujoco
import numpy as np

from envs.nao import CSim, build_model, joint_names, stand_pose

PUSH_T = 4.5


def demo_targets(t: float, body_type: int, xp=np):
    """Scripted joint targets (rad) at time t: swing, squat, kick-like step, then hold."""
    names = list(joint_names(body_type))
    q = xp.asarray(stand_pose(body_type))
    d = np.zeros(len(names))

    def j(n):
        return names.index(n)

    w = 2 * np.pi * 0.8
    arm = np.where(t < 2.0, 0.6 * np.sin(w * t), 0.0) if xp is np else xp.where(
        t < 2.0, 0.6 * xp.sin(w * t), 0.0)
    squat = (np.clip((t - 2.0) / 0.5, 0, 1) * np.clip((3.0 - t) / 0.5, 0, 1)
             if xp is np else xp.clip((t - 2.0) / 0.5, 0, 1) * xp.clip((3.0 - t) / 0.5, 0, 1))
    kick = (np.clip((t - 3.2) / 0.3, 0, 1) * np.clip((4.2 - t) / 0.3, 0, 1)
            if xp is np else xp.clip((t - 3.2) / 0.3, 0, 1) * xp.clip((4.2 - t) / 0.3, 0, 1))
    d = xp.asarray(d)
    one = xp.eye(len(names))
    d = d + arm * (one[j("hj1")] - one[j("laj1")] + one[j("raj1")]) * 0.8
    d = d + squat * 0.35 * (one[j("llj3")] + one[j("rlj3")] - 2 * one[j("llj4")]
                            - 2 * one[j("rlj4")] + one[j("llj5")] + one[j("rlj5")])
    # weight on the left leg, right leg swings forward
    d = d + kick * (0.12 * (one[j("llj2")] + one[j("rlj2")]) - 0.12 * (one[j("llj6")]
                    + one[j("rlj6")]) + 0.6 * one[j("rlj3")] + 0.3 * one[j("rlj4")]
                    - 0.3 * one[j("rlj5")])
    return q + d


def simulate_c(m, body_type, seconds):
    s = CSim(m)
    s.beam([(0.0, 0.0, 0.0)], stand_pose(body_type), ball=(0.16, -0.05))
    torso = s.L.torso_body[0]
    frames = [s.d.qpos.copy()]
    for k in range(int(seconds / 0.02)):
        t = k * 0.02
        s.d.xfrc_applied[torso, 0] = 60.0 if PUSH_T <= t < PUSH_T + 0.1 else 0.0
        s.step(demo_targets(t, body_type))
        frames.append(s.d.qpos.copy())
    return np.array(frames)


def _mjx_policy_factory(body_type):
    import jax.numpy as jnp

    def pol(params, obs, st):
        return demo_targets(obs.time, body_type, jnp), st

    return pol


def simulate_mjx(m, body_type, seconds):
    import jax.numpy as jnp

    with contextlib.redirect_stdout(io.StringIO()):
        from mujoco import mjx

    from envs import rollout as R

    mm = mjx.put_model(m)
    d = mujoco.MjData(m)
    from envs import field

    field.beam(m, d, [(0.0, 0.0, 0.0)], stand_pose(body_type), ball=(0.16, -0.05))
    s = R.init_state(mm, mjx.put_data(m, d), jnp.zeros(()))
    s = s.replace(data=s.data)
    import jax

    states = jax.tree_util.tree_map(lambda x: x[None], s)
    _, traj = R.rollout(mm, _mjx_policy_factory(body_type), jnp.zeros(1), states,
                        int(seconds / 0.02), record=R.record_qpos)
    return np.concatenate([np.asarray(d.qpos)[None], np.asarray(traj[0])])


def render(m, qpos_frames, width, height, every=2):
    """RGB frames of a tracking camera, one per `every` agent cycles."""
    d = mujoco.MjData(m)
    r = mujoco.Renderer(m, height=height, width=width)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.azimuth, cam.elevation = 1.1, 150.0, -14.0
    opt = mujoco.MjvOption()
    out = []
    for q in qpos_frames[::every]:
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        cam.lookat[:] = [d.qpos[0], d.qpos[1], 0.25]
        r.update_scene(d, camera=cam, scene_option=opt)
        out.append(r.render().copy())
    r.close()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--body-type", type=int, default=0)
    ap.add_argument("--engine", choices=["c", "mjx"], default="c")
    ap.add_argument("--seconds", type=float, default=6.5)
    ap.add_argument("--width", type=int, default=480)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--fps", type=int, default=25)
    ap.add_argument("--out", default="docs/img/nao_demo.mp4")
    ap.add_argument("--strip", default="docs/img/nao_strip.png")
    ap.add_argument("--strip-frames", type=int, default=6)
    a = ap.parse_args(argv)
    import imageio.v2 as imageio

    m = build_model(a.body_type, with_ball=True)
    sim = simulate_c if a.engine == "c" else simulate_mjx
    qpos = sim(m, a.body_type, a.seconds)
    every = max(1, round(50 / a.fps))
    frames = render(m, qpos, a.width, a.height, every)
    if a.out:
        os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
        imageio.mimwrite(a.out, frames, fps=50 / every, codec="libx264", quality=6,
                         macro_block_size=8)
        print(f"wrote {a.out} ({len(frames)} frames, {os.path.getsize(a.out) / 1e3:.0f} kB)")
    if a.strip:
        idx = np.linspace(0, len(frames) - 1, a.strip_frames).round().astype(int)
        small = [f[::2, ::2] for f in (frames[i] for i in idx)]
        strip = np.concatenate(small, axis=1)
        imageio.imwrite(a.strip, strip)
        print(f"wrote {a.strip} ({os.path.getsize(a.strip) / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()

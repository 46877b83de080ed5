"""`evaluate.py walk`: run the walk engine on the simulated Nao and print its metrics.

    python scripts/evaluate.py walk --body-type 0 --command 0.3,0,0 --seconds 20 --json
    python scripts/evaluate.py walk --body-type 2 --command 0,0,0.8 --seconds 10 --video out.mp4

Stepping is MuJoCo C (``envs.nao.sim.CSim``: the same servo law and observations as the
MJX rollout) with one jitted engine step per 20 ms cycle, which is fast on a CPU. The robot
is beamed in the engine's standing pose, stands for ``--settle`` seconds, then gets the
command. Metrics (after the settle time): distance (m, torso displacement on the ground),
mean velocity (vx, vy of the net displacement in the start heading's frame, m/s; vtheta,
rad/s), mean body velocity (the path velocity in the robot's current heading frame, which is
what a curve or a turn should be judged by), falls (0/1: the
run stops at the first fall), mean COM error (mm, the engine's 20-cycle average).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import time as _time

os.environ.setdefault("XLA_FLAGS", "")
if "xla_cpu_enable_concurrency_optimized_scheduler" not in os.environ["XLA_FLAGS"]:
    os.environ["XLA_FLAGS"] += " --xla_cpu_enable_concurrency_optimized_scheduler=false"

import numpy as np
from envs.cli_output import headless_gl, print_result


def _yaw(quat):
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


class WalkSim:
    """One robot on the field, MuJoCo C physics, the walk engine in the loop."""

    def __init__(self, body_type: int = 0, engine=None, model=None):
        import jax

        from envs import walk
        from envs.nao.model import build_model
        from envs.nao.sim import CSim

        self.body_type = int(body_type)
        self.m = model if model is not None else build_model(self.body_type, with_ball=False)
        self.sim = CSim(self.m)
        self.engine = engine or walk.WalkEngine.from_model(self.m, self.body_type)
        self._step = jax.jit(self.engine.step)

    def reset(self, params, pose=(0.0, 0.0, 0.0)):
        """Beam the robot in the engine's standing pose for ``params``."""
        import jax.numpy as jnp

        from envs import walk

        eng = self.engine
        self.state = eng.init()
        q = jnp.zeros(eng.n_joints)
        sens = walk.WalkSensors(q=q, gyro=jnp.zeros(3), accel=jnp.array([0.0, 0.0, 9.81]))
        st = self.state
        for _ in range(3):  # let the engine's COM model see its own pose
            st, tgt = self._step(params, st, jnp.zeros(3), sens.replace(q=st.desired))
        self.sim.beam(np.asarray([pose], float), joint_q=np.asarray(st.desired)[None])
        self.obs = self.sim.obs
        return self.obs

    def step(self, params, command):
        import jax.numpy as jnp

        self.state, tgt = self._step(params, self.state, jnp.asarray(command, jnp.float32),
                                     self.obs)
        self.targets = np.asarray(tgt)  # the joint targets sent this cycle
        self.obs = self.sim.step(self.targets)
        return self.obs


def run_walk(body_type=0, params=None, command=(0.3, 0.0, 0.0), seconds=20.0, settle=1.0,
             schedule=None, sim: WalkSim | None = None, frames=None, frame_every=2,
             renderer=None, camera=None, stop_on_fall=True):
    """Simulate and return a metrics dict.

    ``params`` is a WalkParams (default: the body type's hand-tuned default set) or a
    function ``t -> WalkParams`` (parameter-set switching); ``schedule`` an optional function
    ``t -> command`` (t in seconds after the settle time) overriding ``command``.
    """
    from envs import walk
    from envs.nao.obs import fallen

    sim = sim or WalkSim(body_type)
    if params is None:
        params = walk.load_walk_params(body_type)
    pfun = params if callable(params) else (lambda t, p=params: p)
    sim.reset(pfun(0.0))
    dt = 0.02
    n_settle = int(round(settle / dt))
    n_walk = int(round(seconds / dt))
    start_pos = start_yaw = None
    fell, fall_time = False, None
    com_errs, yaws, poses, ups = [], [], [], []
    t_wall = _time.time()
    for i in range(n_settle + n_walk):
        t = (i - n_settle) * dt
        if i == n_settle:
            start_pos = np.array(sim.obs.torso_pos[:2])
            start_yaw = _yaw(sim.obs.torso_quat)
        if i < n_settle:
            cmd = np.zeros(3)
        else:
            cmd = np.asarray(schedule(t) if schedule is not None else command, float)
        obs = sim.step(pfun(max(t, 0.0)), cmd)
        if i >= n_settle:
            s = sim.state
            com_errs.append(float(np.max(np.abs(np.asarray(s.com_err_buf).mean(0)))) * 1e3)
            yaws.append(_yaw(obs.torso_quat))
            poses.append(np.array(obs.torso_pos[:2]))
            ups.append(np.array(obs.torso_up[:2]))
        if frames is not None and renderer is not None and i % frame_every == 0:
            renderer.update_scene(sim.sim.d, camera=camera(sim.sim.d) if callable(camera)
                                  else camera)
            frames.append(renderer.render())
        if fallen(obs):
            fell = True
            fall_time = t
            if stop_on_fall:
                break
    end_pos = np.array(sim.obs.torso_pos[:2])
    walked = max(len(poses), 1) * dt
    disp = end_pos - (start_pos if start_pos is not None else end_pos)
    c, s_ = np.cos(start_yaw or 0.0), np.sin(start_yaw or 0.0)
    local = np.array([c * disp[0] + s_ * disp[1], -s_ * disp[0] + c * disp[1]])
    dyaw = float(np.sum(np.diff(np.unwrap(np.array([start_yaw or 0.0] + yaws))))) if yaws else 0.0
    # path velocity in the robot's own (current heading) frame, averaged over the walk
    body = np.zeros(2)
    if len(poses) > 1:
        P, Y = np.array(poses), np.array(yaws)
        dP, Ym = np.diff(P, axis=0), Y[:-1]
        body = np.array([np.sum(np.cos(Ym) * dP[:, 0] + np.sin(Ym) * dP[:, 1]),
                         np.sum(-np.sin(Ym) * dP[:, 0] + np.cos(Ym) * dP[:, 1])]) / walked
    return dict(
        body_type=int(body_type), command=[float(x) for x in np.asarray(command).ravel()],
        seconds=float(walked), distance=float(np.linalg.norm(disp)),
        displacement=[float(local[0]), float(local[1])], turned=dyaw,
        mean_velocity=[float(local[0] / walked), float(local[1] / walked), dyaw / walked],
        mean_body_velocity=[float(body[0]), float(body[1]), dyaw / walked],
        falls=int(fell), fall_time=fall_time,
        mean_com_error_mm=float(np.mean(com_errs)) if com_errs else 0.0,
        tilt_rms=float(np.sqrt(np.mean(np.sum(np.square(ups), 1)))) if ups else 0.0,
        wall_seconds=float(_time.time() - t_wall),
    )


def _parse_command(text):
    v = [float(x) for x in text.split(",")]
    if len(v) != 3:
        raise argparse.ArgumentTypeError("--command needs vx,vy,vtheta")
    return v


def make_renderer(m, width=480, height=360):
    import mujoco

    return mujoco.Renderer(m, height=height, width=width)


def tracking_camera(distance=1.2, azimuth=135.0, elevation=-20.0):
    import mujoco

    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation

    def fn(d):
        cam.lookat[:] = [d.qpos[0], d.qpos[1], 0.25]
        return cam

    return fn


def start_clip(m, fps: int, distance: float = 1.6):
    """(renderer, tracking camera, frame list, cycles per frame) of a replay's clip."""
    return make_renderer(m), tracking_camera(distance), [], max(1, int(round(1.0 / (fps * 0.02))))


def finish_clip(path, frames, every: int, renderer) -> str:
    """Write a replay's clip (one frame every ``every`` 20 ms cycles); returns ``path``."""
    write_video(path, frames, fps=round(1.0 / (every * 0.02)))
    renderer.close()
    return path


def write_video(path, frames, fps):
    import imageio.v2 as imageio

    if path.endswith(".gif"):
        imageio.mimsave(path, frames, duration=1.0 / fps, loop=0)
    else:
        with imageio.get_writer(path, fps=fps, codec="libx264", quality=6,
                                macro_block_size=8) as w:
            for f in frames:
                w.append_data(f)


def walk_set_params(body_type: int, set_name: str = "default", path=None, tie="auto",
                    ratio: float = 1.0):
    """The WalkParams of walk set ``set_name`` with a parameter file's values over it.

    The file may use the release's names (``utwalk_phase_length``), plain names, or a run's
    registry names (``walk_goto.phase_length``: only the block of ``set_name`` is read).
    ``tie``: ``"on"`` sets max_step_size_y to max_step_size_x (as the walk tasks learn it),
    ``"auto"`` does so when the file gave a registry walk block; tied, max_step_size_y is
    ``ratio`` times max_step_size_x (a walk task's ``step_y_ratio``). An unknown walk parameter
    is a ``ValueError`` naming the closest; an unreadable file a ``ParamError``."""
    import difflib

    from envs import walk
    from envs.tasks.blocks import WALK_BLOCKS

    ratio = walk.check_step_y_ratio(ratio)
    d = walk.walk_param_dict(body_type, set_name)
    from_registry = False
    if path:
        extra = walk._read_param_file(path)
        pre = walk.SET_PREFIXES.get(set_name, "")
        mine = [b for b, which in WALK_BLOCKS.items() if which == set_name]
        for k, v in extra.items():
            if "." in k:  # a run's registry name: block.parameter
                block, k = k.split(".", 1)
                if block not in mine:
                    continue
                from_registry = True
            k = k[len(pre):] if pre and k.startswith(pre) else k
            if k not in walk.ALL_PARAM_NAMES:
                close = difflib.get_close_matches(k, walk.ALL_PARAM_NAMES, n=3)
                raise ValueError(f"unknown walk parameter {k!r} in {path}"
                                 + (f" (closest: {', '.join(close)})" if close else ""))
            d[k] = v
    if tie == "on" or (tie == "auto" and from_registry):
        d["max_step_size_y"] = d["max_step_size_x"] * ratio
    return walk.WalkParams.from_dict(d)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="evaluate.py walk", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--body-type", type=int, default=0, choices=range(5))
    ap.add_argument("--command", type=_parse_command, default=[0.3, 0.0, 0.0],
                    help="vx,vy,vtheta (m/s, m/s, rad/s)")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--settle", type=float, default=1.0, help="standing time before walking")
    ap.add_argument("--set", default="default", help="parameter set (default, sprint, ...)")
    ap.add_argument("--params", default=None,
                    help="parameter file overriding the set's values: the release's names "
                    "(utwalk_phase_length), plain names, or a run's registry names "
                    "(walk_goto.phase_length: the block of --set; other blocks are skipped)")
    ap.add_argument("--tie-step-xy", choices=("auto", "on", "off"), default="auto",
                    help="max_step_size_y = max_step_size_x, as the walk tasks learn it "
                    "(auto: on when --params gave a registry walk block)")
    ap.add_argument("--step-y-ratio", type=float, default=1.0,
                    help="tied, max_step_size_y = RATIO * max_step_size_x (the walk task's "
                    "step_y_ratio; 1 is Appendix A's tie)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--video", default=None, help="write a clip (.mp4 or .gif)")
    ap.add_argument("--fps", type=int, default=25)
    args = ap.parse_args(argv)
    if args.video:
        headless_gl()  # before mujoco is imported below

    with contextlib.redirect_stdout(io.StringIO()):  # mujoco/jax import chatter
        from envs import walk  # noqa: F401
    from oll.params import ParamError

    try:
        params = walk_set_params(args.body_type, args.set, args.params, args.tie_step_xy,
                                 args.step_y_ratio)
    except (ValueError, ParamError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    frames = renderer = camera = None
    every = 1
    sim = WalkSim(args.body_type)
    if args.video:
        renderer = make_renderer(sim.m)
        camera = tracking_camera()
        frames = []
        every = max(1, int(round(1.0 / (args.fps * 0.02))))
    with contextlib.redirect_stdout(io.StringIO()) if args.json else contextlib.nullcontext():
        res = run_walk(args.body_type, params, args.command, args.seconds, args.settle,
                       sim=sim, frames=frames, frame_every=every, renderer=renderer,
                       camera=camera)
    if args.video:
        write_video(args.video, frames, fps=round(1.0 / (every * 0.02)))
        renderer.close()
        res["video"] = args.video
    res["set"] = args.set
    print_result(res, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())

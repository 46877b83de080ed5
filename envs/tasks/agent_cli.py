"""``scripts/evaluate.py agent``: replay a walking-agent task in MuJoCo C and print its
measurements.

    python scripts/evaluate.py agent --layer Kick_Fast_Behavior --json
    python scripts/evaluate.py agent --layer Walk_ApproachToKick --params runs/x/params/all.txt \\
        --scenarios 8 --seed 3 --json
    python scripts/evaluate.py agent --layer GetUp_Front_Behavior --video getup.mp4

The tasks it replays are those whose agent is the walking agent, apart from the walk
courses (``scripts/evaluate.py course``):
- the ball tasks: Walk_PositionToDribble, Walk_ApproachToKick and the four kick behaviours,
  whose robot and ball are placed from ``sample_start(key) -> (pose, ball)``;
- the getup behaviours and KickOff_Kick_Behavior (two robots in one world: ``n_robots``
  and ``with_ball`` in the task's info), started from the MJX start state itself
  (``state_start(theta, key) -> (qpos, qvel, agent)``).

Their starts, agent, record and score are the training task's own (the same functions), so
one measurement serves both. Only the physics is MuJoCo C instead of MJX. Scenario i starts
from key ``fold_in(PRNGKey(seed), i)``.

``--params`` files (registry names, e.g. a run's ``params/all.txt``) are applied over the
defaults; ``--option key=value`` sets a task option. Prints per scenario the task's metrics and its fitness, and their means.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys
import time

from envs.cli_output import print_result


class _State:
    """What a task's ``record`` reads from a world state, from a MuJoCo C world."""

    def __init__(self, obs, data, t, policy_state):
        self.obs, self.data, self.time, self.policy_state = obs, data, t, policy_state


def replay(task, m, theta, key, frames=None, renderer=None, camera=None, every=2) -> dict:
    """One scenario in MuJoCo C with the task's agent; its fitness and metrics."""
    import jax
    import jax.numpy as jnp
    import mujoco
    import numpy as np

    from envs import field
    from envs.nao.sim import CSim

    info = task.info
    sim = CSim(m)
    th = jnp.asarray(theta, jnp.float32)
    if "state_start" in info:  # the start state itself (the getup behaviours' falls)
        q, v, ps = info["state_start"](th, key)
        mujoco.mj_resetData(m, sim.d)
        sim.d.qpos[:] = np.asarray(q, np.float64)
        sim.d.qvel[:] = np.asarray(v, np.float64)
        mujoco.mj_forward(m, sim.d)
        sim._start()
    else:
        pose, ball = (np.asarray(x, float) for x in info["sample_start"](key))
        sim.beam(pose[None], joint_q=np.asarray(info["stand"])[None],
                 ball=np.array([ball[0], ball[1], field.BALL_RADIUS]))
        q0 = jnp.asarray(sim.d.qpos[sim.L.qadr.reshape(-1)], jnp.float32)
        ps = info["make_agent"](th, q0, True)
    policy, record = _jitted(info["policy"]), _recorder(info["record"])
    obs, rows = sim.obs, []
    for i in range(info["cycles"]):
        cmd, ps = policy(None, obs, ps)
        obs = sim.step(np.asarray(cmd.targets), scale=np.asarray(cmd.scale))
        rows.append(jax.device_get(record(obs, np.array(sim.d.geom_xpos),
                                          np.array(sim.d.geom_xmat), np.float32(sim.t), ps)))
        if frames is not None and i % every == 0:
            renderer.update_scene(sim.d, camera=camera(sim.d))
            frames.append(renderer.render())
    rec = {k: jnp.asarray(np.stack([r[k] for r in rows])) for k in rows[0]}
    f, met = info["score"](rec)
    return {"fitness": float(f), **{k: float(v) for k, v in met.items()}}


class _Geoms:
    """The geom poses of a MuJoCo C world, as the recorder reads them from mjx.Data."""

    def __init__(self, geom_xpos, geom_xmat):
        self.geom_xpos, self.geom_xmat = geom_xpos, geom_xmat


def _recorder(record):
    """``record`` jitted over plain arrays: (obs, geom_xpos, geom_xmat, time, agent state)."""
    import jax

    key = ("record", record)
    if key not in _JIT:
        _JIT[key] = jax.jit(lambda obs, xpos, xmat, t, ps: record(
            _State(obs, _Geoms(xpos, xmat), t, ps)))
    return _JIT[key]


_JIT = {}


def _jitted(fn):
    import jax

    if fn not in _JIT:
        _JIT[fn] = jax.jit(fn)
    return _JIT[fn]


def evaluate_agent_task(layer: str, param_files=(), body_type: int = 0, scenarios: int = 4,
                       seed: int = 0, video=None, fps: int = 25,
                       curriculum="configs/curriculum/oll2014.yaml",
                       task_options: dict | None = None) -> dict:
    """Replay ``scenarios`` scenarios of walking-agent task ``layer`` in MuJoCo C
    (``task_options`` over the layer's own); ``curriculum`` is a curriculum file or a built
    curriculum (a run's own, ``oll.config.run_curriculum``)."""
    import jax
    import numpy as np

    from envs.tasks import common
    from envs.tasks.build import build_layer

    cur, lay, options, task = build_layer(curriculum, layer, body_type=body_type,
                                          task_options=task_options, scenarios=scenarios)
    info = task.info
    if not (info.get("ball_task") or "state_start" in info):
        raise SystemExit(f"error: layer {layer!r} (task {lay.task!r}) is not a walking-agent "
                         "task (dribble, approach, kick, getup or kickoff behaviour; walk "
                         "courses: scripts/evaluate.py course)")
    reg = cur.registry
    theta = reg.read_param_files(list(param_files)) if param_files else reg.defaults
    m = common.world(body_type, info.get("n_robots", 1),
                     bool(info.get("ball_task") or info.get("with_ball")),
                     options.get("physics"))[0]
    frames = renderer = camera = None
    every = 1
    if video:
        from envs.walk_cli import start_clip

        renderer, camera, frames, every = start_clip(m, fps)
    runs, t0 = [], time.perf_counter()
    for i in range(scenarios):
        met = replay(task, m, theta, jax.random.fold_in(jax.random.PRNGKey(seed), i), frames,
                     renderer, camera, every)
        runs.append({"scenario": i, **{k: round(v, 4) for k, v in met.items()}})
    out = {"layer": layer, "task": lay.task, "body_type": body_type,
           "params": list(param_files), "seed": seed, "scenarios": runs,
           "mean": {k: round(float(np.mean([r[k] for r in runs])), 4)
                    for k in runs[0] if k != "scenario"},
           "wall_seconds": round(time.perf_counter() - t0, 2)}
    if video:
        from envs.walk_cli import finish_clip

        out["video"] = finish_clip(video, frames, every, renderer)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="evaluate.py agent", description=__doc__.split("\n")[0])
    p.add_argument("--layer", default="Kick_Fast_Behavior")
    p.add_argument("--params", action="append", default=[])
    p.add_argument("--body-type", type=int, default=0)
    p.add_argument("--scenarios", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="a task option over the layer's own (e.g. kick_speed=0.1)")
    p.add_argument("--video")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.scenarios < 1:
        raise SystemExit("error: --scenarios must be >= 1")
    with contextlib.redirect_stdout(io.StringIO()):  # mujoco.mjx's import banner
        import mujoco.mjx  # noqa: F401
    from envs.tasks.build import parse_option

    options = dict(parse_option(kv, "--option") for kv in a.option)
    out = evaluate_agent_task(a.layer, a.params, a.body_type, a.scenarios, a.seed, a.video,
                             task_options=options)
    print_result(out, a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Mid-stride states of the walking Nao: where the getup tasks' falls out of walking start.

A getup trial that starts "out of walking" takes one of these states (the robot walking with
its body type's hand-tuned walk set under some omnidirectional command, caught at some
moment of a stride), places it at the trial's position and heading, adds a push and holds
the joint targets of that moment while it falls: the agent stops the walk when it is hit.

The states are simulated once, in MuJoCo C with the walk engine in the loop
(``envs.walk_cli.WalkSim``), and stored in ``data/walking_states.npz`` (float32, a few
hundred per body type), so a getup layer pays nothing for them at build time. Regenerate
with ``python -m envs.tasks.walking_falls`` after changing the walk engine, its parameter
files or the robot model; the getup tasks record the file's digest in their resolved config,
so an old checkpoint will not resume on new states.

Each state is stored relative to the robot's own heading: root x, y = 0 and yaw = 0, the
root's world-frame linear velocity rotated with it (the free joint's angular velocity is in
the body frame and needs no turn).
"""
from __future__ import annotations

import functools
import hashlib
import math
import os

import numpy as np

PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "walking_states.npz")
BODY_TYPES = (0, 1, 2, 3, 4)
COMMAND_BOX = ((-0.3, 0.8), (-0.3, 0.3), (-1.0, 1.0))  # vx, vy (m/s), vtheta (rad/s)


def _yaw(quat) -> float:
    w, x, y, z = quat
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def heading_relative(qpos, qvel, root: int, root_dof: int):
    """(qpos, qvel) turned and moved so the root stands at x = y = 0 with yaw 0."""
    q, v = np.array(qpos, np.float64), np.array(qvel, np.float64)
    yaw = _yaw(q[root + 3:root + 7])
    c, s = math.cos(-yaw), math.sin(-yaw)
    q[root:root + 2] = 0.0
    turn = np.array([math.cos(-yaw / 2), 0.0, 0.0, math.sin(-yaw / 2)])
    w1, x1, y1, z1 = turn
    w2, x2, y2, z2 = q[root + 3:root + 7]
    q[root + 3:root + 7] = [w1 * w2 - z1 * z2, w1 * x2 - z1 * y2, w1 * y2 + z1 * x2,
                            w1 * z2 + z1 * w2]
    vx, vy = v[root_dof], v[root_dof + 1]
    v[root_dof:root_dof + 2] = [c * vx - s * vy, s * vx + c * vy]
    return q, v


def simulate(body_type: int, n_commands: int = 16, per_command: int = 8, seed: int = 0,
             settle: float = 0.6, walk: float = 3.0, earliest: float = 0.6) -> dict:
    """Walk ``n_commands`` random commands (uniform in :data:`COMMAND_BOX`) for ``walk`` s
    each after ``settle`` s standing, and keep ``per_command`` states at random cycles after
    ``earliest`` s of walking while the robot is upright. Returns qpos, qvel (heading
    relative), hold (the joint targets sent at that cycle) and command per state."""
    from envs import walk as W
    from envs.nao.obs import fallen
    from envs.walk_cli import WalkSim

    rng = np.random.default_rng(seed + 1000 * body_type)
    sim = WalkSim(body_type)
    params = W.load_walk_params(body_type)
    L = sim.sim.L
    root, rdof = int(L.root_qadr.reshape(-1)[0]), int(L.root_dadr.reshape(-1)[0])
    n_settle, n_walk, first = (round(x / 0.02) for x in (settle, walk, earliest))
    out = {"qpos": [], "qvel": [], "hold": [], "command": []}
    for _ in range(n_commands):
        cmd = np.array([rng.uniform(*b) for b in COMMAND_BOX])
        keep = set(rng.choice(np.arange(first, n_walk), per_command, replace=False).tolist())
        sim.reset(params)
        for i in range(n_settle + n_walk):
            walking = i >= n_settle
            obs = sim.step(params, cmd if walking else np.zeros(3))
            if fallen(obs):
                break
            if walking and (i - n_settle) in keep:
                q, v = heading_relative(sim.sim.d.qpos, sim.sim.d.qvel, root, rdof)
                out["qpos"].append(q)
                out["qvel"].append(v)
                out["hold"].append(np.array(sim.targets, np.float64))  # held from now on
                out["command"].append(cmd)
    return {k: np.asarray(v, np.float32) for k, v in out.items()}


def generate(path: str | None = None, body_types=BODY_TYPES, **kw) -> str:
    """Simulate every body type's states and write them to ``path`` (a new file: an existing
    one is replaced only once the new one is complete)."""
    path = path or PATH
    arrays = {}
    for bt in body_types:
        for k, v in simulate(bt, **kw).items():
            arrays[f"type{bt}/{k}"] = v
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp.npz"
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, path)
    return path


@functools.lru_cache(maxsize=None)
def _file(path: str):
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: walking states missing (python -m "
                                "envs.tasks.walking_falls writes them)")
    with open(path, "rb") as f:
        raw = f.read()
    try:
        import io

        data = dict(np.load(io.BytesIO(raw)))
    except Exception as e:  # noqa: BLE001 - any unreadable file gets one line naming it
        raise ValueError(f"{path}: not a readable walking-state file ({e})") from None
    return data, hashlib.sha256(raw).hexdigest()[:12]


def digest(path: str | None = None) -> str:
    """Content digest of the state file (part of a getup task's resolved config)."""
    return _file(path or PATH)[1]


def load(body_type: int, nq: int, nv: int, n_joints: int, path: str | None = None) -> dict:
    """The states of ``body_type`` as float32 arrays, checked against the world's sizes."""
    path = path or PATH
    data, _ = _file(path)
    key = f"type{int(body_type)}/"
    states = {k[len(key):]: v for k, v in data.items() if k.startswith(key)}
    want = {"qpos": nq, "qvel": nv, "hold": n_joints}
    for name, width in want.items():
        a = states.get(name)
        if a is None or a.ndim != 2 or a.shape[1] != width or len(a) == 0:
            raise ValueError(f"{path}: {key}{name} should be (N, {width}) for this model, got "
                             f"{None if a is None else a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{path}: {key}{name} holds non-finite values")
    if not len(states["qpos"]) == len(states["qvel"]) == len(states["hold"]):
        raise ValueError(f"{path}: {key} arrays differ in length")
    return states


def main(argv=None):
    import argparse

    p = argparse.ArgumentParser(description="Simulate the walking states of the getup "
                                "tasks' falls out of walking (MuJoCo C).")
    p.add_argument("-o", "--output", default=None, help=f"default {PATH}")
    p.add_argument("--commands", type=int, default=16)
    p.add_argument("--per-command", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    path = generate(a.output, n_commands=a.commands, per_command=a.per_command, seed=a.seed)
    data, dig = _file.__wrapped__(path)
    for bt in BODY_TYPES:
        print(f"type {bt}: {len(data[f'type{bt}/qpos'])} states")
    _file.cache_clear()
    print(f"wrote {path} (digest {dig})")


if __name__ == "__main__":
    main()

"""The hand-tuned walks on the simulated Nao (MuJoCo C physics, the engine jitted per cycle).

Default suite: body type 0, every gait for 20 s, plus a mid-walk parameter-set transition
test and a go-to-target run with set switching. The full matrix (types 0-4 x gaits) is
``-m slow``.
"""
import numpy as np
import pytest

from envs import walk, walk_cli

SECONDS = 20.0

# gait -> (command vx, vy, vtheta; check on the measured mean velocity)
GAITS = {
    "forward": ((0.8, 0.0, 0.0), lambda v: v[0] >= 0.3),
    "backward": ((-0.3, 0.0, 0.0), lambda v: v[0] <= -0.03),
    "sideways": ((0.0, 0.4, 0.0), lambda v: v[1] >= 0.03),
    "sideways_right": ((0.0, -0.4, 0.0), lambda v: v[1] <= -0.03),
    "turn": ((0.0, 0.0, 1.5), lambda v: v[2] >= 0.2 and abs(v[0]) < 0.1),
    "curve": ((0.5, 0.0, 0.6), lambda v: v[0] >= 0.05 and v[2] >= 0.1),
}
# full speed: a saturating request (the engine clips it to the set's max step)
GAITS["forward"] = ((3.0, 0.0, 0.0), GAITS["forward"][1])
DEFAULT_GAITS = ("forward", "backward", "sideways", "turn", "curve")

_SIMS = {}


def _sim(body_type):
    if body_type not in _SIMS:
        _SIMS[body_type] = walk_cli.WalkSim(body_type)
    return _SIMS[body_type]


def _check_gait(body_type, gait):
    cmd, ok = GAITS[gait]
    r = walk_cli.run_walk(body_type, None, cmd, SECONDS, sim=_sim(body_type))
    assert r["falls"] == 0, (gait, r)
    assert ok(r["mean_body_velocity"]), (gait, r["mean_body_velocity"])
    return r


def _check_stop(body_type):
    """Walk forward 5 s, then a zero request: the robot stops, stands still, does not fall."""
    sim = _sim(body_type)
    poses = []

    def schedule(t):
        return (3.0, 0.0, 0.0) if t < 5.0 else (0.0, 0.0, 0.0)

    r = walk_cli.run_walk(body_type, None, (3.0, 0.0, 0.0), 5.0, sim=sim, schedule=schedule)
    assert r["falls"] == 0
    moved = np.array(sim.obs.torso_pos[:2])
    for _ in range(int(15.0 / 0.02)):
        sim.step(walk.load_walk_params(body_type), (0.0, 0.0, 0.0))
        poses.append(np.array(sim.obs.torso_pos[:3]))
    poses = np.array(poses)
    from envs.nao.obs import fallen

    assert not bool(fallen(sim.obs))
    assert bool(sim.state.standing)
    # still for the last 10 s (no creeping), and upright
    assert np.linalg.norm(poses[-1, :2] - poses[250, :2]) < 0.05
    assert np.linalg.norm(moved - poses[-1, :2]) < 0.5


@pytest.mark.parametrize("gait", DEFAULT_GAITS)
def test_type0_gaits(gait):
    _check_gait(0, gait)


def test_type0_stop():
    _check_stop(0)


def _check_transitions(body_type):
    """Switching between two different hand-tuned sets every 1.5 s mid-walk: no fall."""
    a = walk.load_walk_params(body_type, "default")
    b = walk.load_walk_params(body_type, "sprint")
    assert not np.allclose(np.asarray(a.to_vector()), np.asarray(b.to_vector()))

    def pick(t):
        return a if int(t / 1.5) % 2 == 0 else b

    def schedule(t):  # forward, then a curve, then turning on the spot
        return (3.0, 0.0, 0.0) if t < 8 else ((0.5, 0.0, 0.6) if t < 14 else (0.0, 0.0, 1.5))

    r = walk_cli.run_walk(body_type, pick, (3.0, 0, 0), SECONDS, sim=_sim(body_type),
                          schedule=schedule)
    assert r["falls"] == 0, r
    # and between the default and the positioning set while side-stepping
    c = walk.load_walk_params(body_type, "positioning")
    r = walk_cli.run_walk(body_type, lambda t: a if int(t / 1.5) % 2 == 0 else c,
                          (0.0, 0.4, 0.0), 10.0, sim=_sim(body_type))
    assert r["falls"] == 0, r


def test_type0_set_transitions():
    _check_transitions(0)


@pytest.mark.slow  # the walk-course tasks' C replay (tests/test_walk_course.py) covers it
def test_type0_go_to_target_with_set_switching():
    """The go-to-target controller walks to a target 2.5 m away (turning toward it first,
    sprint set once aligned) and stops there."""
    import jax
    import jax.numpy as jnp

    from envs import behaviors as B

    sim = _sim(0)
    sets = B.WalkSets.for_body_type(0)
    cfg = B.GotoConfig()
    target = jnp.array([1.5, 2.0])

    @jax.jit
    def control(obs):
        pose = B.pose_from_obs(obs)
        cmd, info = B.go_to_target(pose, target, cfg)
        return cmd, B.select_walk_set(pose, target, cfg=cfg)

    sim.reset(sets.pick(0))
    used = set()
    step = jax.jit(sim.engine.step)
    from envs.nao.obs import fallen

    for i in range(int(25.0 / 0.02)):
        cmd, idx = control(sim.obs)
        used.add(int(idx))
        sim.state, q = step(sets.pick(idx), sim.state, cmd, sim.obs)
        sim.obs = sim.sim.step(np.asarray(q))
        assert not bool(fallen(sim.obs)), i
    dist = np.linalg.norm(np.asarray(sim.obs.torso_pos[:2]) - np.asarray(target))
    assert dist < 0.25, dist
    assert {B.DEFAULT, B.SPRINT} <= used


@pytest.mark.slow
@pytest.mark.parametrize("body_type", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("gait", list(GAITS))
def test_all_types_gaits(body_type, gait):
    _check_gait(body_type, gait)


@pytest.mark.slow
@pytest.mark.parametrize("body_type", [1, 2, 3, 4])
def test_all_types_stop(body_type):
    _check_stop(body_type)


@pytest.mark.slow
@pytest.mark.parametrize("body_type", [1, 2, 3, 4])
def test_all_types_set_transitions(body_type):
    _check_transitions(body_type)


@pytest.mark.slow
@pytest.mark.parametrize("body_type", [0, 1, 2, 3, 4])
def test_all_types_sprint(body_type):
    r = walk_cli.run_walk(body_type, walk.load_walk_params(body_type, "sprint"), (3.0, 0, 0),
                          SECONDS, sim=_sim(body_type))
    assert r["falls"] == 0 and r["mean_body_velocity"][0] >= 0.3, r


@pytest.mark.slow  # ~22 s CLI compile
def test_evaluate_cli_json():
    """`evaluate.py walk ... --json` prints one clean JSON object with the metrics."""
    import json
    import os
    import subprocess
    import sys

    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out = subprocess.run(
        [sys.executable, os.path.join(root, "scripts", "evaluate.py"), "walk", "--body-type", "0",
         "--command", "3,0,0", "--seconds", "3", "--json"],
        capture_output=True, text=True, timeout=600, env=dict(os.environ), cwd=root)
    assert out.returncode == 0, out.stderr[-2000:]
    res = json.loads(out.stdout)
    for k in ("distance", "mean_velocity", "falls", "mean_com_error_mm"):
        assert k in res
    assert res["falls"] == 0 and res["mean_velocity"][0] > 0.1


@pytest.mark.parametrize("text, match", [
    ("walk_height\t0.2\nwalk_height\t0.3\n", r":2:1: .*walk_height.* (twice|again|more than once)"),
    ("walk_height\tnan\n", r":1:.*finite"),
])
def test_walk_param_files_use_the_one_reader(tmp_path, text, match):
    """Walk parameter files go through oll.params' reader: a repeated name or a non-finite
    value is an error naming file:line, not a silent last-wins or NaN gait."""
    from oll.params import ParamError

    f = tmp_path / "w.txt"
    f.write_text(text)
    with pytest.raises(ParamError, match=match):
        walk._read_param_file(str(f))

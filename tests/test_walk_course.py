"""Walk courses: the file format, the Appendix C.1 score, the walking agent (getups after a
fall), the C replay CLI and the walk tasks' configs.

The walk tasks' null policy (standing still scores 0 on every leg) and a tiny-batch MJX run
of each are in ``tests/test_task_null_policy.py`` with every other task; MJX against the C
replay is ``test_walk_mjx_and_c_replay_agree`` (slow).
"""
import json
import math
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from envs import walk as W
from envs.tasks import course as C
from envs.tasks import walking
from oll import tasks

TINY = {"legs": [
    {"name": "fwd", "segments": [{"kind": "target", "x": 1.0, "y": 0.0, "seconds": 2.0},
                                 {"kind": "stop", "seconds": 0.5}]},
    {"name": "side", "segments": [{"kind": "target", "x": 0.0, "y": 0.5, "seconds": 1.5}]}]}


@pytest.fixture
def tiny(tmp_path):
    p = tmp_path / "tiny.json"
    p.write_text(json.dumps(TINY))
    return str(p)


def test_shipped_courses_load_and_cover_figure_c6():
    c = C.load_course("gototarget")
    names = {leg.name for leg in c.legs}
    for kind in ("long_forward", "long_backward", "long_left_then_right", "curve",
                 "quick_direction_changes", "stop_and_go", "left_right_switching",
                 "noisy_target", "weave_45", "extreme_direction_changes",
                 "quick_moves_with_stops", "quick_left_right", "spiral_ccw", "spiral_cw"):
        assert kind in names
    assert {s.kind for leg in c.legs for s in leg.segments} == {"target", "stop"}
    held = C.load_course("heldout")
    assert not {leg.segments for leg in c.legs} & {leg.segments for leg in held.legs}
    assert not {leg.name for leg in c.legs} & {leg.name for leg in held.legs}
    one = C.load_course("configs/courses/forward10.json")
    assert len(one.legs) == 1 and one.cycles == 500
    a = c.arrays()
    assert a["kind"].shape == (len(c.legs), c.n_segments)
    assert np.all(a["end"][a["kind"] >= 0] <= c.cycles)


@pytest.mark.parametrize("data, match", [
    ([], "must be a JSON object"),
    ({"segments": [], "legs": []}, "either segments"),
    ({"segs": []}, "unknown key"),
    ({"segments": []}, "non-empty list"),
    ({"segments": [{"kind": "run", "seconds": 1}]}, "kind must be one of"),
    ({"segments": [{"kind": "target", "x": 1, "seconds": 1}]}, "needs x and y"),
    ({"segments": [{"kind": "stop"}]}, "seconds missing"),
    ({"segments": [{"kind": "stop", "seconds": -1}]}, "must be > 0"),
    ({"segments": [{"kind": "stop", "seconds": 1e9}]}, "longer than 120"),
    ({"segments": [{"kind": "target", "x": float("nan"), "y": 0, "seconds": 1}]}, "finite"),
    ({"segments": [{"kind": "target", "x": "1", "y": 0, "seconds": 1}]}, "finite number"),
    ({"segments": [{"kind": "stop", "seconds": 1, "speed": 2}]}, "unknown key"),
    ({"legs": [{"name": "a", "segments": [{"kind": "stop", "seconds": 1}]}, 3]}, "legs\\[1\\]"),
])
def test_bad_course_files_are_one_line_naming_the_place(tmp_path, data, match):
    p = tmp_path / "c.json"
    p.write_text(json.dumps(data))
    with pytest.raises(C.CourseError, match=match) as e:
        C.load_course(str(p))
    assert str(p) in str(e.value) and "\n" not in str(e.value)


def test_missing_and_malformed_course_files(tmp_path):
    with pytest.raises(C.CourseError, match="not found"):
        C.load_course(str(tmp_path / "none.json"))
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(C.CourseError, match="not valid JSON"):
        C.load_course(str(p))


def _score(pos, fallen=None, segs=None, pos0=(0.0, 0.0)):
    segs = segs or [{"kind": "target", "x": 1.0, "y": 0.0, "seconds": 2.0}]
    c = C.parse_course({"segments": segs})
    a = c.arrays()
    pos = jnp.asarray(pos, jnp.float32)
    fallen = jnp.zeros(len(pos), bool) if fallen is None else jnp.asarray(fallen)
    r, met = C.score_leg(jnp.asarray(pos0, jnp.float32), pos, fallen, a["kind"][0],
                         jnp.asarray(a["xy"][0]), a["start"][0], a["end"][0])
    return np.asarray(r), {k: float(v) for k, v in met.items()}


def test_score_reached_early_extrapolates_and_not_reached_counts_the_gain():
    n = 100  # 2 s
    # reaches the target (within 0.1 m) at cycle 49 of 100: d_target * 100 / 50
    x = np.minimum(np.arange(1, n + 1) * 0.95 / 50, 0.95)
    r, met = _score(np.stack([x, np.zeros(n)], 1))
    gain = (1.0 - 0.0) - (1.0 - x[np.argmax(1.0 - x < C.REACH)])
    first = int(np.argmax(1.0 - x < C.REACH))
    assert r[0] == pytest.approx((gain - C.STILL) * n / (first + 1), rel=1e-4)
    assert met["targets_reached"] == 1
    # never reached: the plain gain, no extrapolation
    x = np.linspace(0.0, 0.5, n)
    r, met = _score(np.stack([x, np.zeros(n)], 1))
    assert r[0] == pytest.approx(0.5 - C.STILL, abs=1e-4) and met["targets_reached"] == 0
    # walking away is negative
    r, _ = _score(np.stack([-x, np.zeros(n)], 1))
    assert r[0] == pytest.approx(-(0.5 - C.STILL), abs=1e-4)


def test_score_stop_fall_standing_and_padding():
    segs = [{"kind": "stop", "seconds": 1.0}, {"kind": "target", "x": 0.0, "y": 1.0,
                                               "seconds": 1.0}]
    n = 100
    still = np.zeros((n, 2)) + 1e-4 * np.sin(np.arange(n))[:, None]  # sway only
    r, met = _score(still, segs=segs)
    assert r[1] == 0.0 and abs(r[0]) < 0.02 and met["score"] <= 0.0
    # a stop segment costs the path length, wherever it leads
    walk = np.zeros((n, 2))
    walk[:50, 0] = np.linspace(0.01, 0.5, 50)
    walk[50:, 0] = 0.5
    r, met = _score(walk, segs=segs)
    assert r[0] == pytest.approx(-0.5, abs=1e-4) and met["moved_on_stops"] == pytest.approx(
        0.5, abs=1e-4)
    # a fall inside a segment costs 5 there
    fallen = np.zeros(n, bool)
    fallen[70] = True
    r, met = _score(still, fallen, segs=segs)
    assert r[1] == pytest.approx(-C.FALL_PENALTY) and met["falls"] == 1
    # a leg shorter than the course's longest: padding scores nothing
    c = C.parse_course({"legs": [{"segments": segs}, {"segments": segs[:1]}]})
    a = c.arrays()
    assert a["kind"][1, 1] == -1
    r, _ = C.score_leg(jnp.zeros(2), jnp.asarray(walk, jnp.float32), jnp.zeros(n, bool),
                       a["kind"][1], jnp.asarray(a["xy"][1]), a["start"][1], a["end"][1])
    assert float(r[1]) == 0.0


def test_to_world_rotates_course_positions():
    p = C.to_world(jnp.array([[1.0, 0.0], [0.0, 2.0]]), jnp.array([1.0, -1.0, math.pi / 2]))
    assert np.allclose(np.asarray(p), [[1.0, 0.0], [-1.0, -1.0]], atol=1e-6)


def test_walk_set_ties_step_y_to_x_and_keeps_toe_terms():
    base = W.walk_defaults(4, "default")
    theta = jnp.asarray(np.arange(40, dtype=np.float32))
    p = walking.walk_set(theta, slice(5, 32), base, tie=True)
    v = np.asarray(p.to_vector(33))
    assert v[1] == 6.0 and v[2] == 6.0 and v[0] == 5.0  # theta[5 + 1] for x and for y
    assert np.allclose(v[27:], base[27:])  # type 4's toe terms stay hand-tuned
    p = walking.walk_set(theta, None, W.walk_defaults(0, "sprint"), tie=False)
    assert np.allclose(np.asarray(p.to_vector(27)), W.walk_defaults(0, "sprint"))
    p = walking.walk_set(theta, slice(5, 32), base, tie=True, ratio=0.5)
    v = np.asarray(p.to_vector(33))
    assert v[1] == 6.0 and v[2] == 3.0  # y = ratio * x, still one learned value


def test_walk_cli_sets_honour_the_step_y_ratio(tmp_path):
    from envs.walk_cli import walk_set_params

    f = tmp_path / "p.txt"
    f.write_text("walk_goto.max_step_size_x\t80.0\n")
    assert walk_set_params(0, "default", str(f)).max_step_size_y == 80.0  # auto: tied
    p = walk_set_params(0, "default", str(f), ratio=0.75)
    assert float(p.max_step_size_y) == 60.0 and float(p.max_step_size_x) == 80.0
    with pytest.raises(ValueError, match="step_y_ratio"):
        walk_set_params(0, "default", str(f), ratio=0.0)


def test_walk_task_configs_are_checked(tiny):
    cfg = tasks.resolved_config("walk_sprint", course=tiny)
    assert cfg["sets.sprint"] == "walk_sprint" and cfg["sets.default"] == "walk_goto"
    assert cfg["course_digest"] == C.course_digest(C.load_course(tiny))
    with pytest.raises(ValueError, match="unknown walk-set slot"):
        tasks.configure("walk_goto_target", sets={"fast": "walk_goto"})
    with pytest.raises(ValueError, match="course_digest"):
        tasks.configure("walk_goto_target", course=tiny, course_digest="0" * 12)
    with pytest.raises(ValueError, match="walk_goto_target.*course.json: course file not found"):
        tasks.configure("walk_goto_target", course="/nonexistent/course.json")
    with pytest.raises(ValueError, match="settle"):
        tasks.configure("walk_goto_target", settle=-1.0)
    # an option added after runs were recorded: absent from the identity at its old value
    for task in ("walk_goto_target", "walk_sprint", "walk_approach_to_kick",
                 "getup_front_behavior"):
        assert "step_y_ratio" not in tasks.resolved_config(task)
    assert tasks.resolved_config("walk_goto_target", step_y_ratio=0.77)["step_y_ratio"] == 0.77
    for bad in (0.0, -0.5, 3.0, float("nan"), "0.7"):
        with pytest.raises(ValueError, match="step_y_ratio"):
            tasks.configure("walk_goto_target", step_y_ratio=bad)


def test_c_replay_cli_walks_a_course_and_rejects_bad_files(tiny, tmp_path, capsys, monkeypatch):
    from envs.tasks import common, course_cli

    assert course_cli.main(["--course", tiny, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("score", "falls", "targets_reached", "seconds", "mean_speed"):
        assert k in out
    assert out["falls"] == 0 and out["score"] > 0.3 and out["seconds"] == 4.0
    assert [l["leg"] for l in out["legs"]] == ["fwd", "side"]
    assert course_cli.main(["--course", tiny, "--option", "step_y_ratio=5"]) == 2
    assert "step_y_ratio must be a number in (0, 2]" in capsys.readouterr().err
    assert course_cli.main(["--course", tiny, "--physics", "iteration=20"]) == 2
    err = capsys.readouterr().err
    assert "unknown physics option(s) ['iteration']" in err and len(err.strip().splitlines()) == 1
    built, world = [], common.world  # --physics reaches the MuJoCo C model the replay steps

    def recording_world(*args, **kwargs):
        out = world(*args, **kwargs)
        built.append(int(out[0].opt.iterations))
        return out

    monkeypatch.setattr(common, "world", recording_world)
    assert course_cli.main(["--course", tiny, "--physics", "iterations=7", "--json"]) == 0
    assert built and set(built) == {7}
    capsys.readouterr()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"segments": [{"kind": "walk", "seconds": 1}]}))
    r = subprocess.run([sys.executable, "scripts/evaluate.py", "course", "--course", str(bad)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 2 and "kind must be one of" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_the_walking_agent_gets_up_after_a_fall_and_walks_on(tiny):
    """MuJoCo C: the robot is tipped over mid-walk; the agent detects the fall, runs a
    getup, and walks on toward the target."""
    from envs.nao.sim import CSim
    from envs.tasks import common, starts
    from envs.tasks.build import build_layer

    cur, _, options, task = build_layer("configs/curriculum/oll2014.yaml", "Walk_GoToTarget",
                                        task_options={"course": tiny}, scenarios=2)
    info = task.info
    m = common.world(0, 1, False, options.get("physics"))[0]
    sim = CSim(m)
    sim.beam(np.zeros((1, 3)), joint_q=np.asarray(info["stand"])[None])
    L = sim.L
    ps = info["make_agent"](jnp.asarray(cur.registry.defaults, jnp.float32), 0,
                            jnp.zeros(3), jnp.asarray(sim.d.qpos[L.qadr.reshape(-1)]))
    policy = jax.jit(info["policy"])
    cols = starts.Colliders.of(m)
    root, rdof = int(L.root_qadr[0]), int(L.root_dadr[0])
    modes, obs = [], sim.obs
    for i in range(info["cycles"] + 200):
        if i == 60:  # walking: tip it over forward
            import mujoco

            mujoco.mj_kinematics(m, sim.d)
            v = starts.tipping_velocity(cols, sim.d, root, rdof, jnp.asarray(sim.d.qvel),
                                        jnp.float32(0.0), jnp.float32(4.0))
            sim.d.qvel[:] = np.asarray(v)
        cmd, ps = policy(None, obs, ps)
        obs = sim.step(np.asarray(cmd.targets), scale=np.asarray(cmd.scale))
        modes.append(int(ps.mode))
    modes = np.array(modes)
    assert int(ps.falls) >= 1
    seq = [modes[0]] + [b for a, b in zip(modes[:-1], modes[1:]) if a != b]
    assert seq[:5] == [walking.WALK, walking.FALLEN, walking.GETTING_UP, walking.RECOVERING,
                       walking.WALK], seq
    assert modes[-1] == walking.WALK


def test_build_layer_takes_a_built_curriculum(tiny):
    """A run's built curriculum (as train.py resolved it) builds its own layer: that layer's
    task options hold, the budget override reaches that layer only, ``physics`` merges into
    the layer's own physics options, unknown layers fail."""
    from envs.tasks.build import build_layer
    from oll.config import build_curriculum

    with open("configs/curriculum/oll2014.yaml") as f:
        spec = yaml.safe_load(f)
    for layer in spec["layers"]:
        if layer["name"] == "Walk_GoToTarget":
            layer["task_options"] = {"course": tiny, "step_y_ratio": 0.77,
                                     "physics": {"iterations": 6}}
    run = build_curriculum(spec)
    cur, layer, options, task = build_layer(run, "Walk_GoToTarget", scenarios=2)
    assert cur is run and layer.budget.scenarios == 2
    assert run.layers[layer.name].budget.scenarios != 2
    assert options == {"course": tiny, "step_y_ratio": 0.77, "physics": {"iterations": 6}}
    assert task.info["cycles"] > 0
    # --physics merges into the layer's own physics options, the flag's key winning
    _, _, options, _ = build_layer(run, "Walk_GoToTarget", physics="iterations=8,sole_spheres=true")
    assert options["physics"] == {"iterations": 8, "sole_spheres": True}
    _, _, options, _ = build_layer(run, "Walk_GoToTarget", physics="ls_iterations=10")
    assert options["physics"] == {"iterations": 6, "ls_iterations": 10}
    _, _, options, _ = build_layer(run, "Walk_GoToTarget", physics="iterations=9",
                                   task_options={"physics": {"iterations": 7, "ls_iterations": 3}})
    assert options["physics"] == {"iterations": 9, "ls_iterations": 3}
    with pytest.raises(SystemExit, match="unknown layer 'Nope'"):
        build_layer(run, "Nope")


@pytest.mark.slow
def test_walk_mjx_and_c_replay_agree(tiny):
    """The same legs, noise-free starts: the MJX task's scores and the C replay's (2-core CPU,
    2026-12-16: score 0.762 / 0.760, distance to targets 0.870 / 0.865 m, no falls)."""
    from envs.tasks.build import build_layer
    from envs.tasks.course_cli import evaluate_course

    cur, _, _, task = build_layer("configs/curriculum/oll2014.yaml", "Walk_GoToTarget",
                                  task_options={"course": tiny, "heading_noise_deg": 0.0,
                                                "xy_noise": 0.0}, scenarios=2)
    f, m = jax.jit(task.evaluate)(jnp.asarray(cur.registry.defaults, jnp.float32),
                                  jax.random.PRNGKey(0))
    c = evaluate_course(tiny)
    print("mjx", float(f), {k: float(v) for k, v in m.items()}, "| c", c)
    assert float(m["falls"]) == c["falls"] == 0
    assert float(f) == pytest.approx(c["score"], abs=0.1)
    assert float(m["distance_to_targets"]) == pytest.approx(c["distance_to_targets"], abs=0.1)


@pytest.mark.slow  # ~25 s CLI compile
def test_walk_cli_reads_a_runs_registry_names(tmp_path):
    """``evaluate.py walk --params`` takes a run's parameter file (registry names: the walk
    block of ``--set`` is applied, other blocks skipped); unknown plain names still fail."""
    p = tmp_path / "all.txt"
    p.write_text("getup_front.p0\t1.0\nwalk_goto.max_step_size_x\t60.0\n"
                 "walk_sprint.phase_length\t0.2\n")
    r = subprocess.run([sys.executable, "scripts/evaluate.py", "walk", "--params", str(p),
                        "--seconds", "0.4", "--settle", "0.2", "--json"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout)["falls"] == 0
    p.write_text("max_step_sise_x\t60.0\n")
    r = subprocess.run([sys.executable, "scripts/evaluate.py", "walk", "--params", str(p),
                        "--seconds", "0.4", "--json"], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 2 and "max_step_size_x" in r.stderr


@pytest.mark.slow  # two compiles of the walk rollout, ~1 min on 2 cores
def test_one_trial_is_the_tasks_own(tiny):
    """``task.info["trial"]`` (one leg from one key's start, for matched replays such as
    results/walk_runs/mjx_vs_c_heldout.py) gives the very scores the task averages."""
    from envs.tasks import common
    from envs.tasks.build import build_layer

    cur, _, _, task = build_layer("configs/curriculum/oll2014.yaml", "Walk_GoToTarget",
                                  task_options={"course": tiny}, scenarios=2)
    theta = jnp.asarray(cur.registry.defaults, jnp.float32)
    key = jax.random.PRNGKey(3)
    f, _ = jax.jit(task.evaluate)(theta, key)
    k_legs, k_run = jax.random.split(key)
    legs = task.info["scenario_legs"](k_legs)
    scores, met = jax.jit(jax.vmap(task.info["trial"], in_axes=(None, 0, 0, None)))(
        theta, legs, common.scenario_keys(k_run, 2), jnp.asarray(True))
    assert set(met) >= {"score", "falls", "distance_to_targets"}
    assert float(f) == pytest.approx(float(jnp.mean(scores)) * 2, abs=1e-5)

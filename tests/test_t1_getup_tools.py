"""The T1 getup study tools of results/t1_getups_gpu (anatomy in MuJoCo C, balance feedback
after the skill, the step-size probe, the stand's gains, the ramp into it, upright against
standing): their one-line errors, the anatomy summary, and one
small run through the C replay."""
import importlib.util
import json
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOOLS = os.path.join(ROOT, "results", "t1_getups_gpu")


def _tool(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(TOOLS, f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_tools_refuse_bad_arguments_in_one_line():
    with pytest.raises(SystemExit, match="--gains '1,a'"):
        _tool("balance_c").main(["p.txt", "--gains", "1,a"])
    with pytest.raises(SystemExit, match="need ka,kr"):
        _tool("balance_c").main(["p.txt", "--gains", "1"])
    with pytest.raises(SystemExit, match="--samples"):
        _tool("step_size").main(["p.txt", "--samples", "0"])
    with pytest.raises(SystemExit, match="--sigmas"):
        _tool("step_size").main(["p.txt", "--sigmas", "0.1,0"])
    with pytest.raises(SystemExit, match="--ramps"):
        _tool("ramp_c").main(["p.txt", "--ramps", "0.5", "-1"])
    with pytest.raises(SystemExit, match="--population >= 2"):
        _tool("stand_gains_c").main(["p.txt", "--population", "1"])
    with pytest.raises(SystemExit, match="--crouch"):
        _tool("upright_c").main(["p.txt", "--crouch", "40"])


def test_the_ramp_starts_at_the_measured_pose_and_ends_at_the_tasks_stand(t1):
    import numpy as np

    from envs.booster.model import build_model
    from envs.booster.sim import CSim
    from envs.booster.tasks import common

    sim = CSim(build_model("T1"), "T1")
    sim.reset()
    sim.d.qpos[sim.J.qadr] += 0.1  # away from the stand
    gains = (20.0, 1.0, 0.05)
    stand = np.asarray(common.after_skill_command_c(sim, *gains).q)
    ramp = _tool("ramp_c").RampIntoStand(0.1, gains)  # 5 cycles
    q = [np.asarray(ramp(sim).q) for _ in range(7)]
    np.testing.assert_allclose(q[0], sim.q)  # the pose of its first call, the skill's end
    np.testing.assert_allclose(q[2], 0.6 * sim.q + 0.4 * stand)
    np.testing.assert_allclose(q[5], stand)
    np.testing.assert_allclose(q[6], stand)
    jump = _tool("ramp_c").RampIntoStand(0.0, gains)  # 0: the task's own jump
    np.testing.assert_allclose(np.asarray(jump(sim).q), stand)


def test_upright_c_counts_standing_within_upright(t1, capsys):
    assert _tool("upright_c").main([
        os.path.join(TOOLS, "t1_getup_back_sc", "params", "T1_GetUp_Back.g90.best.txt"),
        "--scenarios", "2", "--crouch", "20"]) == 0
    rows = [json.loads(ln) for ln in capsys.readouterr().out.splitlines()]
    assert [r["seed"] for r in rows] == [20261215, 20261216]
    for r in rows:
        assert 0 <= r["standing_at_end"] <= r["upright_at_end"] <= r["of"] == 2
        assert r["standing_min_z"] == pytest.approx(0.566, abs=1e-3)
    from envs.booster.tasks import replay
    assert replay.anatomy.__name__ == "anatomy"  # the tool put it back


def test_the_anatomy_summary_counts_rising_and_toppling():
    rows = [{"first_standing": None, "skill_end": 2.0, "lost": None, "tilt_when_lost": None,
             "longest_standing": 0.0, "standing_at_end": False},
            {"first_standing": 2.0, "skill_end": 2.0, "lost": 2.5, "tilt_when_lost": 0.5,
             "longest_standing": 0.5, "standing_at_end": False},
            {"first_standing": 2.02, "skill_end": 2.0, "lost": 2.32, "tilt_when_lost": -0.5,
             "longest_standing": 0.3, "standing_at_end": False},
            {"first_standing": 1.98, "skill_end": 2.0, "lost": None, "tilt_when_lost": None,
             "longest_standing": 4.0, "standing_at_end": True}]
    s = _tool("anatomy_c").summary(rows)
    assert (s["never_standing"], s["stood_then_fell_forward"], s["stood_then_fell_backward"],
            s["standing_at_end"]) == (1, 1, 1, 1)
    assert s["first_standing_s"] == [1.98, 2.0, 2.02] and s["skill_end_s"] == [2.0]
    assert s["standing_before_fall_s"] == [0.3, 0.5]


def test_anatomy_c_traces_the_task_trials_in_c(t1, capsys):
    assert _tool("anatomy_c").main(["library", "--scenarios", "2"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["trials"]) == 2
    assert (out["never_standing"] + out["stood_then_fell_forward"]
            + out["stood_then_fell_backward"] + out["standing_at_end"]) == 2
    assert -6.0 <= out["fitness_c"] <= 0.0


@pytest.mark.slow  # 30 s: six C generations and three compiles
def test_search_c_resumes_to_the_same_search_and_refuses_another(t1, tmp_path, capsys):
    """search_c.py: 2 generations, then a 3rd resumed from its checkpoint, give the metrics
    and files of 3 in one go; another configuration on that folder is refused, one line."""
    init = os.path.join(TOOLS, "t1_getup_back_sc", "params", "T1_GetUp_Back.g90.best.txt")
    small = ["--init", init, "--population", "4", "--scenarios", "1", "--processes", "1"]
    tool = _tool("search_c")
    assert tool.main([str(tmp_path / "once"), "--generations", "3", *small]) == 0
    assert tool.main([str(tmp_path / "twice"), "--generations", "2", *small]) == 0
    assert tool.main([str(tmp_path / "twice"), "--generations", "3", *small]) == 0
    assert "resumed at generation 2" in capsys.readouterr().out

    def rows(run):
        with open(tmp_path / run / "metrics.jsonl") as f:
            return [{k: v for k, v in json.loads(ln).items() if k != "seconds"} for ln in f]

    assert rows("once") == rows("twice") and len(rows("once")) == 3
    for name in ("T1_GetUp_Back.mean.txt", "T1_GetUp_Back.best.txt"):
        assert ((tmp_path / "once" / "params" / name).read_text()
                == (tmp_path / "twice" / "params" / name).read_text())
    from oll.checkpoint import CheckpointError

    with pytest.raises(CheckpointError, match="belongs to another run: std_init"):
        tool.main([str(tmp_path / "twice"), "--generations", "4", *small, "--std-init", "0.2"])

"""Leottau et al.'s study (../shared/papers/002) on the dribble layer: the indices of the
dribble measurement on constructed trajectories, the variants' masks and their paradigm
labels, the fresh start of the scratch variant, time-to-threshold arithmetic, and the
trade-off written from a study folder (analytic benchmark fast; the dribble itself slow)."""
import json
import math
import os

import numpy as np
import pytest

from envs.rollout import CYCLE
from envs.tasks import measure
from oll.curriculum import Curriculum, CurriculumError
from oll.runner import apply_seeds
from oll.study import StudyError, run_study
from oll.tradeoff import analyse, check_spec, time_to_threshold, write_tradeoff

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OLL2014 = os.path.join(ROOT, "configs/curriculum/oll2014.yaml")
SYNTH = os.path.join(ROOT, "configs/curriculum/synthetic.yaml")
LAYER = "Walk_PositionToDribble"
GOAL = (15.0, 0.0)
VARIANTS = ("leottau_sll", "leottau_pcll", "leottau_cll", "leottau_scratch")


def trajectory(T=101, speed=0.5 * measure.DRIBBLE_SPEED_MAX, far=0, turned=0, off_line=0):
    """Ball rolling along +x toward the goal at ``speed``, the robot 0.2 m behind it facing
    it; in the first ``far`` cycles of the window the robot is 1 m behind (rho > 0.5 m),
    in the next ``turned`` it faces 30 degrees off (gamma), in the next ``off_line`` it
    stands 0.1 m to the side of the ball-goal line (phi = 26.6 degrees)."""
    x = speed * CYCLE * np.arange(T)
    ball = np.stack([x, np.zeros(T)], -1)
    pose = np.stack([x - 0.2, np.zeros(T), np.zeros(T)], -1)
    w = np.arange(T) - 1  # cycle index within the window (start = 1)
    pose[(w >= 0) & (w < far), 0] -= 0.8
    pose[(w >= far) & (w < far + turned), 2] = math.radians(30)
    sel = (w >= far + turned) & (w < far + turned + off_line)
    pose[sel, 1] = 0.1
    pose[sel, 2] = np.arctan2(-0.1, 0.2)  # still facing the ball: gamma = 0, phi off
    return {"ball": ball.astype(np.float32), "pose": pose.astype(np.float32)}


def test_indices_of_a_constructed_dribble():
    m = {k: float(v) for k, v in measure.dribble(trajectory(), GOAL, 1).items()}
    assert m["speed_forward"] == pytest.approx(0.5 * measure.DRIBBLE_SPEED_MAX, rel=1e-4)
    assert m["pct_speed_max"] == pytest.approx(50.0, abs=1e-2)
    assert m["pct_fault"] == 0.0
    assert m["leottau_F"] == pytest.approx(25.0, abs=1e-2)  # (100 - 50 + 0) / 2
    assert m["ball_to_goal"] == pytest.approx(0.5 * measure.DRIBBLE_SPEED_MAX * 100 * CYCLE,
                                              rel=1e-4)
    # 100 window cycles: 10 far + 10 turned + 10 off the line = 30 % in the fault state
    m = {k: float(v) for k, v in measure.dribble(trajectory(far=10, turned=10, off_line=10),
                                                 GOAL, 1).items()}
    assert m["pct_fault"] == pytest.approx(30.0, abs=1e-3)
    assert m["leottau_F"] == pytest.approx(40.0, abs=1e-2)  # (100 - 50 + 30) / 2
    # faster than S_Fmax is 100 %; a ball pushed away from the goal is 0 %
    fast = measure.dribble(trajectory(speed=2 * measure.DRIBBLE_SPEED_MAX), GOAL, 1)
    assert float(fast["pct_speed_max"]) == 100.0 and float(fast["leottau_F"]) == 0.0
    back = measure.dribble(trajectory(speed=-0.1), GOAL, 1)
    assert float(back["pct_speed_max"]) == 0.0 and float(back["speed_forward"]) < 0
    assert float(measure.leottau_fitness(100.0, 100.0)) == 50.0


def test_fault_state_thresholds_are_the_papers():
    pose = np.array([[0.0, 0.0, 0.0]] * 3, np.float32)
    ball = np.array([[0.49, 0.0], [0.51, 0.0], [0.3, 0.3 * math.tan(math.radians(16))]],
                    np.float32)
    fault = np.asarray(measure.fault_state(pose, ball, (15.0, 0.0)))
    assert fault.tolist() == [False, True, True]  # rho 0.49 / 0.51 m; a 16-degree bearing


def _dribble(variant):
    return Curriculum.from_yaml(OLL2014, variant=variant)


def test_variants_masks_are_the_intended_paradigms():
    c = {v: _dribble(v) for v in VARIANTS}
    info = {v: c[v].info[LAYER] for v in VARIANTS}
    reg = c["leottau_sll"].registry
    goto = set(c["leottau_sll"].info["Walk_GoToTarget"].H.tolist())
    new = set(reg.indices("walk_dribble").tolist())
    H = {v: set(info[v].H.tolist()) for v in VARIANTS}
    assert H["leottau_sll"] == new and info["leottau_sll"].paradigms == ["SLL"]
    assert new < H["leottau_pcll"] and goto & H["leottau_pcll"] < goto  # part of walk_goto
    assert len(H["leottau_pcll"] - new) == 4
    assert "PCLL" in info["leottau_pcll"].paradigms
    assert not {"SLL", "CLL"} & set(info["leottau_pcll"].paradigms)
    assert H["leottau_cll"] == new | goto and "CLL" in info["leottau_cll"].paradigms
    assert "PCLL" not in info["leottau_cll"].paradigms
    # scratch: CLL's mask (so its label by the masks alone is CLL's), but no transfer
    assert H["leottau_scratch"] == H["leottau_cll"]
    assert info["leottau_scratch"].paradigms == info["leottau_cll"].paradigms
    assert info["leottau_scratch"].seeds_from == [] and info["leottau_cll"].seeds_from
    assert set(reg.indices(list(c["leottau_scratch"].layers[LAYER].fresh)).tolist()) == \
        H["leottau_scratch"]
    # the default layer is the SLL variant, and the study's variants are distinct searches
    assert c["leottau_sll"].fingerprint() == Curriculum.from_yaml(OLL2014).fingerprint()
    assert len({c[v].fingerprint() for v in VARIANTS}) == 4


def test_scratch_starts_from_the_defaults_the_others_from_the_store():
    c = {v: _dribble(v) for v in ("leottau_sll", "leottau_cll", "leottau_scratch")}
    reg = c["leottau_sll"].registry
    store = np.array(reg.defaults, np.float64)
    goto, drib = reg.block_slice("walk_goto"), reg.block_slice("walk_dribble")
    store[goto] = np.clip(store[goto] + 0.1 * reg.scales[goto], reg.lower[goto],
                          reg.upper[goto])  # a "learned" walk_goto
    for v in ("leottau_sll", "leottau_cll"):  # seeded: walk_dribble = the learned walk_goto
        base = apply_seeds(c[v], LAYER, store)
        assert np.allclose(base[drib], store[goto]) and np.array_equal(base[goto], store[goto])
    base = apply_seeds(c["leottau_scratch"], LAYER, store)
    H = c["leottau_scratch"].info[LAYER].H
    assert np.array_equal(base[H], np.asarray(reg.defaults)[H])
    assert not np.allclose(base[goto], store[goto])


def test_fresh_must_be_searched_by_the_layer():
    spec = {"name": "t", "blocks": {"a": {"size": 2}, "b": {"size": 2}},
            "layers": [{"name": "A", "task": "x", "open": ["a"], "generations": 1,
                        "population": 2},
                       {"name": "B", "task": "x", "open": ["b"], "uses": ["A"],
                        "fresh": ["a"], "generations": 1, "population": 2}]}
    with pytest.raises(CurriculumError, match="fresh a.p0 is not searched"):
        Curriculum.from_dict(spec)
    spec["layers"][1]["reopen"] = ["a"]
    cur = Curriculum.from_dict(spec)
    theta = np.array([0.5, -0.5, 0.2, 0.3])
    assert apply_seeds(cur, "B", theta).tolist() == [0.0, 0.0, 0.2, 0.3]


def test_time_to_threshold_arithmetic():
    assert time_to_threshold([50, 40, 30, 27, 20], 27) == 4  # at or below
    assert time_to_threshold([50, 40], 27) is None
    assert time_to_threshold([20, 40], 27) == 1
    assert time_to_threshold([0.1, 0.5, 0.9], 0.5, lower_is_better=False) == 2
    runs, hist = {}, {}
    curves = {("a", 0): [40, 30, 20], ("a", 1): [40, 26, 25], ("b", 0): [30, 29, 28],
              ("b", 1): [35, 25, 24]}
    for (v, s), c in curves.items():
        hist[f"{v}/s{s}"] = [{"task/leottau_F": x} for x in c]
        runs[f"{v}/s{s}"] = {"population": 4, "heldout_metrics": {
            "leottau_F": c[-1], "pct_speed_max": 50.0, "pct_fault": 10.0 * s}}
    results = {"layer": "L", "seeds": [0, 1], "generations": 3, "runs": runs,
               "variants": {"a": {"dim": 3}, "b": {"dim": 5}}}
    t = analyse(results, hist, threshold=27)
    a, b = t["variants"]["a"], t["variants"]["b"]
    assert a["time_to_threshold"]["values"] == [12, 8] and a["reached"] == 2
    # b/s0 never reaches 27: censored at the whole budget (3 x 4 evaluations)
    assert b["time_to_threshold"]["values"] == [12, 8] and b["reached"] == 1
    # mean curves: a (40, 28, 22.5) reaches 27 at generation 3, b (32.5, 27, 26) at 2
    assert a["mean_curve_time"] == 12 and b["mean_curve_time"] == 8
    assert a["leottau_F"]["mean"] == pytest.approx(22.5)
    assert a["pct_fault"]["values"] == [0.0, 10.0]
    auto = analyse(results, hist, threshold="auto")  # the worst variant's best mean value
    assert auto["threshold"] == pytest.approx(26.0)
    with pytest.raises(StudyError, match="no 'task/speed'"):
        analyse(results, hist, metric="speed")
    assert check_spec(None) is None and check_spec({})["threshold"] == 27.0
    with pytest.raises(StudyError, match="threshold"):
        check_spec({"threshold": "high"})
    with pytest.raises(StudyError, match="unknown"):
        check_spec({"treshold": 3})


def test_tradeoff_of_a_study_folder(tmp_path):
    """End to end on the analytic benchmark: a study, its held-out metrics, the trade-off."""
    cur = {v: Curriculum.from_yaml(SYNTH, variant=v) for v in ("seam", "sll", "cll")}
    d = str(tmp_path / "study")  # on the registry's defaults (no ancestors: fast)
    st = run_study(cur, "Joint", [0, 1], d, generations=8)
    held = st.runs["seam/s0"]["heldout_metrics"]
    assert held["error"] == pytest.approx(-st.runs["seam/s0"]["heldout_mean"], rel=1e-5)
    t = write_tradeoff(d, metric="error", threshold="auto", indices=["error"],
                       paradigms={v: c.info["Joint"].paradigms for v, c in cur.items()})
    for f in ("tradeoff.json", "tradeoff.md", "curves/tradeoff.png", "curves/error.png"):
        assert os.path.getsize(os.path.join(d, f)) > 0
    with open(os.path.join(d, "tradeoff.json")) as f:
        assert json.load(f)["threshold"] == t["threshold"]
    rows = st.history["cll/s1"]
    g = time_to_threshold([r["task/error"] for r in rows], t["threshold"])
    got = t["variants"]["cll"]["time_to_threshold"]["values"][1]
    assert got == (8 * 16 if g is None else g * 16)
    assert t["variants"]["sll"]["paradigms"] == ["SLL"]
    with open(os.path.join(d, "tradeoff.md")) as f:
        assert "| seam |" in f.read()
    # a folder cut short: from metrics.jsonl alone, the last generation's population means
    p = write_tradeoff(d, metric="error", threshold=t["threshold"], indices=["error"],
                       partial=True)
    assert p["variants"]["cll"]["time_to_threshold"] == t["variants"]["cll"]["time_to_threshold"]
    assert p["variants"]["sll"]["error"]["values"][0] == pytest.approx(
        st.history["sll/s0"][-1]["task/error"])
    assert p["final"].startswith("last generation")


@pytest.mark.slow
def test_dribble_study_end_to_end(tmp_path):
    """The four variants on the MJX dribble at a tiny budget: metrics, trade-off files."""
    import yaml

    from oll.config import build_curriculum
    from oll.tasks import set_task_packages

    set_task_packages(["envs.tasks"])
    with open(OLL2014) as f:
        spec = yaml.safe_load(f)
    curs = {v: build_curriculum(spec, {"generations": 2, "population": 2, "scenarios": 1},
                                {"seconds": 1.0}, v) for v in VARIANTS}
    d = str(tmp_path / "leottau")
    st = run_study(curs, LAYER, [0, 1], d, checkpoint_every=1)
    t = write_tradeoff(d, threshold="auto")
    for v in VARIANTS:
        r = t["variants"][v]
        assert 0 <= r["leottau_F"]["mean"] <= 100 and r["time_to_threshold"]["n"] == 2
        assert np.isfinite(st.history[f"{v}/s0"][-1]["task/pct_fault"])
    assert t["variants"]["leottau_cll"]["dim"] == 53

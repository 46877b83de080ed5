"""Automatic seam selection (oll.seams): sensitivities find the analytic domain's true seam,
the race picks it, a finished selection is read back, and bad settings are refused."""
import json
import os

import numpy as np
import pytest

from oll import seams
from oll.curriculum import Curriculum, CurriculumError
from oll.synthetic import target

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEAM = {f"{b}.p{i}" for b in "ab" for i in range(3)}  # the joint task's moved coordinates


def synthetic(variant="cll", joint_gens=10):
    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    spec = dict(cur.spec)
    spec["layers"] = [dict(l, generations=joint_gens) if l["name"] == "Joint" else dict(l)
                      for l in spec["layers"]]
    return Curriculum.from_dict(spec, variant=variant)


def learned_store(cur):
    """The store after perfectly learned sub-behaviours: a and b at their own optima."""
    reg = cur.registry
    theta = reg.defaults.copy()
    theta[reg.block_slice("a")] = target(24, 1)
    theta[reg.block_slice("b")] = target(24, 2)
    return theta


def test_pool_is_the_declared_reopen_or_the_used_layers_parameters():
    cur = synthetic("cll")
    names = [cur.registry.names[i] for i in seams.reopen_pool(cur, "Joint")]
    assert len(names) == 48 and set(names) >= SEAM
    sll = synthetic("sll")  # reopens nothing: the pool is what Sub_A and Sub_B learned
    assert [sll.registry.names[i] for i in seams.reopen_pool(sll, "Joint")] == names
    with pytest.raises(CurriculumError, match="nothing to choose a seam from"):
        seams.reopen_pool(sll, "Sub_A")


def test_sensitivity_finds_exactly_the_seam_coordinates():
    cur = synthetic("cll")
    pool = seams.reopen_pool(cur, "Joint")
    sens = seams.sensitivity(cur, "Joint", learned_store(cur), pool, delta=1.0, repeats=2)
    names = [cur.registry.names[i] for i in pool]
    positive = {n for n, g in zip(names, sens["gain"]) if g > 0}
    assert positive == SEAM
    assert sens["evaluations"] == (2 * 48 + 1) * 2
    masks = seams.candidate_masks(names, sens["gain"], sizes=(1, 2, 4, 8))
    assert set(masks["positive"]) == SEAM and len(masks["top8"]) == 8
    assert set(masks["top4"]) < SEAM


def test_ties_go_to_the_smaller_mask():
    masks = {"big": list("abcdefgh"), "small": list("abc"), "worse": list("a")}
    race = {"big": {"heldout_mean": -0.030}, "small": {"heldout_mean": -0.031},
            "worse": {"heldout_mean": -5.0}}
    assert seams.pick_winner(race, masks, tolerance=0.01) == "small"
    assert seams.pick_winner(race, masks, tolerance=0.0) == "big"


def test_select_seam_races_and_records_its_choice(tmp_path, monkeypatch):
    cur = synthetic("cll", joint_gens=80)
    theta = learned_store(cur)
    choice = seams.select_seam(cur, "Joint", theta, str(tmp_path), sizes=(2, 8), repeats=2)
    assert set(choice.candidates) == {"positive", "top2", "top8"}
    assert set(choice.reopen) == SEAM and choice.winner == "positive"
    # the race: 3 candidates x a quarter of the layer's 80 generations x 16
    assert choice.evaluations == {"sensitivity": 97 * 2, "race": 3 * 20 * 16}
    record = json.loads((tmp_path / "selection.json").read_text())
    assert record["reopen"] == choice.reopen and record["race"] == choice.race
    # done once: asked again, the record is returned without racing
    monkeypatch.setattr("oll.study.run_study", lambda *a, **k: pytest.fail("raced again"))
    assert seams.select_seam(cur, "Joint", theta, str(tmp_path), sizes=(2, 8)) == choice
    with pytest.raises(CurriculumError, match="another layer, pool or store"):
        seams.select_seam(cur, "Joint", theta + 0.1, str(tmp_path))
    assert json.loads((tmp_path / "selection.json").read_text()) == record
    chosen = seams.with_reopen(cur, "Joint", choice.reopen)
    assert {chosen.registry.names[i] for i in chosen.info["Joint"].H} == SEAM | {
        "seam.p0", "seam.p1"}
    assert "CILB" in chosen.info["Joint"].paradigms and "PCLL" in chosen.info["Joint"].paradigms


@pytest.mark.parametrize("field, value, message", [
    ("seam", "manual", "seam must be 'auto'"),
    ("seam_options", {"size": [1]}, "seam_options must be a mapping of"),
])
def test_bad_seam_settings_are_refused(field, value, message):
    spec = dict(synthetic().spec)
    spec["layers"] = [dict(l, **{"seam": "auto", field: value}) if l["name"] == "Joint"
                      else l for l in spec["layers"]]
    with pytest.raises(CurriculumError, match=message):
        Curriculum.from_dict(spec)


def test_seam_auto_in_a_run_chooses_once_and_resumes_bit_identical(tmp_path):
    from oll.runner import run_curriculum

    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"),
                               variant="auto")
    spec = dict(cur.spec)
    spec["layers"] = [dict(l, generations=g, population=8, scenarios=1,
                           **({"seam_options": {"sizes": [4], "repeats": 1}}
                              if l["name"] == "Joint" else {}))
                      for l, g in zip(spec["layers"], (8, 8, 8))]
    cur = Curriculum.from_dict(spec)

    def run(d, **kw):
        return run_curriculum(cur, str(d), seed=1, checkpoint_every=4, progress=False,
                              tensorboard=False, **kw)

    full = run(tmp_path / "full")
    choice = json.loads((tmp_path / "full/seams/Joint/selection.json").read_text())
    assert set(choice["candidates"]) <= {"positive", "top4"}
    learned = (tmp_path / "full/params/Joint.txt").read_text()
    assert all(name in learned for name in choice["reopen"])
    run(tmp_path / "part", stop_after_generations=18)  # inside Joint, after the selection
    assert (tmp_path / "part/seams/Joint/selection.json").exists()
    part = run(tmp_path / "part")
    assert np.array_equal(part.theta, full.theta)
    assert part.completed == full.completed == ["Sub_A", "Sub_B", "Joint"]


def test_a_study_resolves_seam_auto_and_keeps_the_providers_blocks(tmp_path):
    from oll.params import ParamBlock
    from oll.study import run_study

    spec = dict(synthetic("auto", joint_gens=8).spec)
    spec["layers"] = [dict(l, seam_options={"sizes": [2], "repeats": 1})
                      if l["name"] == "Joint" else l for l in spec["layers"]]
    real = ParamBlock.uniform("seam", 2, default=0.25, lower=-3, upper=3, scale=0.5)
    cur = Curriculum.from_dict(spec, blocks={"seam": real})  # a provider's block
    chosen = seams.with_reopen(cur, "Joint", ["a.p0"])
    assert chosen.registry.defaults[chosen.registry.index("seam.p0")] == 0.25
    res = run_study({"auto": cur}, "Joint", [0], str(tmp_path), init_theta=learned_store(cur),
                    generations=2, checkpoint_every=2)
    choice = json.loads((tmp_path / "seams/auto/selection.json").read_text())
    assert res.runs["auto/s0"]["dim"] == 2 + len(choice["reopen"])

"""Learner studies (oll.learner_study): Cherubini's budget rule, equal budgets enforced,
the study's files and table, and one-line errors for a bad study file."""
import json
import os
from pathlib import Path

import pytest

from oll.config import build_curriculum
from oll.learner_study import budgeted, cherubini_budgets, evaluations, load_spec, run_learner_study
from oll.study import StudyError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def curriculum(name, population=8):
    import yaml

    with open(os.path.join(ROOT, "configs", "curriculum", f"{name}.yaml")) as f:
        return build_curriculum(yaml.safe_load(f), {"population": population, "scenarios": 1})


def test_cherubini_budgets_give_ten_evaluations_per_parameter_and_equal_totals():
    s = cherubini_budgets({"layered": curriculum("synthetic"),
                           "at_once": curriculum("synthetic_at_once")}, per_parameter=10)
    gens = {n: l.budget.generations for n, l in s["layered"].layers.items()}
    # Sub_A, Sub_B: 24 parameters -> 240 evaluations = 30 x 8; Joint: 2 + 6 reopened -> 80
    assert gens == {"Sub_A": 30, "Sub_B": 30, "Joint": 10}
    assert evaluations(s["layered"]) == evaluations(s["at_once"]) == 560
    assert s["at_once"].layers["All"].budget.generations == 70


def test_structures_of_unequal_budgets_are_refused(tmp_path):
    with pytest.raises(StudyError, match="equal budgets in evaluations"):
        run_learner_study({"layered": curriculum("synthetic"),
                           "at_once": budgeted(curriculum("synthetic_at_once"), {"All": 10})},
                          {"cma_es": {"strategy": "CMA_ES"}}, [0], str(tmp_path))


def test_study_runs_every_learner_on_both_structures_and_resumes(tmp_path, monkeypatch):
    s = cherubini_budgets({"layered": curriculum("synthetic"),
                           "at_once": curriculum("synthetic_at_once")}, per_parameter=2)
    learners = {"nelder_mead": {"strategy": "NelderMead"}}
    res = run_learner_study(s, learners, [0], str(tmp_path))
    assert set(res["runs"]) == {f"{a}/{b}/s0" for a in ("layered", "at_once")
                                for b in learners}
    assert {r["evaluations"] for r in res["runs"].values()} == {evaluations(s["layered"])}
    row = res["table"]["nelder_mead"]
    assert row["gain_percent"] == pytest.approx(
        100 * (row["layered"]["mean"] - row["at_once"]["mean"]) / abs(row["at_once"]["mean"]))
    assert json.loads((tmp_path / "results.json").read_text())["table"] == res["table"]
    assert "| nelder_mead |" in (tmp_path / "study.md").read_text()
    assert (tmp_path / "curves" / "learners.png").stat().st_size > 0
    # every run folder is finished: asked again, nothing is trained again
    import oll.optimize

    monkeypatch.setattr(oll.optimize.LayerOptimizer, "run",
                        lambda *a, **k: pytest.fail("trained again"))
    again = run_learner_study(s, learners, [0], str(tmp_path))
    assert again["table"] == res["table"]


def test_bad_study_files_name_the_problem(tmp_path):
    (tmp_path / "studies").mkdir()
    (tmp_path / "studies" / "x.yaml").write_text("structures: {a: synthetic}\nlearner: [y]\n")
    with pytest.raises(StudyError, match=r"x.yaml: unknown key\(s\) \['learner'\]"):
        load_spec(str(tmp_path), "x")
    with pytest.raises(StudyError, match="no study 'nope'"):
        load_spec(str(tmp_path), "nope")
    (tmp_path / "studies" / "x.yaml").write_text(
        "structures: {a: synthetic}\nlearners: [nope]\nseeds: [0]\n")
    (tmp_path / "curriculum").mkdir()
    (tmp_path / "curriculum" / "synthetic.yaml").write_text(
        Path(ROOT, "configs/curriculum/synthetic.yaml").read_text())
    with pytest.raises(StudyError, match="learner 'nope'"):
        load_spec(str(tmp_path), "x")


@pytest.mark.parametrize("name, total", [("cherubini_synthetic", 560),
                                         ("cherubini_attack", 704)])
def test_the_shipped_studies_load_with_equal_budgets(name, total):
    spec = load_spec(os.path.join(ROOT, "configs"), name)
    assert set(spec["learners"]) == {"simple_ga", "nelder_mead", "policy_gradient", "cma_es"}
    assert evaluations(spec["structures"]["layered"]) == \
        evaluations(spec["structures"]["at_once"]) == total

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


def _runs(results):
    """The per-run results (held-out fitness, best so far, evaluations) as JSON values."""
    return json.loads(json.dumps(results["runs"]))


def test_batched_study_runs_the_same_searches_as_one_by_one(tmp_path):
    """Every layer's learners and seeds in one program, each run on its own store, ends
    where the one-by-one runs end: the analytic domain is bit-identical merged or not."""
    s = cherubini_budgets({"layered": curriculum("synthetic", population=4),
                           "at_once": curriculum("synthetic_at_once", population=4)},
                          per_parameter=1)
    learners = {"cma_es": {"strategy": "CMA_ES"}, "nelder_mead": {"strategy": "NelderMead"}}
    one = run_learner_study(s, learners, [0, 1], str(tmp_path / "one"))
    for merge in (False, True):
        batched = run_learner_study(s, learners, [0, 1], str(tmp_path / f"batched{merge}"),
                                    batched=True, merge_evaluations=merge)
        assert _runs(batched) == _runs(one), merge
        assert batched["table"] == one["table"]
    # one study folder per structure and layer, with every learner and seed in it
    layers = sorted(p.name for p in (tmp_path / "batchedTrue" / "layered").iterdir())
    assert layers == ["Joint", "Sub_A", "Sub_B"]
    study = json.loads((tmp_path / "batchedTrue" / "layered" / "Joint" / "results.json")
                       .read_text())
    assert set(study["runs"]) == {f"{a}/s{b}" for a in learners for b in (0, 1)}


def test_batched_study_stops_at_its_deadline_and_resumes(tmp_path):
    from oll.deadline import Deadline

    s = cherubini_budgets({"layered": curriculum("synthetic", population=4),
                           "at_once": curriculum("synthetic_at_once", population=4)},
                          per_parameter=1)
    learners = {"cma_es": {"strategy": "CMA_ES"}}

    class Expired(Deadline):  # allows the first epoch of each call, then expires
        def __init__(self):
            super().__init__(None)
            self.calls = 0

        def expired(self):
            self.calls += 1
            self.reason = "time limit" if self.calls > 1 else None
            return self.calls > 1

    full = run_learner_study(s, learners, [0], str(tmp_path / "full"), batched=True)
    stops = 0
    while (res := run_learner_study(s, learners, [0], str(tmp_path / "cut"), batched=True,
                                    checkpoint_every=4, deadline=Expired())) is None:
        stops += 1
        assert stops < 200
    assert stops > 3
    assert _runs(res) == _runs(full)


def test_stores_per_run_are_checked(tmp_path):
    from oll.study import run_study

    cur = curriculum("synthetic", population=4)
    theta = cur.registry.defaults
    with pytest.raises(StudyError, match=r"stores\['a'\]: seeds \[0\] differ from \[0, 1\]"):
        run_study({"a": cur}, "Sub_A", [0, 1], str(tmp_path / "x"), stores={"a": {0: theta}})
    with pytest.raises(StudyError, match="init_theta .* or stores"):
        run_study({"a": cur}, "Sub_A", [0], str(tmp_path / "y"), init_theta=theta,
                  stores={"a": {0: theta}})
    with pytest.raises(StudyError, match="variants"):
        run_study({"a": cur}, "Sub_A", [0], str(tmp_path / "z"), stores={"b": {0: theta}})


def test_cli_runs_batched_stops_at_its_time_limit_and_resumes(tmp_path, capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("learner_study_cli",
                                                  os.path.join(ROOT, "scripts", "learner_study.py"))
    cli = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli)
    args = ["cherubini_synthetic", "--seeds", "0", "--batched", "--run-dir",
            str(tmp_path / "runs"), "--out", str(tmp_path / "out"), "--checkpoint-every", "5"]
    assert cli.main(args + ["--time-limit-s", "1e-6"]) is None  # one epoch, then the limit
    assert "stopped (time limit)" in capsys.readouterr().out
    assert not (tmp_path / "out").exists()
    assert cli.main(args + ["--defer-heldout"]) is None  # Sub_A and All trained, not evaluated
    assert "without --defer-heldout evaluates" in capsys.readouterr().out
    assert not (tmp_path / "runs" / "layered" / "Sub_A" / "results.json").exists()
    res = cli.main(args)
    assert set(res["table"]) == {"simple_ga", "nelder_mead", "policy_gradient", "cma_es"}
    assert (tmp_path / "out" / "study.md").read_text().startswith("| learner |")
    assert sorted(p.name for p in (tmp_path / "runs" / "layered").iterdir()) == \
        ["Joint", "Sub_A", "Sub_B"]
    with pytest.raises(SystemExit):
        cli.main(args + ["--checkpoint-every", "0"])
    assert "--checkpoint-every must be >= 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(args[:3] + ["--one-by-one", "--defer-heldout"] + args[4:])
    assert "--defer-heldout needs a batched study" in capsys.readouterr().err


def test_deferred_heldout_trains_every_structure_then_a_later_call_evaluates(tmp_path,
                                                                            monkeypatch):
    """heldout=False: each structure trains up to its first layer study whose generations
    are done, without any held-out evaluation; the calls with it evaluate from the last
    checkpoints and end where an uninterrupted study ends."""
    import oll.optimize
    import oll.study

    s = cherubini_budgets({"layered": curriculum("synthetic", population=4),
                           "at_once": curriculum("synthetic_at_once", population=4)},
                          per_parameter=1)
    learners = {"cma_es": {"strategy": "CMA_ES"}, "nelder_mead": {"strategy": "NelderMead"}}
    full = run_learner_study(s, learners, [0, 1], str(tmp_path / "full"), batched=True)
    cut = str(tmp_path / "cut")
    with monkeypatch.context() as m:
        m.setattr(oll.study._Study, "heldout", lambda *a: pytest.fail("evaluated"))
        assert run_learner_study(s, learners, [0, 1], cut, batched=True, heldout=False,
                                 first="at_once") is None
    assert sorted(p.name for p in (tmp_path / "cut" / "layered").iterdir()) == ["Sub_A"]
    for study in ("layered/Sub_A", "at_once/All"):
        assert (tmp_path / "cut" / study / "checkpoints").is_dir()
        assert not (tmp_path / "cut" / study / "results.json").exists()
    # deferring again finds nothing more to train before Sub_A's evaluation
    with monkeypatch.context() as m:
        m.setattr(oll.optimize.LayerOptimizer, "update", lambda *a: pytest.fail("trained"))
        assert run_learner_study(s, learners, [0, 1], cut, batched=True,
                                 heldout=False) is None
    assert _runs(run_learner_study(s, learners, [0, 1], cut, batched=True)) == _runs(full)
    # a structure finished before does not undo the deferral of the next one
    late = str(tmp_path / "late")
    run_learner_study({"layered": s["layered"]}, learners, [0, 1], late, batched=True)
    with monkeypatch.context() as m:
        m.setattr(oll.study._Study, "heldout", lambda *a: pytest.fail("evaluated"))
        assert run_learner_study(s, learners, [0, 1], late, batched=True,
                                 heldout=False) is None
    assert not (tmp_path / "late" / "at_once" / "All" / "results.json").exists()
    assert _runs(run_learner_study(s, learners, [0, 1], late, batched=True)) == _runs(full)
    with pytest.raises(StudyError, match="needs batched=True"):
        run_learner_study(s, learners, [0], str(tmp_path / "x"), heldout=False)
    with pytest.raises(StudyError, match="first: unknown structure 'nope'"):
        run_learner_study(s, learners, [0], str(tmp_path / "x"), first="nope")


def test_a_finished_batched_study_is_not_evaluated_again(tmp_path, monkeypatch):
    import oll.study

    s = cherubini_budgets({"layered": curriculum("synthetic", population=4),
                           "at_once": curriculum("synthetic_at_once", population=4)},
                          per_parameter=1)
    learners = {"cma_es": {"strategy": "CMA_ES"}}
    first = run_learner_study(s, learners, [0, 1], str(tmp_path), batched=True)
    (tmp_path / "layered" / "Sub_B" / "params" / "cma_es.s1.txt").write_text("x\t1 2\n")
    with monkeypatch.context() as m:
        m.setattr(oll.study._Study, "_finish", lambda *a: pytest.fail("evaluated again"))
        with pytest.raises(pytest.fail.Exception, match="evaluated again"):
            run_learner_study(s, learners, [0, 1], str(tmp_path), batched=True)
    again = run_learner_study(s, learners, [0, 1], str(tmp_path), batched=True)
    assert _runs(again) == _runs(first)
    with monkeypatch.context() as m:
        m.setattr(oll.study._Study, "_finish", lambda *a: pytest.fail("evaluated again"))
        assert _runs(run_learner_study(s, learners, [0, 1], str(tmp_path),
                                       batched=True)) == _runs(first)


def test_batched_study_does_not_start_a_layer_its_time_left_cannot_hold(tmp_path, monkeypatch):
    """After a layer study whose compile and evaluation took longer than the time left, the
    next layer study does not start (a kill mid-compile would lose it); the call stops,
    and the next call resumes from the finished layers."""
    import oll.study
    from oll.deadline import Deadline

    s = cherubini_budgets({"layered": curriculum("synthetic", population=4),
                           "at_once": curriculum("synthetic_at_once", population=4)},
                          per_parameter=1)
    learners = {"cma_es": {"strategy": "CMA_ES"}}
    real = oll.study.run_study

    def slow(*a, **k):  # every layer study reports 1000 s of compile and evaluation
        r = real(*a, **k)
        r.overhead_s = 1000.0
        return r

    with monkeypatch.context() as m:
        m.setattr(oll.study, "run_study", slow)
        d = Deadline(500.0)
        assert run_learner_study(s, learners, [0], str(tmp_path), batched=True,
                                 deadline=d) is None
        assert d.reason == "time limit"
    assert sorted(p.name for p in (tmp_path / "layered").iterdir()) == ["Sub_A"]
    assert (tmp_path / "layered" / "Sub_A" / "params" / "cma_es.s0.txt").exists()
    assert run_learner_study(s, learners, [0], str(tmp_path), batched=True)["runs"]

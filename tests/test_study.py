"""Studies (oll.study): many independent searches of one layer in one program.

Each run of a study must end exactly where a training run of its variant and seed ends
(run_curriculum, one layer on the same store): same key derivation, same ask/tell code, the
evaluation of all runs batched into one call. Checked bit for bit on the analytic benchmark
(on a robot task in tests/test_study_mjx.py, slow)."""
import json
import os

import numpy as np
import pytest

from oll.checkpoint import CheckpointError
from oll.curriculum import Curriculum, CurriculumError
from oll.logging import study_curves
from oll.runner import run_curriculum
from oll.study import StudyError, load_study, mean_se, run_ancestors_then_study, run_study

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CUR = os.path.join(ROOT, "configs/curriculum/synthetic.yaml")
KW = dict(progress=False, tensorboard=False, checkpoint_every=5)


def variants(*names):
    return {v: Curriculum.from_yaml(CUR, variant=v) for v in names}


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """Sub_A and Sub_B learned once (the store every Joint search starts from)."""
    d = tmp_path_factory.mktemp("subs")
    return run_curriculum(Curriculum.from_yaml(CUR), str(d), layers=["Sub_A", "Sub_B"],
                          seed=0, **KW).theta


def _trace(rows):
    return [(r["best"], r["mean"], r["sigma"], r["spread"], r["best_so_far"]) for r in rows]


def test_each_run_is_bit_identical_to_training_it_alone(tmp_path, store):
    curs = variants("seam", "cll")
    st = run_study(curs, "Joint", [0, 3], str(tmp_path / "study"), init_theta=store,
                   checkpoint_every=7)  # epochs of another length than the runs alone (5)
    assert set(st.history) == {"seam/s0", "seam/s3", "cll/s0", "cll/s3"}
    for v, seed in (("seam", 3), ("cll", 0)):
        alone = run_curriculum(curs[v], str(tmp_path / f"{v}{seed}"), layers=["Joint"],
                               init_theta=store, seed=seed, **KW)
        assert _trace(alone.history["Joint"]) == _trace(st.history[f"{v}/s{seed}"])
        reg = curs[v].registry
        a = reg.read_param_files([str(tmp_path / f"{v}{seed}/params/Joint.mean.txt")])
        b = reg.read_param_files([str(tmp_path / f"study/params/{v}.s{seed}.txt")])
        assert np.array_equal(a, b)
    # the seeds are independent searches, not copies
    assert _trace(st.history["seam/s0"]) != _trace(st.history["seam/s3"])


def test_results_table_and_figure(tmp_path, store):
    d = tmp_path / "study"
    st = run_study(variants("seam", "sll", "cll"), "Joint", [0, 1, 2], str(d),
                   init_theta=store, generations=15)
    res = json.loads((d / "results.json").read_text())
    assert set(res["variants"]) == {"seam", "sll", "cll"}
    for v, r in res["variants"].items():
        vals = [res["runs"][f"{v}/s{s}"]["heldout_mean"] for s in (0, 1, 2)]
        assert r["heldout_mean"]["mean"] == pytest.approx(np.mean(vals))
        assert r["heldout_mean"]["se"] == pytest.approx(np.std(vals, ddof=1) / np.sqrt(3))
    assert res["variants"]["seam"]["dim"] == 8 and res["variants"]["cll"]["dim"] == 50
    # the benchmark's ordering already after 15 generations
    h = {v: res["variants"][v]["heldout_mean"]["mean"] for v in res["variants"]}
    assert h["seam"] > h["sll"] and h["seam"] > h["cll"], h
    table = (d / "study.md").read_text()
    assert table.index("| seam |") < table.index("| sll |")
    assert (d / "curves" / "study.png").stat().st_size > 1000
    rows = [json.loads(x) for x in (d / "metrics.jsonl").read_text().splitlines()]
    assert len(rows) == 3 * 3 * 15 and {r["variant"] for r in rows} == {"seam", "sll", "cll"}
    c = study_curves(st.history)["seam"]
    assert c["runs"] == 3 and len(c["mean"]) == 15 and np.all(c["se"] >= 0)
    # what notebooks/figure4.ipynb reads back: the same results and rows
    res2, hist2 = load_study(str(d))
    assert res2 == res and _trace(hist2["cll/s2"]) == _trace(st.history["cll/s2"])
    (d / "metrics.jsonl").write_text("{not json\n")
    with pytest.raises(StudyError, match="malformed"):
        load_study(str(d))
    with pytest.raises(StudyError, match="not found"):
        load_study(str(tmp_path / "nowhere"))


def test_resume_at_every_checkpoint_ends_identical(tmp_path, store):
    curs = variants("seam", "sll")
    ref = run_study(curs, "Joint", [0, 1], str(tmp_path / "ref"), init_theta=store,
                    generations=12, checkpoint_every=4)
    d = str(tmp_path / "cut")
    for _ in range(2):  # stopped after each checkpoint, then finished
        part = run_study(curs, "Joint", [0, 1], d, init_theta=store, generations=12,
                         checkpoint_every=4, stop_after_generations=4)
        assert part.runs == {}
    done = run_study(curs, "Joint", [0, 1], d, init_theta=store, generations=12,
                     checkpoint_every=4)
    for lab in ref.history:
        assert _trace(ref.history[lab]) == _trace(done.history[lab])
    assert done.runs == ref.runs
    rows = (tmp_path / "cut" / "metrics.jsonl").read_text().splitlines()
    assert len(rows) == 2 * 2 * 12  # no generation twice after resuming


def test_bad_studies_fail_before_running(tmp_path, store):
    curs = variants("seam", "sll")
    with pytest.raises(CurriculumError, match="unknown layer 'Jiont'"):
        run_study(curs, "Jiont", [0], str(tmp_path / "a"))
    with pytest.raises(StudyError, match="distinct"):
        run_study(curs, "Joint", [1, 1], str(tmp_path / "b"))
    with pytest.raises(StudyError, match="at least one variant"):
        run_study({}, "Joint", [0], str(tmp_path / "c"))
    short = Curriculum.from_dict({**_spec(), "layers": [
        dict(x, generations=5) if x["name"] == "Joint" else x for x in _spec()["layers"]]})
    with pytest.raises(StudyError, match="different budgets"):
        run_study({"seam": curs["seam"], "short": short}, "Joint", [0], str(tmp_path / "d"))
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
    # a study folder refuses another study (other seeds): nothing in it is touched
    d = tmp_path / "e"
    run_study(curs, "Joint", [0], str(d), init_theta=store, generations=3)
    before = (d / "results.json").read_text()
    with pytest.raises(CheckpointError, match="seeds"):
        run_study(curs, "Joint", [0, 1], str(d), init_theta=store, generations=3)
    assert (d / "results.json").read_text() == before


def test_ancestors_are_learned_first(tmp_path):
    curs = variants("seam")
    st = run_ancestors_then_study(curs, "Joint", [0], str(tmp_path), generations=3,
                                  checkpoint_every=5)
    res = json.loads((tmp_path / "ancestors" / "results.json").read_text())
    assert set(res) == {"Sub_A", "Sub_B"}
    assert st.runs["seam/s0"]["generations"] == 3


def test_mean_se():
    r = mean_se([1.0, 2.0, 3.0])
    assert r["mean"] == 2.0 and r["se"] == pytest.approx(1 / np.sqrt(3)) and r["n"] == 3
    assert mean_se([5.0])["se"] == 0.0


def _spec():
    import yaml

    with open(CUR) as f:
        return yaml.safe_load(f)


@pytest.mark.slow  # ~40 s CLI compile; the in-process study tests stay by default
def test_study_script(tmp_path):
    """scripts/study.py: a bad value fails in one line before anything is written; a good
    config learns the ancestors, runs the study, prints and writes its table."""
    import subprocess
    import sys

    def run(*args):
        return subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "study.py"),
                               *args, "progress=false"], capture_output=True, text=True,
                              cwd=ROOT, timeout=600)

    bad = run("seeds=[1,1]", f"run_dir={tmp_path / 'bad'}")
    assert bad.returncode != 0 and "seeds must be a non-empty list of distinct" in bad.stderr
    assert not (tmp_path / "bad").exists()
    bad = run("variants=[seam,slll]", f"run_dir={tmp_path / 'bad'}")
    assert bad.returncode != 0 and "slll" in bad.stderr.strip().splitlines()[-1]
    ok = run("seeds=[0,1]", "generations=3", "budget.generations=4", "variants=[seam,sll]",
             f"run_dir={tmp_path / 'ok'}")
    assert ok.returncode == 0, ok.stderr[-2000:]
    assert "| seam | 8 |" in ok.stdout
    res = json.loads((tmp_path / "ok" / "results.json").read_text())
    assert set(res["runs"]) == {"seam/s0", "seam/s1", "sll/s0", "sll/s1"}
    assert (tmp_path / "ok" / "ancestors" / "params" / "all.txt").exists()
    deferred = run("seeds=[0]", "generations=3", "budget.generations=4", "variants=[seam]",
                   "heldout=false", f"run_dir={tmp_path / 'deferred'}")
    assert deferred.returncode == 0 and "evaluation deferred" in deferred.stdout
    assert not (tmp_path / "deferred" / "results.json").exists()
    assert run("seeds=[0]", "generations=3", "budget.generations=4", "variants=[seam]",
               f"run_dir={tmp_path / 'deferred'}").returncode == 0
    assert (tmp_path / "deferred" / "results.json").exists()


def test_a_time_limit_stops_the_study_and_its_ancestors_after_a_checkpoint(tmp_path, store):
    """oll.deadline inside a study: the ancestors' run and the study itself stop right after
    an epoch's checkpoint, and the same call resumes to the uninterrupted study."""
    from test_deadline import EpochsThenStop

    curs = variants("seam", "sll")
    ref = run_study(curs, "Joint", [0, 1], str(tmp_path / "ref"), init_theta=store,
                    generations=12, checkpoint_every=4)
    d = str(tmp_path / "cut")
    part = run_study(curs, "Joint", [0, 1], d, init_theta=store, generations=12,
                     checkpoint_every=4, deadline=EpochsThenStop(2))
    assert part.stopped == "time limit" and part.runs == {}
    assert len((tmp_path / "cut" / "metrics.jsonl").read_text().splitlines()) == 2 * 2 * 8
    done = run_study(curs, "Joint", [0, 1], d, init_theta=store, generations=12,
                     checkpoint_every=4)
    assert done.stopped is None and done.runs == ref.runs
    for lab in ref.history:
        assert _trace(ref.history[lab]) == _trace(done.history[lab])
    anc = run_ancestors_then_study(curs, "Joint", [0], str(tmp_path / "anc"), generations=4,
                                   checkpoint_every=5, deadline=EpochsThenStop(1))
    assert anc.stopped == "time limit" and anc.runs == {}
    assert not (tmp_path / "anc" / "run.json").exists()  # the study itself not begun


def test_a_deferred_heldout_evaluation_runs_in_a_later_call(tmp_path, store):
    """heldout=False ends the call at the last checkpoint once the generations are done;
    the next call evaluates from it and ends where an uninterrupted study ends, and a
    finished study returns its results whatever the flag."""
    from oll.study import DEFERRED

    curs = variants("seam", "sll")
    kw = dict(init_theta=store, generations=8, checkpoint_every=4)
    ref = run_study(curs, "Joint", [0, 1], str(tmp_path / "ref"), **kw)
    d = str(tmp_path / "cut")
    part = run_study(curs, "Joint", [0, 1], d, heldout=False, **kw)
    assert part.stopped == DEFERRED and part.runs == {}
    assert not (tmp_path / "cut" / "results.json").exists()
    done = run_study(curs, "Joint", [0, 1], d, **kw)
    assert done.stopped is None and done.runs == ref.runs
    again = run_study(curs, "Joint", [0, 1], d, heldout=False, **kw)
    assert again.stopped is None and again.runs == ref.runs

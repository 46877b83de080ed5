"""Concurrent layers (oll.stage): the independent layers of a stage in one jitted program
give the same run as one layer at a time, bit for bit on CPU, and resume mid-stage."""
import os

import numpy as np
import pytest

from oll.checkpoint import CheckpointError
from oll.curriculum import Curriculum
from oll.runner import run_curriculum
from oll.stage import concurrent_groups

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def small(gens=(7, 11, 4), variant=None):
    """The analytic curriculum, small; Sub_A and Sub_B on different budgets."""
    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    spec = dict(cur.spec)
    spec["layers"] = [dict(layer, generations=g, population=6)
                      for layer, g in zip(spec["layers"], gens)]
    cur = Curriculum.from_dict(spec)
    return cur.variant(variant) if variant else cur


def strip(history):
    return {k: [{f: v for f, v in r.items() if f != "wall_time"} for r in rows]
            for k, rows in history.items()}


def params(run_dir):
    d = os.path.join(run_dir, "params")
    return {f: open(os.path.join(d, f)).read() for f in sorted(os.listdir(d))}


def run(cur, run_dir, **kw):
    return run_curriculum(cur, str(run_dir), seed=2, checkpoint_every=3, progress=False,
                          tensorboard=False, **kw)


def same(a, b, dir_a, dir_b):
    assert np.array_equal(a.theta, b.theta)
    assert a.completed == b.completed
    assert strip(a.history) == strip(b.history)
    assert params(dir_a) == params(dir_b)
    for name, s in a.results.items():
        for k in ("best_fitness", "generations", "final_mean_fitness", "initial_mean_fitness"):
            assert s[k] == b.results[name][k]


def test_groups():
    cur = small()
    assert concurrent_groups(cur, cur.order) == [["Sub_A", "Sub_B"], ["Joint"]]
    assert concurrent_groups(cur, ["Sub_B", "Joint"]) == [["Sub_B"], ["Joint"]]
    big = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/oll2014.yaml"))
    groups = concurrent_groups(big, big.order)
    assert [n for g in groups for n in g] == list(big.order)
    assert max(len(g) for g in groups) > 1
    for g in groups:
        assert all(big.parallel(a, b) for a in g for b in g if a != b)


@pytest.fixture(scope="module")
def one_by_one(tmp_path_factory):
    d = tmp_path_factory.mktemp("seq")
    return run(small(), d), d


def test_concurrent_equals_one_by_one(one_by_one, tmp_path):
    seq, d_seq = one_by_one
    con = run(small(), tmp_path, concurrent=True)
    same(seq, con, d_seq, tmp_path)
    assert os.path.isfile(tmp_path / "params" / "all.txt")
    assert open(tmp_path / "params" / "all.txt").read() == open(d_seq / "params" /
                                                               "all.txt").read()


@pytest.mark.parametrize("stops", [(6,), (6, 6, 6), (14,), (18,), (20,)])
def test_concurrent_resumes_mid_stage(one_by_one, tmp_path, stops):
    """Stopped after n generations of all layers together (the stage's epochs: 3 x 2, 3 x 2,
    1 x 2 = 14, Sub_A done; 3, 1: 18, Sub_B done; Joint's 3: 21) and resumed concurrently:
    inside the stage (6, 6 three times, 14: Sub_B alone left in the stage's program), at
    its end (18), inside the next layer (20): the same run as one layer at a time."""
    seq, d_seq = one_by_one
    for n in stops:
        part = run(small(), tmp_path, concurrent=True, stop_after_generations=n)
        assert len(part.completed) < 3
    end = run(small(), tmp_path, concurrent=True)
    same(seq, end, d_seq, tmp_path)


def test_an_ordinary_checkpoint_resumes_concurrently(one_by_one, tmp_path):
    seq, d_seq = one_by_one
    run(small(), tmp_path, stop_after_generations=3)  # inside Sub_A, one layer at a time
    end = run(small(), tmp_path, concurrent=True)
    same(seq, end, d_seq, tmp_path)


def test_a_concurrent_checkpoint_is_refused_one_at_a_time(tmp_path):
    run(small(), tmp_path, concurrent=True, stop_after_generations=6)
    with pytest.raises(CheckpointError, match="concurrent"):
        run(small(), tmp_path)
    run(small(), tmp_path, concurrent=True)  # still resumable concurrently


def test_export_inside_a_stage(one_by_one, tmp_path):
    """export_latest of a concurrent checkpoint writes every unfinished layer's search so
    far: Sub_A after 3 generations as a run of Sub_A alone stopped there exports it."""
    from oll.runner import export_latest

    run(small(), tmp_path / "con", concurrent=True, stop_after_generations=6)
    out = export_latest(small(), str(tmp_path / "con"), seed=2)
    assert out["layer"] == "Sub_A" and sorted(out["stage"]) == ["Sub_A", "Sub_B"]
    assert all(s["generation"] == 3 for s in out["stage"].values())
    run(small(), tmp_path / "seq", stop_after_generations=3)
    alone = export_latest(small(), str(tmp_path / "seq"), seed=2)
    for kind in ("mean", "best"):
        f = f"params/Sub_A.g3.{kind}.txt"
        assert open(tmp_path / "con" / f).read() == open(tmp_path / "seq" / f).read()
    assert alone["best_fitness"] == out["best_fitness"]
    assert os.path.isfile(tmp_path / "con" / "params" / "Sub_B.g3.mean.txt")

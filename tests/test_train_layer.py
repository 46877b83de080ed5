"""oll.runner.train_layer: one layer from a store, resumable from a state, with checkpoint
and progress callbacks; run_curriculum is the loop over it (and writes cards at the end)."""
import os

import numpy as np
import pytest

from oll import tasks as task_registry
from oll.curriculum import Curriculum
from oll.runner import LayerResult, run_curriculum, train_layer

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def small(gens=(6, 6, 4)):
    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    spec = dict(cur.spec)
    spec["layers"] = [dict(layer, generations=g, population=6)
                      for layer, g in zip(spec["layers"], gens)]
    return Curriculum.from_dict(spec)


def strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def test_one_layer_matches_the_runner(tmp_path):
    cur = small()
    theta = np.array(cur.registry.defaults, np.float64)
    seen, logged = [], []
    r = train_layer(cur, "Sub_A", theta, seed=3, checkpoint_every=4, checkpoint=seen.append,
                    progress_fn=lambda name, rows: logged.append((name, len(rows))))
    assert isinstance(r, LayerResult) and r.finished and r.generation == 6
    assert [s.generation for s in seen] == [4, 6] and [s.finished for s in seen] == [False, True]
    assert logged == [("Sub_A", 4), ("Sub_A", 2)]
    assert seen[-1] is r and seen[0].summary is None and seen[0].theta is theta
    H = cur.info["Sub_A"].H
    rest = np.setdiff1d(np.arange(cur.registry.size), H)
    assert np.array_equal(r.theta[rest], theta[rest])
    assert np.array_equal(r.theta[H], r.candidates["mean"])
    assert r.summary["selected"] == "mean" and r.summary["generations"] == 6
    assert r.summary["near_bounds"] == {
        k: cur.registry.near_bounds(H, v) for k, v in r.candidates.items()}
    run = run_curriculum(cur, str(tmp_path), seed=3, checkpoint_every=4, layers=["Sub_A"],
                         progress=False, tensorboard=False)
    assert np.array_equal(run.theta, r.theta)
    assert strip(run.history["Sub_A"]) == strip(r.rows)


def test_a_stopped_layer_resumes_from_its_state():
    cur = small()
    theta = np.array(cur.registry.defaults, np.float64)
    full = train_layer(cur, "Sub_B", theta, seed=1, checkpoint_every=2)
    part = train_layer(cur, "Sub_B", theta, seed=1, checkpoint_every=2, max_generations=3)
    assert not part.finished and part.generation == 4  # stops after the epoch reaching 3
    assert np.array_equal(part.theta, theta) and part.summary is None
    rest = train_layer(cur, "Sub_B", theta, seed=1, checkpoint_every=2, state=part.state,
                       rows=part.rows)
    assert rest.finished and np.array_equal(rest.theta, full.theta)
    assert strip(rest.rows) == strip(full.rows)
    assert rest.search == full.search


def test_select_is_checked():
    cur = small()
    with pytest.raises(ValueError, match="select must be"):
        train_layer(cur, "Sub_A", cur.registry.defaults, select="median")


def test_cards_are_written_once_the_whole_curriculum_is_done(tmp_path, monkeypatch):
    calls = []

    def card(curriculum, run_dir, quick, overwrite):
        calls.append((quick, overwrite))
        path = os.path.join(run_dir, "card.txt")
        with open(path, "w") as f:
            f.write(curriculum.name)
        return [path]

    monkeypatch.setitem(task_registry._CARDS, "test.card", card)
    cur = small()

    def go(d, **kw):
        return run_curriculum(cur, str(d), seed=0, checkpoint_every=4, progress=False,
                              tensorboard=False, **{"agent_card": "quick", **kw})

    assert go(tmp_path / "some", layers=["Sub_A"]).cards == [] and calls == []
    assert go(tmp_path / "run", stop_after_generations=8).cards == [] and calls == []
    done = go(tmp_path / "run")
    assert done.cards == [str(tmp_path / "run" / "card.txt")] and calls == [(True, True)]
    go(tmp_path / "run")  # nothing left to train: the card is kept unless it is missing
    assert calls[-1] == (True, False)
    with pytest.raises(ValueError, match="agent_card must be one of"):
        go(tmp_path / "bad", agent_card="yes")

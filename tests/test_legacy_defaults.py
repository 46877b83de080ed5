"""A default option added after runs were recorded (``register_defaults(..., legacy=...)``):
runs recorded without it resume, read as its legacy value; any other value is refused."""
import json

import numpy as np
import pytest

from oll import tasks
from oll.checkpoint import CheckpointError
from test_resume import run, small_curriculum


def provide(monkeypatch, values, legacy=None):
    monkeypatch.setitem(tasks._DEFAULTS, "test.physics", lambda: dict(values))
    monkeypatch.setitem(tasks._LEGACY, "test.physics", dict(legacy or {}))


def test_run_recorded_before_an_option_resumes_under_its_legacy_value(tmp_path, monkeypatch):
    cur = small_curriculum()
    provide(monkeypatch, {"a": 1, "new": False}, legacy={"new": False})
    full = run(cur, tmp_path / "full")
    provide(monkeypatch, {"a": 1})  # the code before the option existed
    run(cur, tmp_path / "part", stop_after_generations=8)
    recorded = json.loads((tmp_path / "part/run.json").read_text())["identity"]["defaults"]
    assert recorded["test.physics"] == {"a": 1}
    provide(monkeypatch, {"a": 1, "new": True}, legacy={"new": False})
    with pytest.raises(CheckpointError, match="new"):  # another value: another run
        run(cur, tmp_path / "part")
    provide(monkeypatch, {"a": 1, "new": False}, legacy={"new": False})
    part = run(cur, tmp_path / "part")  # run.json and the checkpoint both accept it
    assert part.completed == full.completed
    assert np.array_equal(part.theta, full.theta)
    recorded = json.loads((tmp_path / "part/run.json").read_text())["identity"]["defaults"]
    assert recorded["test.physics"] == {"a": 1, "new": False}


def test_without_legacy_an_added_option_still_refuses(tmp_path, monkeypatch):
    cur = small_curriculum()
    provide(monkeypatch, {"a": 1})
    run(cur, tmp_path, stop_after_generations=4)
    provide(monkeypatch, {"a": 1, "new": False})
    with pytest.raises(CheckpointError, match="new"):
        run(cur, tmp_path)


def test_nao_sole_spheres_is_legacy_false():
    tasks.result_defaults()
    assert tasks._LEGACY["envs.physics"] == {"sole_spheres": False}
    old = {"defaults": {"envs.physics": {"timestep": 0.005}}}
    assert tasks.with_legacy_defaults(old)["defaults"]["envs.physics"] == \
        {"timestep": 0.005, "sole_spheres": False}
    assert tasks.with_legacy_defaults({"seed": 0}) == {"seed": 0}

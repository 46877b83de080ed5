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


def _declare_sub(monkeypatch, config):
    """``legacy_sub``: the synthetic sub-task behind a declaration whose config is
    ``config`` (its fields other than block/target_seed change nothing)."""
    def build(curriculum, layer, cfg):
        return tasks._FACTORIES["synthetic_sub"](curriculum, layer, block=cfg.block,
                                                 target_seed=cfg.target_seed)

    monkeypatch.setitem(tasks._DECLS, "legacy_sub", tasks.TaskDecl("legacy_sub", config, build))


def test_a_task_option_added_later_resumes_runs_recorded_without_it(tmp_path, monkeypatch):
    """A task config's ``LEGACY_OPTIONS`` (envs' walk tasks: ``step_y_ratio`` 1): a run
    recorded before the option existed resumes at that value and is refused at another."""
    import dataclasses
    import typing

    @dataclasses.dataclass(frozen=True)
    class Before:
        block: str = "a"
        target_seed: int = 1

    @dataclasses.dataclass(frozen=True)
    class After(Before):
        new: float = 1.0
        LEGACY_OPTIONS: typing.ClassVar[dict] = {"new": 1.0}

    cur = small_curriculum()
    spec = dict(cur.spec)
    spec["layers"] = [dict(spec["layers"][0], task="legacy_sub")]
    cur = type(cur).from_dict(spec)
    _declare_sub(monkeypatch, Before())
    run(cur, tmp_path / "part", stop_after_generations=8)
    _declare_sub(monkeypatch, After())
    full = run(cur, tmp_path / "full")
    part = run(cur, tmp_path / "part")  # run.json and the checkpoint both accept it
    assert part.completed == full.completed == ["Sub_A"]
    assert np.array_equal(part.theta, full.theta)
    spec["layers"][0]["task_options"] = dict(spec["layers"][0]["task_options"], new=0.5)
    with pytest.raises(CheckpointError, match="new"):
        run(type(cur).from_dict(spec), tmp_path / "part")
    assert "step_y_ratio" not in tasks.resolved_config("walk_goto_target")

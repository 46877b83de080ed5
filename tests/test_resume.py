"""Checkpoints: an interrupted run resumes bit-identically; bad checkpoints are refused."""
import dataclasses
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from oll.checkpoint import CheckpointError
from oll.curriculum import Curriculum
from oll.runner import run_curriculum

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMALL = ["budget.population=8", "budget.scenarios=1"]


def small_curriculum(gens=(12, 12, 8), population=8):
    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    spec = dict(cur.spec)
    spec["layers"] = [dict(l, generations=g, population=population)
                      for l, g in zip(spec["layers"], gens)]
    return Curriculum.from_dict(spec)


def strip(history):
    return {k: [{m: v for m, v in r.items() if m != "wall_time"} for r in rows]
            for k, rows in history.items()}


def run(cur, d, **kw):
    return run_curriculum(cur, str(d), seed=3, checkpoint_every=4, progress=False,
                          tensorboard=False, **kw)


def test_interrupted_run_resumes_bit_identical(tmp_path):
    cur = small_curriculum()
    full = run(cur, tmp_path / "full")
    part = run(cur, tmp_path / "part", stop_after_generations=8)  # stops inside Sub_A
    assert part.completed == []
    part = run(cur, tmp_path / "part", stop_after_generations=12)  # stops inside Sub_B
    assert part.completed == ["Sub_A"]
    part = run(cur, tmp_path / "part")
    assert part.completed == full.completed == ["Sub_A", "Sub_B", "Joint"]
    assert np.array_equal(part.theta, full.theta)
    assert strip(part.history) == strip(full.history)
    lines = (tmp_path / "part" / "metrics.jsonl").read_text().splitlines()
    assert len(lines) == 12 + 12 + 8  # no generation lost or logged twice
    assert (tmp_path / "part/params/all.txt").read_text() == \
        (tmp_path / "full/params/all.txt").read_text()


def test_mismatched_checkpoint_is_refused_and_kept(tmp_path):
    run(small_curriculum(), tmp_path, stop_after_generations=4)
    before = sorted(os.listdir(tmp_path / "checkpoints"))
    with pytest.raises(CheckpointError, match="belongs to another run: curriculum"):
        run(small_curriculum(gens=(12, 12, 9)), tmp_path)
    with pytest.raises(CheckpointError, match="belongs to another run: seed"):
        run_curriculum(small_curriculum(), str(tmp_path), seed=4, progress=False,
                       tensorboard=False)
    with pytest.raises(CheckpointError, match="resume is off"):
        run(small_curriculum(), tmp_path, resume=False)
    assert sorted(os.listdir(tmp_path / "checkpoints")) == before


def test_corrupt_checkpoint_is_refused(tmp_path):
    run(small_curriculum(), tmp_path, stop_after_generations=4)
    step_dir = tmp_path / "checkpoints" / "4"
    for root, _, files in os.walk(step_dir / "meta"):
        for f in files:
            with open(os.path.join(root, f), "w") as fh:
                fh.write("{not json")
    with pytest.raises(CheckpointError, match="unreadable"):
        run(small_curriculum(), tmp_path)
    assert step_dir.exists()


def _train(run_dir, *extra):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, os.path.join(ROOT, "scripts/train.py"), f"run_dir={run_dir}",
         "progress=false", "tensorboard=false", "checkpoint_every=5", *SMALL, *extra],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


@pytest.mark.slow  # ~125 s; test_interrupted_run_resumes_bit_identical covers resume by default
def test_train_script_killed_mid_run_resumes(tmp_path):
    """SIGKILL train.py once its first checkpoint exists; the rerun ends where a clean run
    ends (same learned parameter file)."""
    clean = _train(tmp_path / "clean", "budget.generations=30")
    out, _ = clean.communicate(timeout=600)
    assert clean.returncode == 0, out
    victim = _train(tmp_path / "killed", "budget.generations=30")
    ck = tmp_path / "killed" / "checkpoints"
    t0 = time.time()
    while not (ck.exists() and any(n.isdigit() for n in os.listdir(ck))):
        assert victim.poll() is None, victim.stdout.read()
        assert time.time() - t0 < 300
        time.sleep(0.05)
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    again = _train(tmp_path / "killed", "budget.generations=30")
    out, _ = again.communicate(timeout=600)
    assert again.returncode == 0, out
    assert (tmp_path / "killed/params/all.txt").read_text() == \
        (tmp_path / "clean/params/all.txt").read_text()


def test_train_script_rejects_unknown_config_key(tmp_path):
    p = _train(tmp_path / "x", "generationz=3")
    out, _ = p.communicate(timeout=120)
    assert p.returncode != 0 and "generationz" in out


def test_export_latest_mid_layer_matches_the_finished_layer(tmp_path):
    """A run stopped inside a layer exports that layer's search so far; when the layer's
    budget is the stop point, the exported mean equals what the finished layer stores."""
    from oll.runner import export_latest

    cur = small_curriculum()
    full = run(cur, tmp_path / "full")
    part = run(cur, tmp_path / "part", stop_after_generations=20)  # 8 gens into Sub_B
    assert part.completed == ["Sub_A"]
    before = sorted(os.listdir(tmp_path / "part" / "checkpoints"))
    out = export_latest(cur, str(tmp_path / "part"), seed=3)
    assert (out["layer"], out["generation"], out["completed"]) == ("Sub_B", 8, ["Sub_A"])
    assert sorted(os.listdir(tmp_path / "part" / "checkpoints")) == before
    reg = cur.registry
    sel = {reg.names[i] for i in cur.info["Sub_B"].H}
    for kind in ("mean", "best"):
        text = (tmp_path / f"part/params/Sub_B.g8.{kind}.txt").read_text().splitlines()
        lines = [line.split("\t") for line in text if not line.startswith("#")]
        assert {name for name, _ in lines} == sel
        reg.read_param_files([str(tmp_path / f"part/params/Sub_B.g8.{kind}.txt")])  # in bounds
    # the restored search state is the uninterrupted run's after 8 generations of Sub_B
    assert out["best_fitness"] == max(r["best"] for r in full.history["Sub_B"][:8])
    # exporting changed nothing: the run resumes and ends as if never stopped
    done = run(cur, tmp_path / "part")
    assert np.array_equal(done.theta, full.theta)
    with pytest.raises(CheckpointError, match="belongs to another run: seed"):
        export_latest(cur, str(tmp_path / "part"), seed=4)


def test_resume_with_other_optimizer_settings_is_refused(tmp_path):
    cur = small_curriculum()
    run(cur, tmp_path, stop_after_generations=4, optimizer={"bound_penalty": 1.0})
    with pytest.raises(CheckpointError, match="belongs to another run: optimizer"):
        run(cur, tmp_path, optimizer={"bound_penalty": 0.0})
    done = run(cur, tmp_path, optimizer={"bound_penalty": 1.0, "devices": 1})
    assert done.completed == ["Sub_A", "Sub_B", "Joint"]


def test_resume_under_other_physics_defaults_is_refused(tmp_path, monkeypatch):
    """The task packages' defaults (the physics options) are part of a run's identity: a
    checkpoint written under other defaults, or before they were recorded, is refused."""
    from oll import tasks

    cur = small_curriculum()
    run(cur, tmp_path, stop_after_generations=4)
    with monkeypatch.context() as mp:
        mp.setitem(tasks._DEFAULTS, "envs.physics", lambda: {"linesearch": "mjx"})
        with pytest.raises(CheckpointError, match="belongs to another run: defaults"):
            run(cur, tmp_path)
    with monkeypatch.context() as mp:  # what a checkpoint of an older version records
        from oll.checkpoint import Checkpointer

        real = Checkpointer.save

        def save_without_defaults(self, *a, **kw):
            self.identity.pop("defaults", None)
            return real(self, *a, **kw)

        mp.setattr(Checkpointer, "save", save_without_defaults)
        run(cur, tmp_path / "old", stop_after_generations=4)
    with pytest.raises(CheckpointError, match="records no 'defaults'"):
        run(cur, tmp_path / "old")
    assert run(cur, tmp_path).completed == ["Sub_A", "Sub_B", "Joint"]


def _snapshot(d):
    out = {}
    for root, _, files in os.walk(d):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, d)] = fh.read()
    return out


def test_a_locked_run_folder_is_refused_at_once(tmp_path):
    """A second process on a run folder stops before writing anything (here: the folder is
    held by another open lock, as a running train.py holds it)."""
    from oll.rundir import RunFolder, RunLockedError

    cur = small_curriculum()
    run(cur, tmp_path, stop_after_generations=4)
    before = _snapshot(tmp_path)
    with RunFolder(str(tmp_path)):
        t0 = time.perf_counter()
        with pytest.raises(RunLockedError, match="in use by another training process"):
            run(cur, tmp_path)
        assert time.perf_counter() - t0 < 5
    assert _snapshot(tmp_path) == before
    assert run(cur, tmp_path).completed == ["Sub_A", "Sub_B", "Joint"]  # lock released


def test_train_script_on_a_busy_run_folder_exits_at_once(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, os, sys, time; fd = os.open(sys.argv[1], os.O_RDONLY); "
        "fcntl.flock(fd, fcntl.LOCK_EX); print('held', flush=True); time.sleep(120)"),
        str(tmp_path)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        p = _train(tmp_path, "budget.generations=2")
        out, _ = p.communicate(timeout=120)
        assert p.returncode != 0 and "in use by another training process" in out, out
        assert os.listdir(tmp_path) == []  # nothing written
    finally:
        holder.kill()


def test_a_run_refused_as_foreign_writes_nothing(tmp_path):
    """run.json carries the identity before the first checkpoint exists: a run killed before
    it is still recognised, and another configuration is refused without a write."""
    cur = small_curriculum()
    run(cur, tmp_path, stop_after_generations=4)
    import shutil

    shutil.rmtree(tmp_path / "checkpoints")  # as if killed before its first checkpoint
    before = _snapshot(tmp_path)
    with pytest.raises(CheckpointError, match="belongs to another run: seed"):
        run_curriculum(cur, str(tmp_path), seed=4, progress=False, tensorboard=False,
                       files={"config_resolved.yaml": "other: config\n"})
    assert _snapshot(tmp_path) == before
    os.remove(tmp_path / "run.json")  # a run's files without anything saying whose
    with pytest.raises(CheckpointError, match="no run.json or checkpoint"):
        run(cur, tmp_path)
    before = _snapshot(tmp_path)
    assert _snapshot(tmp_path) == before


def test_files_are_written_after_the_identity_check(tmp_path):
    cur = small_curriculum()
    run(cur, tmp_path, stop_after_generations=4, files={"config_resolved.yaml": "a: 1\n"})
    assert (tmp_path / "config_resolved.yaml").read_text() == "a: 1\n"
    with pytest.raises(CheckpointError, match="outside the run folder"):
        run(cur, tmp_path, files={"../escape.txt": "x"})
    assert not (tmp_path.parent / "escape.txt").exists()


def test_a_diverged_search_stops_before_its_checkpoint(tmp_path):
    """A step size that overflows float32 makes CMA-ES's mean and covariance non-finite:
    the layer stops with an error naming it, and no checkpoint holds the broken state."""
    from oll.optimize import OptimizerError

    with pytest.raises(OptimizerError, match="'Sub_A'.*non-finite"):
        run(small_curriculum(), tmp_path, optimizer={"std_init": 3e38})
    assert not [n for n in os.listdir(tmp_path / "checkpoints") if n.isdigit()]


def test_resume_with_other_initial_parameters_is_refused(tmp_path):
    cur = small_curriculum()
    init = cur.registry.defaults.copy()
    init[0] += 0.5
    run(cur, tmp_path, stop_after_generations=4, init_theta=init)
    with pytest.raises(CheckpointError, match="belongs to another run: init"):
        run(cur, tmp_path)
    assert run(cur, tmp_path, init_theta=init).completed == ["Sub_A", "Sub_B", "Joint"]


@dataclasses.dataclass(frozen=True)
class _SubConfig:
    """A declared (typed-defaults) version of the analytic sub-task, for the identity test."""

    block: str = "a"
    target_seed: int = 1
    noise: float = 0.01


def _declared_sub(curriculum, layer, config):
    from oll.synthetic import make_sub

    return make_sub(curriculum, layer, **dataclasses.asdict(config))


def test_a_changed_task_default_refuses_the_old_checkpoint(tmp_path, monkeypatch):
    """The resolved task config (defaults included) is part of a run's identity: changing a
    declared task's default refuses the old checkpoint, naming the field."""
    from oll import tasks

    name = "test_declared_sub"  # for this test only: the registry tests loop over all
    monkeypatch.setitem(tasks._DECLS, name, tasks.TaskDecl(name, _SubConfig(), _declared_sub))
    spec = {"name": "declared", "layer_defaults": {"population": 8, "scenarios": 1},
            "blocks": {"a": {"size": 4, "lower": -5, "upper": 5, "scale": 0.5}},
            "layers": [{"name": "Sub_A", "id": "L1", "task": name, "open": ["a"],
                        "generations": 8}]}
    cur = Curriculum.from_dict(spec)
    run(cur, tmp_path, stop_after_generations=4)
    decl = tasks._DECLS[name]
    with monkeypatch.context() as mp:
        mp.setitem(tasks._DECLS, name, dataclasses.replace(decl, config=_SubConfig(noise=0.02)))
        with pytest.raises(CheckpointError, match=r"tasks\.Sub_A\.noise is 0\.01 there and "
                                                  r"0\.02 here"):
            run(cur, tmp_path)
        os.remove(tmp_path / "run.json")  # the checkpoint itself refuses too
        with pytest.raises(CheckpointError, match=r"checkpoint 4 .* tasks\.Sub_A\.noise"):
            run(cur, tmp_path)
    assert run(cur, tmp_path).completed == ["Sub_A"]


def test_export_latest_of_a_run_started_from_init_params(tmp_path):
    """A run started from parameter files exports with the same start (its identity holds
    their digest); without it, the export is refused and nothing is written."""
    from oll.runner import export_latest

    cur = small_curriculum()
    init = np.array(cur.registry.defaults, np.float64)
    init[0] += 0.25
    run(cur, tmp_path, stop_after_generations=8, init_theta=init)
    with pytest.raises(CheckpointError, match="init"):
        export_latest(cur, str(tmp_path), seed=3)
    assert not (tmp_path / "params").exists()
    out = export_latest(cur, str(tmp_path), seed=3, init_theta=init)
    assert (out["layer"], out["generation"]) == ("Sub_A", 8)

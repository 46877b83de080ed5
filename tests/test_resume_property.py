"""Resume property: a run stopped at ANY checkpoint, or killed at any moment of writing one,
ends bit-identical to the uninterrupted run, also inside a layer that uses, reopens and
seeds from earlier layers (``resume_cases.seeded_curriculum``)."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import resume_cases as rc

from oll import runner
from oll.checkpoint import CheckpointError

HERE = os.path.dirname(os.path.abspath(__file__))
TIMING = {"wall_time", "compile_time", "layer_wall_time"}


def outcome(run_dir):
    """Everything a run leaves that must not depend on interruptions (timings aside)."""
    run_dir = str(run_dir)
    out = {}
    for root, _, files in os.walk(os.path.join(run_dir, "params")):
        for f in files:
            with open(os.path.join(root, f)) as fh:
                out[os.path.relpath(os.path.join(root, f), run_dir)] = fh.read()
    with open(os.path.join(run_dir, "metrics.jsonl")) as fh:
        out["metrics.jsonl"] = [{k: v for k, v in json.loads(line).items() if k not in TIMING}
                                for line in fh]
    with open(os.path.join(run_dir, "results.json")) as fh:
        out["results.json"] = {layer: {k: v for k, v in r.items() if k not in TIMING}
                               for layer, r in json.load(fh).items()}
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("reference")
    result = rc.run(rc.seeded_curriculum(), d)
    assert result.completed == ["Sub_A", "Sub_B", "Joint"]
    return result, outcome(d)


def assert_same(result, run_dir, reference):
    ref, ref_files = reference
    assert result.completed == ref.completed
    assert np.array_equal(result.theta, ref.theta)
    got = outcome(run_dir)
    assert sorted(got) == sorted(ref_files)
    for name in ref_files:
        assert got[name] == ref_files[name], name


# the default suite stops at two checkpoints (the middle and the last but one); -m slow at
# every checkpoint
_DEFAULT_STEPS = {rc.STEPS[len(rc.STEPS) // 2 - 1], rc.STEPS[-2]}


@pytest.mark.parametrize("step", [
    s if s in _DEFAULT_STEPS else pytest.param(s, marks=pytest.mark.slow)
    for s in rc.STEPS[:-1]])
def test_stopped_at_every_checkpoint_resumes_bit_identical(tmp_path, reference, step):
    cur = rc.seeded_curriculum()
    part = rc.run(cur, tmp_path, stop_after_generations=step)
    assert sum(len(v) for v in part.history.values()) == step
    assert_same(rc.run(cur, tmp_path), tmp_path, reference)


class _Crash(Exception):
    pass


@pytest.mark.parametrize("moment", ["items", "finalize"])
def test_exception_while_writing_a_mid_layer_checkpoint(tmp_path, reference, monkeypatch,
                                                        moment):
    """An exception inside orbax's save of a checkpoint of the seeded layer leaves the last
    complete checkpoint in charge; the rerun ends as if nothing happened."""
    import orbax.checkpoint as ocp
    from orbax.checkpoint._src.path import atomicity

    cur = rc.seeded_curriculum()
    calls = {"n": 0}
    target = rc.STEPS.index(24) + 1  # the 6th save: generation 8 of the seeded layer
    owner, attr = ((ocp.handlers.JsonCheckpointHandler, "async_save") if moment == "items"
                   else (atomicity.AtomicRenameTemporaryPath, "finalize"))
    real = getattr(owner, attr)

    async def failing(self, *a, **kw):
        calls["n"] += 1
        if calls["n"] == target:
            raise _Crash(moment)
        return await real(self, *a, **kw)

    with monkeypatch.context() as mp:
        mp.setattr(owner, attr, failing)
        with pytest.raises(_Crash):
            rc.run(cur, tmp_path)
    assert_same(rc.run(cur, tmp_path), tmp_path, reference)


def _driver(run_dir, *args):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run([sys.executable, os.path.join(HERE, "resume_driver.py"),
                           str(run_dir), *map(str, args)], env=env, capture_output=True,
                          text=True, timeout=600, check=False)


def _sigkill_chain(tmp_path, reference, moments):
    """One process per checkpoint, each SIGKILLed while saving (or just after) its step."""
    for step, moment in zip(rc.STEPS, moments):
        p = _driver(tmp_path, step, moment)
        assert p.returncode == -9, (step, moment, p.returncode, p.stdout + p.stderr)
    p = _driver(tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    result = rc.run(rc.seeded_curriculum(), tmp_path)  # finished: reads back, trains nothing
    assert_same(result, tmp_path, reference)


@pytest.mark.slow
def test_sigkill_at_every_checkpoint(tmp_path, reference):
    """SIGKILL at each of the 7 checkpoints in turn, at a different moment of its writing
    (inside the seeded layer too: generations 20, 24, 28)."""
    moments = ("after", "export", "items", "finalize", "after", "finalize", "items")
    assert len(moments) == len(rc.STEPS)
    _sigkill_chain(tmp_path, reference, moments)


@pytest.mark.slow
@pytest.mark.parametrize("moment", ["after", "items", "finalize"])
def test_sigkill_at_every_checkpoint_each_moment(tmp_path, reference, moment):
    _sigkill_chain(tmp_path, reference, [moment] * len(rc.STEPS))


def test_a_resume_on_another_search_is_refused(tmp_path, monkeypatch):
    """The checkpoint records the search it belongs to (frozen base, start, seeds): a layer
    rebuilt on other values, as the old resume bug did (defaults instead of the learned
    store), is refused instead of silently continuing."""
    cur = rc.seeded_curriculum()
    rc.run(cur, tmp_path, stop_after_generations=20)  # 4 generations into Joint
    before = sorted(os.listdir(tmp_path / "checkpoints"))
    real = runner.layer_search

    def on_defaults(curriculum, name, theta, *a, **kw):
        return real(curriculum, name, np.array(curriculum.registry.defaults), *a, **kw)

    with monkeypatch.context() as mp:
        mp.setattr(runner, "layer_search", on_defaults)
        with pytest.raises(CheckpointError, match="would resume on another search"):
            rc.run(cur, tmp_path)
    assert sorted(os.listdir(tmp_path / "checkpoints")) == before


def test_seeds_and_reopen_reach_the_resumed_layer(tmp_path, reference):
    """What the property protects: the seeded layer's base holds Sub_A/Sub_B's learned
    values, and its seam block starts at a's (not at the defaults)."""
    cur = rc.seeded_curriculum()
    rc.run(cur, tmp_path, stop_after_generations=20)
    seen = {}
    real = runner.layer_search

    def spy(curriculum, name, theta, *a, **kw):
        opt, state = real(curriculum, name, theta, *a, **kw)
        seen[name] = opt.problem
        return opt, state

    runner.layer_search = spy
    try:
        rc.run(cur, tmp_path)
    finally:
        runner.layer_search = real
    reg, problem = cur.registry, seen["Joint"]
    learned_a = reg.read_param_files([str(tmp_path / "params" / "Sub_A.txt")])
    a = reg.block_slice("a")
    assert np.array_equal(problem.base[a], learned_a[a])
    assert not np.allclose(problem.base[a], reg.defaults[a])
    seam = reg.block_slice("seam")
    assert np.allclose(problem.base[seam], np.clip(learned_a[a][:2], -3, 3))


ROBOT = {
    "name": "resume_robot",
    "layer_defaults": {"population": 4, "scenarios": 2},
    "blocks": {"kick_fast": {"size": 33}, "kick_fast_pos": {"names": ["x_offset", "y_offset"]}},
    "layers": [
        {"name": "Kick_Pos", "id": "L1", "task": "kick_fast_primitive",
         "open": ["kick_fast_pos"], "generations": 2},
        {"name": "Kick_Pose", "id": "L2", "task": "kick_fast_primitive", "uses": ["Kick_Pos"],
         "open": ["kick_fast"], "reopen": ["kick_fast_pos"], "generations": 2},
    ],
}


@pytest.mark.slow
def test_robot_layer_with_uses_resumes_at_every_checkpoint(tmp_path):
    """The same property on MJX: a kick layer that uses and reopens an earlier one, stopped
    at each of its checkpoints, ends bit-identical to the uninterrupted run."""
    from oll.curriculum import Curriculum
    from oll.runner import run_curriculum
    from oll.tasks import provided_blocks

    cur = Curriculum.from_dict(ROBOT, blocks=provided_blocks(list(ROBOT["blocks"])))

    def go(d, **kw):
        return run_curriculum(cur, str(d), seed=1, checkpoint_every=1, progress=False,
                              tensorboard=False, **kw)

    full = go(tmp_path / "full")
    ref = (full, outcome(tmp_path / "full"))
    for step in (1, 2, 3):
        d = tmp_path / f"stop{step}"
        assert sum(len(v) for v in go(d, stop_after_generations=step).history.values()) == step
        assert_same(go(d), d, ref)

"""A time limit or SIGTERM stops training between epochs, right after a checkpoint; the same
call again resumes without losing or repeating a generation (oll/deadline.py)."""
import os
import signal

import numpy as np
import pytest

from oll.config import ConfigError, check_values
from oll.deadline import Deadline
from oll.stage import concurrent_groups
from test_resume import run, small_curriculum, strip


class Clock:
    """A clock the test sets."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_deadline_waits_for_the_epoch_estimate():
    clock = Clock()
    d = Deadline(100.0, clock=clock)
    assert not d.expired() and d.left() == 100.0
    clock.now = 150.0
    assert not d.expired()  # the call's first epoch always runs
    clock.now = 0.0
    d.epoch_done(30.0)
    clock.now = 69.0
    assert not d.expired()  # 69 + 30 <= 100: one more epoch fits
    clock.now = 71.0
    assert d.expired() and d.reason == "time limit"
    assert not Deadline(None, clock=clock).expired()
    for bad in (0, -1.0):
        with pytest.raises(ValueError, match="time limit must be > 0"):
            Deadline(bad)


def test_deadline_holds_work_the_epochs_do_not_show():
    clock = Clock()
    d = Deadline(100.0, clock=clock)
    assert d.holds(99.0) and not d.holds(101.0) and d.reason == "time limit"
    assert d.expired() and not d.holds(0.0)  # stays stopped
    d = Deadline(100.0, clock=clock)
    d.epoch_done(30.0)
    clock.now = 10.0
    assert d.holds(60.0) and not d.holds(61.0)  # 10 + 61 + 30 > 100
    assert Deadline(None, clock=clock).holds(1e9)


def test_sigterm_asks_for_a_stop_instead_of_killing():
    before = signal.getsignal(signal.SIGTERM)
    with Deadline(catch_sigterm=True) as d:
        assert not d.expired()
        os.kill(os.getpid(), signal.SIGTERM)
        assert d.expired() and d.reason == "SIGTERM"
    assert signal.getsignal(signal.SIGTERM) is before  # disarmed on exit


class EpochsThenStop(Deadline):
    """Expires after ``n`` epochs (a time limit reached, without waiting for it)."""

    def __init__(self, n):
        super().__init__()
        self.n = n

    def epoch_done(self, seconds):
        self.n -= 1
        if self.n <= 0:
            self.reason = "time limit"


@pytest.mark.parametrize("concurrent", [
    True,  # Sub_A + Sub_B in one program (oll.stage), then Joint alone (oll.runner)
    pytest.param(False, marks=pytest.mark.slow),  # one layer at a time throughout
])
def test_stopped_run_resumes_bit_identical(tmp_path, concurrent):
    """Stops inside the first stage, inside the later layer that builds on it, and resumes
    each time to the uninterrupted run's parameters, metrics and files."""
    cur = small_curriculum()
    if concurrent:
        assert any(len(g) > 1 for g in concurrent_groups(cur, list(cur.order)))
    full = run(cur, tmp_path / "full", concurrent=concurrent)
    part = run(cur, tmp_path / "part", concurrent=concurrent, deadline=EpochsThenStop(2))
    assert part.stopped == "time limit" and len(part.completed) < 3
    steps = sorted(int(s) for s in os.listdir(tmp_path / "part" / "checkpoints") if s.isdigit())
    rows = (tmp_path / "part" / "metrics.jsonl").read_text().splitlines()
    assert steps and len(rows) == 8 * (2 if concurrent else 1)  # 2 epochs of 4, checkpointed
    part = run(cur, tmp_path / "part", concurrent=concurrent, deadline=EpochsThenStop(2))
    assert part.stopped == "time limit" and len(part.completed) in (1, 2)  # a later layer
    part = run(cur, tmp_path / "part", concurrent=concurrent)
    assert part.stopped is None and part.completed == full.completed
    assert np.array_equal(part.theta, full.theta)
    assert strip(part.history) == strip(full.history)
    rows = (tmp_path / "part" / "metrics.jsonl").read_text().splitlines()
    assert len(rows) == 12 + 12 + 8  # no generation lost or logged twice
    assert (tmp_path / "part/params/all.txt").read_text() == \
        (tmp_path / "full/params/all.txt").read_text()


def test_time_limit_config_value_is_checked():
    check_values({"time_limit_s": None})
    check_values({"time_limit_s": 540})
    for bad in (0, -5, "10", True, float("nan")):
        with pytest.raises(ConfigError, match="time_limit_s must be"):
            check_values({"time_limit_s": bad})


def _train_in(cwd, run_dir, *extra):
    """scripts/train.py from another working directory (where hydra makes its own)."""
    import subprocess
    import sys

    from test_resume import ROOT, SMALL

    return subprocess.run([sys.executable, os.path.join(ROOT, "scripts/train.py"),
                           f"run_dir={run_dir}", "progress=false", "tensorboard=false",
                           "checkpoint_every=5", *SMALL, *extra],
                          cwd=cwd, capture_output=True, text=True, timeout=600)


def test_train_script_stops_at_its_time_limit(tmp_path):
    """scripts/train.py time_limit_s: the first epoch always runs, then the limit stops it;
    the same command without the limit finishes the run. hydra's own run directory
    (runs/<curriculum>/<overrides>, made before main) is removed again when run_dir is
    elsewhere and it stayed empty."""
    work, run_dir = tmp_path / "cwd", tmp_path / "run"
    work.mkdir()
    r = _train_in(work, run_dir, "budget.generations=20", "time_limit_s=0.001")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "stopped by the time limit after a checkpoint" in r.stdout
    assert not (run_dir / "params" / "all.txt").exists()
    r = _train_in(work, run_dir, "budget.generations=20")
    assert r.returncode == 0 and (run_dir / "params" / "all.txt").exists(), r.stdout + r.stderr
    left = [str(p.relative_to(work)) for p in work.rglob("*") if p.is_dir()]
    assert all(p in ("runs", "runs/synthetic") for p in left), left  # no runs/synthetic/<...>

"""A study on a robot task (MJX, CPU): with each run's population evaluated on its own
(``merge_evaluations=False``) every run is bit-identical to training it alone; merged into
one batch (the GPU default) the runs agree to float32 rounding. Slow: three MJX compiles."""
import os

import numpy as np
import pytest
import yaml

from oll.curriculum import Curriculum
from oll.runner import run_curriculum
from oll.study import run_study
from oll.tasks import provided_blocks

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAYER = "Kick_Fast_Primitive"


def tiny():
    with open(os.path.join(ROOT, "configs/curriculum/oll2014.yaml")) as f:
        spec = yaml.safe_load(f)
    for layer in spec["layers"]:
        layer.update(generations=3, population=4, scenarios=2)
    return Curriculum.from_dict(spec, blocks=provided_blocks(list(spec["blocks"])))


def _trace(rows):
    return [(r["best"], r["mean"], r["sigma"], r["spread"]) for r in rows]


@pytest.mark.slow
def test_kick_study_matches_runs_alone(tmp_path):
    cur = tiny()
    own = run_study({"default": cur}, LAYER, [0, 1], str(tmp_path / "own"), checkpoint_every=2,
                    merge_evaluations=False)
    merged = run_study({"default": cur}, LAYER, [0, 1], str(tmp_path / "merged"),
                       checkpoint_every=2)
    for seed in (0, 1):
        alone = run_curriculum(cur, str(tmp_path / f"s{seed}"), layers=[LAYER], seed=seed,
                               progress=False, tensorboard=False, checkpoint_every=3)
        rows = alone.history[LAYER]
        assert _trace(rows) == _trace(own.history[f"default/s{seed}"])
        np.testing.assert_allclose(np.array(_trace(rows)),
                                   np.array(_trace(merged.history[f"default/s{seed}"])),
                                   rtol=1e-4, atol=1e-5)

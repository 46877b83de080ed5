"""The curriculum and run settings shared by the resume property tests and their SIGKILL
driver (``tests/resume_driver.py``): the analytic benchmark cut to 8 + 8 + 12 generations,
whose last layer uses both earlier layers, reopens a seam of each and seeds its new block
from one of them, so a resume that rebuilt that layer on the defaults would show."""
import os

from oll.curriculum import Curriculum
from oll.runner import run_curriculum

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GENERATIONS = (8, 8, 12)
EVERY = 4
STEPS = tuple(range(EVERY, sum(GENERATIONS) + 1, EVERY))  # every checkpoint of the run
LAYER_ENDS = (8, 16, 28)


def seeded_curriculum():
    cur = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    spec = dict(cur.spec)
    layers = [dict(layer, generations=g, population=8)
              for layer, g in zip(spec["layers"], GENERATIONS)]
    layers[2]["seeds"] = [{"from": "a", "to": "seam"}]  # seam.p0/p1 start at a.p0/p1
    spec["layers"] = layers
    return Curriculum.from_dict(spec)


def run(cur, run_dir, **kw):
    return run_curriculum(cur, str(run_dir), seed=3, checkpoint_every=EVERY, progress=False,
                          tensorboard=False, **kw)

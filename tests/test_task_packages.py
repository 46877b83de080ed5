"""The task packages (``task_packages`` in configs/config.yaml, ``oll.tasks``): the library
default, a package of one's own found through the config, and one-line refusals."""
import os
import subprocess
import sys

import pytest

from oll import tasks
from oll.config import ConfigError, check_config

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PACKAGE = '''
"""A task package of a test: one plain factory task."""
import jax.numpy as jnp

from oll.tasks import Task, register


@register("own_square")
def make(curriculum, layer, target=1.0):
    H = curriculum.info[layer.name].H

    def evaluate(theta, key):
        return -jnp.sum((theta[H] - target) ** 2), {}

    return Task("own_square", evaluate)
'''

CURRICULUM = """name: own
blocks: {x: {size: 3, lower: -2, upper: 2, scale: 0.5}}
layers:
  - {name: Own, id: L1, task: own_square, open: [x], generations: 4, population: 4}
"""


@pytest.fixture
def own_package(tmp_path, monkeypatch):
    (tmp_path / "own_tasks").mkdir()
    (tmp_path / "own_tasks" / "__init__.py").write_text(PACKAGE)
    (tmp_path / "curriculum").mkdir()
    (tmp_path / "curriculum" / "own.yaml").write_text(CURRICULUM)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    tasks.set_task_packages(None)
    tasks._FACTORIES.pop("own_square", None)
    sys.modules.pop("own_tasks", None)


def test_the_library_default_and_the_config_default_agree():
    import yaml

    with open(os.path.join(ROOT, "configs", "config.yaml")) as f:
        cfg = yaml.safe_load(f)
    assert tuple(cfg["task_packages"]) == tasks.TASK_PACKAGES == tasks.task_packages()
    with open(os.path.join(ROOT, "configs", "study.yaml")) as f:
        assert tuple(yaml.safe_load(f)["task_packages"]) == tasks.TASK_PACKAGES


def test_a_package_of_ones_own_is_where_tasks_are_found(own_package):
    assert "own_square" not in tasks.available()
    tasks.set_task_packages(["oll.synthetic", "own_tasks"])
    assert "own_square" in tasks.available() and "synthetic_sub" in tasks.available()
    assert tasks.task_packages() == ("oll.synthetic", "own_tasks")


def test_train_passes_the_config_key(own_package):
    """scripts/train.py hands ``task_packages`` to oll.tasks before building anything."""
    from test_bad_input import _load_script, compose

    train = _load_script("train")
    cfg = compose(["task_packages=[oll.synthetic,own_tasks]", "curriculum=own",
                   f"hydra.searchpath=[file://{own_package}]"], own_package / "run")
    result = train.train(cfg)
    assert result.completed == ["Own"] and result.cards == []
    assert (own_package / "run" / "params" / "all.txt").is_file()


@pytest.mark.parametrize("value, fragment", [
    (["oll.synthetic", "no_such_pkg.tasks"],
     "task_packages: no importable module 'no_such_pkg.tasks'"),
    ([], "task_packages must be a non-empty list of module names"),
    ("envs.tasks", "task_packages must be a non-empty list"),
])
def test_bad_task_packages_are_one_line_config_errors(value, fragment):
    with pytest.raises(ConfigError) as ei:
        check_config({"task_packages": value})
    assert fragment in str(ei.value) and "\n" not in str(ei.value)


def test_the_library_refuses_a_missing_package():
    with pytest.raises(tasks.TaskError, match=r"task package\(s\) \['nope_pkg'\] cannot"):
        tasks.set_task_packages(["oll.synthetic", "nope_pkg"])
    assert tasks.task_packages() == tasks.TASK_PACKAGES


def test_eval_layer_refuses_a_missing_package_in_one_line():
    p = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "eval_layer.py"),
                        "--layer", "Kick_Fast_Primitive", "--task-packages", "nope_pkg"],
                       check=False, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert p.returncode != 0
    assert p.stderr.strip().splitlines()[-1].startswith("error: --task-packages: task "
                                                        "package(s) ['nope_pkg']")

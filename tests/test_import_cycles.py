"""The robot and its world import each other in no cycle: ``envs.field`` takes the robot's
geom names from ``envs.nao.colliders`` and never imports ``envs.nao.model`` (which builds a
world on the field), at module level or inside a function, and the package ``envs.nao``
imports its API on first use, so reaching ``envs.nao.colliders`` does not run the model.
Each module imports alone in a fresh interpreter."""
import ast
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def imported_modules(path) -> set:
    """Every module a file imports, anywhere in it (function-local imports included)."""
    with open(path) as f:
        tree = ast.parse(f.read())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return out


def test_field_does_not_import_the_model():
    mods = imported_modules(os.path.join(ROOT, "envs", "field.py"))
    assert "envs.nao.model" not in mods, sorted(mods)
    assert "envs.nao.colliders" in mods
    assert "envs.field" not in imported_modules(os.path.join(ROOT, "envs", "nao",
                                                             "colliders.py"))


@pytest.mark.parametrize("module", ["envs.field", "envs.nao.model", "envs.nao.colliders",
                                    "envs.nao"])
def test_each_module_imports_alone(module):
    code = (f"import sys, {module}; "
            "print('envs.nao.model' in sys.modules, 'envs.field' in sys.modules)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=ROOT, timeout=300, check=False)
    assert p.returncode == 0, p.stderr[-2000:]
    model_loaded, field_loaded = p.stdout.split()
    if module == "envs.field":
        assert model_loaded == "False"  # the field alone does not pull in the robot
    if module in ("envs.nao.colliders", "envs.nao"):
        assert (model_loaded, field_loaded) == ("False", "False")

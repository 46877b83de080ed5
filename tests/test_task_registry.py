"""Task declarations (oll.tasks + envs.tasks): typed options, resolved configs for a run's
identity (cheap, flat, JSON-able, defaults included), and the blocks the tasks provide."""
import json

import numpy as np
import pytest
import yaml

from oll import tasks
from oll.curriculum import Curriculum

CUR = "configs/curriculum/oll2014.yaml"


def _load(path):
    with open(path) as f:
        return yaml.safe_load(f)


def test_resolved_config_is_flat_json_with_defaults_and_builds_nothing():
    from envs.tasks import common

    before = common._world.cache_info().currsize
    cfg = tasks.resolved_config("kick_fast_primitive")
    assert common._world.cache_info().currsize == before  # no model was built
    assert json.loads(json.dumps(cfg)) == cfg
    assert all(not isinstance(v, dict) for v in cfg.values())
    assert cfg["seconds"] == 3.0 and cfg["pos_block"] == "kick_fast_pos"
    assert cfg["physics.iterations"] == 4 and cfg["clearance"] == 0.015
    changed = tasks.resolved_config("kick_fast_primitive", physics={"iterations": 1}, seconds=2)
    assert {k for k in cfg if cfg[k] != changed[k]} == {"physics.iterations", "seconds"}
    assert changed["seconds"] == 2.0 and isinstance(changed["seconds"], float)
    g = tasks.resolved_config("getup_back_primitive")
    assert g["face_down"] is False and g["window"] == 4.0 and g["block"] == "getup_back"


def test_bad_options_name_the_task_and_its_fields():
    with pytest.raises(tasks.TaskOptionError, match=r"'kick_high_primitive'.*unknown task "
                                                     r"option.*\['secs'\].*'seconds'"):
        tasks.resolved_config("kick_high_primitive", secs=1.0)
    with pytest.raises(tasks.TaskOptionError, match="'seconds' must be float"):
        tasks.resolved_config("kick_high_primitive", seconds="long")
    with pytest.raises(tasks.TaskOptionError, match="'face_down' must be bool"):
        tasks.resolved_config("getup_front_primitive", face_down=1)
    with pytest.raises(ValueError, match="unknown physics option.*'dt'"):
        tasks.resolved_config("getup_front_primitive", physics={"dt": 0.01})
    # a physics option has its default's type: "false" (a string) would read as true
    with pytest.raises(ValueError, match=r"sole_spheres='false' must be bool"):
        tasks.resolved_config("getup_front_primitive", physics={"sole_spheres": "false"})
    with pytest.raises(ValueError, match=r"iterations=2.5 must be int"):
        tasks.resolved_config("kick_fast_primitive", physics={"iterations": 2.5})
    assert tasks.resolved_config("kick_fast_primitive", physics={"timestep": 0.004, "iterations": 2,
                                                                  "sole_spheres": False})
    with pytest.raises(tasks.TaskOptionError, match="'synthetic_sub'.*unknown task option.*"
                                                     r"'blok'.*known options: \['block'"):
        tasks.resolved_config("synthetic_sub", blok="a", target_seed=1)
    with pytest.raises(tasks.TaskError, match="not implemented; available tasks"):
        tasks.resolved_config("no_such_task")


def _default_package_tasks() -> list[str]:
    """The tasks declared by the default task packages (``tasks.TASK_PACKAGES``), whatever
    other robot packages (the T1's) a test in the same worker registered meanwhile."""
    def default(module):
        return any(module == p or module.startswith(p + ".") for p in tasks.TASK_PACKAGES)

    return [name for name, decl in tasks.declarations().items() if default(decl.build.__module__)]


def test_every_declared_task_opens_blocks_of_the_curriculum():
    spec = _load(CUR)
    used = {l["task"]: l for l in spec["layers"]}
    names = _default_package_tasks()
    assert "kick_fast_behavior" in names and "walk_sprint" in names
    for name in names:
        cfg = tasks.configure(name)
        assert set(cfg.blocks()) <= set(spec["blocks"]), name
        # a primitive opens its blocks; a behaviour reopens them (PLLR, CILB) or reads them
        # from a layer it uses
        layer = used[name]
        by_name = {l["name"]: l for l in spec["layers"]}
        reach = set(layer.get("open", [])) | set(layer.get("reopen", []))
        for u in layer.get("uses", []):
            reach |= set(by_name[u].get("open", []))
        assert set(cfg.blocks()) <= reach, name


def test_walk_blocks_get_real_bounds_and_kick_offsets_are_capped():
    from envs import walk

    spec = _load(CUR)
    cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
    reg = cur.registry
    lo, hi, sc = walk.walk_bounds(0)
    for block in ("walk_goto", "walk_sprint", "walk_dribble", "walk_approach"):
        b = reg.blocks[block]
        assert b.names == walk.WALK_PARAM_NAMES
        np.testing.assert_allclose(b.lower, lo) and np.testing.assert_allclose(b.upper, hi)
        np.testing.assert_allclose(b.scales, sc)
        assert np.all(b.lower <= b.defaults) and np.all(b.defaults <= b.upper)
    assert reg.blocks["walk_goto"].defaults[walk.WALK_PARAM_NAMES.index("walk_height")] > 100
    for block in ("kickoff_touch_pos", "kickoff_kick_pos", "kick_fast_pos", "kick_long_pos",
                  "kick_high_pos", "kick_low_pos"):
        b = reg.blocks[block]
        assert b.upper[b.names.index("x_offset")] == -0.13, block


def test_command_line_options_parse_bools_numbers_and_strings():
    from envs.tasks.build import parse_option

    assert parse_option("sole_spheres=false") == ("sole_spheres", False)
    assert parse_option("stratified=True") == ("stratified", True)
    assert parse_option("iterations=2") == ("iterations", 2)
    assert parse_option("timestep=0.004") == ("timestep", 0.004)
    assert parse_option("course=heldout") == ("course", "heldout")
    with pytest.raises(SystemExit, match="--physics wants key=value"):
        parse_option("sole_spheres")

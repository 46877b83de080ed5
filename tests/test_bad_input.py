"""Bad input never passes silently: every case is one error of a known class whose message
names the place (config key, file, file:line:col), and no file changes on disk.

Tables, one per entry point: ``scripts/train.py`` (in-process, on a hydra-composed config
exactly as ``@hydra.main`` hands it over, plus two subprocess runs for the CLI's one-line
exit), curriculum files, parameter files (the training registry, the skills' reader and
``scripts/evaluate.py --params``), skill files, and the ``LayerOptimizer`` constructor.
"""
import hashlib
import importlib.util
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from envs.skills import compiler as C
from envs.skills import language as L
from envs.skills.paramfile import read_param_file_locs
from oll.config import ConfigError
from oll.curriculum import Curriculum, CurriculumError
from oll.curriculum import main as curriculum_main
from oll.optimize import LayerOptimizer, OptimizerError, Problem
from oll.params import ParamBlock, ParamError, Registry

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG_DIR = os.path.join(ROOT, "configs")
SYNTHETIC = os.path.join(CONFIG_DIR, "curriculum", "synthetic.yaml")


def snapshot(root) -> dict:
    """{relative path: sha256} of every file under ``root`` (empty folders count too)."""
    out = {}
    for folder, dirs, files in os.walk(root):
        rel = os.path.relpath(folder, root)
        if not dirs and not files:
            out[rel + "/"] = ""
        for name in files:
            with open(os.path.join(folder, name), "rb") as f:
                out[os.path.join(rel, name)] = hashlib.sha256(f.read()).hexdigest()
    return out


def _load_script(name):
    spec = importlib.util.spec_from_file_location(f"_script_{name}",
                                                  os.path.join(ROOT, "scripts", f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def train_script():
    return _load_script("train")


def compose(overrides, run_dir):
    """The config ``@hydra.main`` would hand ``train``: composed, hydra's runtime set (so
    group files can be named), the ``hydra`` section removed."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import open_dict

    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        cfg = hydra_compose("config", return_hydra_config=True, overrides=[
            f"run_dir={run_dir}", "progress=false", "tensorboard=false", *overrides])
    HydraConfig.instance().set_config(cfg)
    with open_dict(cfg):
        del cfg["hydra"]
    return cfg


# -- scripts/train.py -------------------------------------------------------------------------
with open(SYNTHETIC) as _f:
    SYNTH_TEXT = _f.read()
CURRICULUM_FILES = {  # group files put on hydra's search path (tmp/curriculum/<name>.yaml)
    "empty": "",
    "listy": "- a\n- b\n",
    "lots": SYNTH_TEXT.replace("generations: 150", "generations: lots", 1),
    "layermap": "name: x\nblocks: {a: {size: 2}}\nlayers: {A: {task: t, open: [a]}}\n",
    "scen0": SYNTH_TEXT.replace("scenarios: 2", "scenarios: 0"),
}
PARAM_FILES = {  # init_params inputs (tmp/<name>.txt) for the synthetic registry
    "unknown": b"a.p0\t0.5\na.p00\t1\n",
    "dup": b"a.p0\t0.5\na.p0\t0.7\n",
    "nan": b"a.p0\tnan\n",
    "binary": b"a.p0\t0.5\n\x00\x01\x02",
    "latin1": b"# caf\xe9\na.p0\t0.5\n",
    "bounds": b"a.p0\t99\n",
}

TRAIN_CASES = [
    # unknown keys ('+' lets hydra add any key)
    (["+foo=1"], ConfigError, "unknown config key(s) foo:"),
    (["+budget.scenarioz=1"], ConfigError, "budget.scenarioz (closest: budget.scenarios"),
    (["+optimizer.sigma=2"], ConfigError, "unknown config key(s) optimizer.sigma"),
    # budget
    (["budget.scenarios=0"], ConfigError, "budget.scenarios must be an integer >= 1"),
    (["budget.scenarios=-1"], ConfigError, "budget.scenarios must be an integer >= 1"),
    (["budget.scenarios=1.5"], ConfigError, "budget.scenarios must be an integer >= 1"),
    (["budget.population=1"], ConfigError, "budget.population must be an integer >= 2"),
    (["budget.generations=0"], ConfigError, "budget.generations must be an integer >= 1"),
    (["budget.generations=lots"], ConfigError, "budget.generations must be an integer"),
    (["checkpoint_every=0"], ConfigError, "checkpoint_every must be an integer >= 1, got 0"),
    (["checkpoint_every=-1"], ConfigError, "checkpoint_every must be an integer >= 1, got -1"),
    # optimizer
    (["optimizer.std_init=-1"], ConfigError, "optimizer.std_init must be a finite number > 0"),
    (["optimizer.std_init=0"], ConfigError, "optimizer.std_init must be a finite number > 0"),
    (["optimizer.std_init=nan"], ConfigError, "optimizer.std_init must be a finite number > 0"),
    (["optimizer.std_init=inf"], ConfigError, "optimizer.std_init must be a finite number > 0"),
    (["optimizer.bound_penalty=-1"], ConfigError, "optimizer.bound_penalty must be a finite"),
    (["optimizer.bound_penalty=inf"], ConfigError, "optimizer.bound_penalty must be a finite"),
    (["optimizer.strategy=CMA_EZ"], ConfigError, "optimizer.strategy 'CMA_EZ' is no evosax"),
    # run settings
    (["seed=abc"], ConfigError, "seed must be an integer in [0, 2**32), got 'abc'"),
    (["seed=-1"], ConfigError, "seed must be an integer in [0, 2**32)"),
    (["seed=4294967296"], ConfigError, "seed must be an integer in [0, 2**32)"),
    (["devices=0"], ConfigError, "devices must be an integer >= 1 or 'all', got 0"),
    (["devices=some"], ConfigError, "devices must be an integer >= 1 or 'all'"),
    (["devices=4096"], OptimizerError, "devices=4096: "),
    (["select=worst"], ConfigError, "select must be 'mean' or 'best', got 'worst'"),
    (["task_packages=[oll.synthetic,no_such_pkg]"], ConfigError,
     "task_packages: no importable module 'no_such_pkg'"),
    (["task_packages=[]"], ConfigError, "task_packages must be a non-empty list"),
    (["agent_card=yes"], ConfigError, "agent_card must be 'none', 'quick' or 'full'"),
    (["resume=maybe"], ConfigError, "resume must be true or false"),
    (["concurrent_layers=maybe"], ConfigError, "concurrent_layers must be true or false"),
    (["layers=[Sub_C]"], ConfigError, "layers: unknown layer 'Sub_C'; closest: Sub_B"),
    (["variant=nope"], CurriculumError, "synthetic.yaml: curriculum 'synthetic' has no variant"),
    # curriculum group files
    (["curriculum=empty"], CurriculumError, "empty.yaml: curriculum has no layers"),
    (["curriculum=listy"], CurriculumError, "listy.yaml: a curriculum is a mapping"),
    (["curriculum=lots"], CurriculumError,
     "lots.yaml: layer 'Sub_A': generations must be an integer >= 1, got 'lots'"),
    (["curriculum=layermap"], CurriculumError, "layermap.yaml: layers: expected a list"),
    (["curriculum=scen0"], CurriculumError, "scen0.yaml: layer 'Sub_A': scenarios must be"),
    # init_params
    (["init_params=[{tmp}/missing.txt]"], ParamError,
     "missing.txt: cannot read the parameter file"),
    (["init_params=[{tmp}/unknown.txt]"], ParamError,
     "unknown.txt:2:1: unknown parameter 'a.p00'; closest: 'a.p0'"),
    (["init_params=[{tmp}/dup.txt]"], ParamError,
     "dup.txt:2:1: parameter 'a.p0' is set twice (first at line 1)"),
    (["init_params=[{tmp}/nan.txt]"], ParamError, "nan.txt:1:6: value 'nan' of a.p0 is not"),
    (["init_params=[{tmp}/binary.txt]"], ParamError, "binary.txt:2:1: binary data"),
    (["init_params=[{tmp}/latin1.txt]"], ParamError, "latin1.txt:1:6: not UTF-8 text"),
    (["init_params=[{tmp}/bounds.txt]"], ParamError, "bounds.txt:1: value of theta.a.p0"),
]


@pytest.mark.parametrize("overrides, cls, fragment", TRAIN_CASES,
                         ids=[" ".join(c[0]) for c in TRAIN_CASES])
def test_train_refuses_bad_config(train_script, tmp_path, overrides, cls, fragment):
    for name, text in CURRICULUM_FILES.items():
        (tmp_path / "curriculum").mkdir(exist_ok=True)
        (tmp_path / "curriculum" / f"{name}.yaml").write_text(text)
    for name, data in PARAM_FILES.items():
        (tmp_path / f"{name}.txt").write_bytes(data)
    run = tmp_path / "run"  # a run folder from before, with a file of its own
    run.mkdir()
    (run / "config_resolved.yaml").write_text("previous run\n")
    before = snapshot(tmp_path)
    cfg = compose([o.format(tmp=tmp_path) for o in overrides]
                  + [f"hydra.searchpath=[file://{tmp_path}]"], run)
    with pytest.raises(SystemExit) as ei:
        train_script.train(cfg)
    msg = str(ei.value.code)
    assert msg.startswith("error: ") and "\n" not in msg, msg
    assert type(ei.value.__cause__) is cls, (type(ei.value.__cause__), msg)
    assert fragment in msg, msg
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("overrides", [
    [],
    ["preset=quick", "optimizer=snes", "devices=all", "seed=4294967295", "select=best",
     "concurrent_layers=true"],
    ["curriculum=oll2014", "optimizer=sep_cma_es", "layers=[GetUp_Front_Primitive]"],
    ["+optimizer.std_min=0.01", "+task_options.body_type=2", "variant=sll", "budget.scenarios=3",
     "budget.population=2", "checkpoint_every=1", "init_params=[a.txt]"],
])
def test_train_check_accepts_good_configs(train_script, tmp_path, overrides):
    """The checks refuse nothing the config files or the library allow."""
    train_script.check(compose(overrides, tmp_path / "run"))


def test_unknown_key_without_plus_is_refused_by_hydra(tmp_path):
    from hydra.errors import ConfigCompositionException

    with pytest.raises(ConfigCompositionException, match="generationz"):
        compose(["generationz=3"], tmp_path / "run")
    assert not os.listdir(tmp_path)


@pytest.mark.parametrize("override, fragment", [
    ("+foo=1", "error: unknown config key(s) foo:"),
    ("budget.scenarios=0", "error: budget.scenarios must be an integer >= 1"),
])
def test_train_script_exits_with_one_line(tmp_path, override, fragment):
    """The CLI: exit status 1, one line on stderr, the run folder never created (hydra's own
    output folder is sent to tmp/hydra)."""
    p = subprocess.run(
        [sys.executable, os.path.join(ROOT, "scripts/train.py"), f"run_dir={tmp_path}/run",
         f"hydra.run.dir={tmp_path}/hydra", override],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False)
    assert p.returncode == 1, p.stdout + p.stderr
    assert p.stderr.strip().splitlines() == [p.stderr.strip()] and fragment in p.stderr
    assert "Traceback" not in p.stdout + p.stderr
    assert not (tmp_path / "run").exists()


# -- curriculum files ---------------------------------------------------------------------------
@pytest.mark.parametrize("data, fragment", [
    (b"", "empty curriculum: expected a mapping with 'blocks' and 'layers'"),
    (b"- a\n- b\n", "a curriculum is a mapping (name, blocks, layers, ...), got a list"),
    (SYNTH_TEXT.replace("generations: 150", "generations: lots", 1).encode(),
     "layer 'Sub_A': generations must be an integer >= 1, got 'lots'"),
    (SYNTH_TEXT.replace("population: 16", "population: 1").encode(),
     "layer 'Sub_A': population must be an integer >= 2, got 1"),
    (SYNTH_TEXT.replace("size: 24", "size: many", 1).encode(),
     "block 'a': size must be an integer >= 1, got 'many'"),
    (SYNTH_TEXT.replace("open: [a]", "open: a", 1).encode(),
     "layer 'Sub_A': open must be a list of names, got 'a'"),
    (b"layers: [abc]\n", "a layer must be a mapping of fields"),
    (b"name: [x\n", ":2:1: not valid YAML"),
    (b"name: caf\xe9\n", "not UTF-8 text"),
    (b"name: x\nlayer: []\n", "unknown top-level key(s) ['layer']"),  # already handled
], ids=["empty", "list", "lots", "pop1", "size", "open-str", "layer-str", "yaml", "latin1",
        "unknown-key"])
def test_curriculum_file_errors_name_the_file(tmp_path, data, fragment):
    path = tmp_path / "cur.yaml"
    path.write_bytes(data)
    before = snapshot(tmp_path)
    with pytest.raises(CurriculumError) as ei:
        Curriculum.from_yaml(str(path))
    assert str(ei.value).startswith(f"{path}") and fragment in str(ei.value), str(ei.value)
    assert "\n" not in str(ei.value)
    assert snapshot(tmp_path) == before


def test_curriculum_cli_reports_a_missing_file(tmp_path, capsys):
    assert curriculum_main([str(tmp_path / "nope.yaml")]) == 2
    assert "nope.yaml: cannot read the curriculum" in capsys.readouterr().err


# -- parameter files ----------------------------------------------------------------------------
# (content, line, col, fragment) for every reader of the one format; None: the file is absent
PARAM_CASES = [
    (None, 0, 0, "cannot read the parameter file: No such file or directory"),
    (b"x.a\t1\nx.a\t2\n", 2, 1, "parameter 'x.a' is set twice (first at line 1)"),
    (b"x.a\t1\n\x00\x00", 2, 1, "binary data (a NUL byte)"),
    (b"x.a\t1\n# r\xe9sum\xe9\n", 2, 4, "not UTF-8 text (byte 0xe9)"),
    (b"x.a\tnan\n", 1, 5, "value 'nan' of x.a is not finite"),
    (b"x.a\t-inf\n", 1, 5, "value '-inf' of x.a is not finite"),
    (b"x.a\t1e400\n", 1, 5, "value '1e400' of x.a is not finite"),
    (b"x.a\tone\n", 1, 5, "expected a number for x.a, found 'one'"),  # already handled
    (b"  x.a\n", 1, 6, "expected a value after parameter name 'x.a'"),  # already handled
    (b"x.a 1 2\n", 1, 7, "expected 'name<TAB>value', got 'x.a 1 2'"),  # already handled
]
PARAM_IDS = ["missing", "dup", "nul", "latin1", "nan", "-inf", "overflow", "word", "novalue",
             "3fields"]


def _write(tmp_path, content, name="p.txt"):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    return path


@pytest.mark.parametrize("content, line, col, fragment", PARAM_CASES, ids=PARAM_IDS)
def test_registry_param_file_errors(tmp_path, content, line, col, fragment):
    reg = Registry([ParamBlock("x", ("a", "b"), [0, 0], [-1, -1], [1, 1], [0.1, 0.1])])
    path = _write(tmp_path, content)
    before = snapshot(tmp_path)
    with pytest.raises(ParamError) as ei:
        reg.read_param_files([str(path)])
    assert (ei.value.file, ei.value.line, ei.value.col) == (str(path), line, col)
    where = f"{path}:{line}:{col}: " if line else f"{path}: "
    assert str(ei.value).startswith(where) and fragment in str(ei.value), str(ei.value)
    assert snapshot(tmp_path) == before


def test_registry_unknown_name_lists_the_closest(tmp_path):
    reg = Registry([ParamBlock("walk", ("step", "height"), [1, 1], [0, 0], [2, 2], [1, 1])])
    path = _write(tmp_path, b"walk.height\t1\nwalk.stepp\t1\n")
    with pytest.raises(ParamError, match=r"p.txt:2:1: unknown parameter 'walk.stepp'; "
                                         r"closest: 'walk.step'"):
        reg.read_param_files([str(path)])


@pytest.mark.parametrize("content, line, col, fragment", PARAM_CASES, ids=PARAM_IDS)
def test_skill_param_file_errors(tmp_path, content, line, col, fragment):
    path = _write(tmp_path, content and content.replace(b"x.a", b"x_a"), "p.params")
    with pytest.raises(L.SkillSyntaxError) as ei:
        read_param_file_locs(str(path))
    assert (ei.value.file, ei.value.line, ei.value.col) == (str(path), line, col)
    assert fragment.replace("x.a", "x_a") in ei.value.message, ei.value.message


@pytest.mark.parametrize("content, line, col, fragment", PARAM_CASES, ids=PARAM_IDS)
def test_evaluate_params_errors(tmp_path, capsys, content, line, col, fragment):
    """``evaluate.py <behaviour> --params F``: rc 2 and one line before anything runs (a
    missing file was skipped silently, rc 0)."""
    path = _write(tmp_path, content, "p.params")
    before = snapshot(tmp_path)
    evaluate = _load_script("evaluate")
    for argv in (["kick_fast", "--params", str(path)], ["walk", f"--params={path}"]):
        assert evaluate.main(argv) == 2
        err = capsys.readouterr().err.strip()
        where = f"{path}:{line}:{col}: " if line else f"{path}: "
        assert err.startswith(f"error: {where}") and fragment in err and "\n" not in err, err
    assert snapshot(tmp_path) == before


def test_evaluate_params_unknown_skill_parameter(tmp_path, capsys):
    path = _write(tmp_path, b"kf_lf_l2\t12\nkf_lf_l22\t3\n", "p.params")
    assert _load_script("evaluate").main(["kick_fast", "--params", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"error: {path}:2:1: unknown parameter kf_lf_l22") and \
        "closest: $kf_lf_l2" in err, err


# -- skill files --------------------------------------------------------------------------------
SKILL = ("PARAM $a lower -10 upper 10 scale 1\n"
         "PARAM $w lower -1 upper 1 scale 0.1\n"
         "STARTSKILL S\n"
         "  ballpose x {x} y 0 end\n"
         "  STARTSTATE\n"
         "    settar EFF_LA1 {target} end\n"
         "    wait {wait} end\n"
         "  ENDSTATE\n"
         "ENDSKILL\n")
OK = {"x": "0", "target": "$a", "wait": "0.2"}
SKILL_CASES = [  # (field changes, line, col, fragment)
    ({"wait": "-1"}, 7, 10, "wait time is -1 s: a keyframe cannot last less than 0 s"),
    ({"wait": "-(0.5)"}, 7, 10, "wait time is -0.5 s"),
    ({"wait": "1e400"}, 7, 10, "number 1e400 is out of range"),
    ({"wait": "$w"}, 7, 10, "wait time at the defaults is -0.5 s"),  # param file: w = -0.5
    ({"target": "1e30"}, 6, 20,
     "number 1e30 is out of range: numbers in a skill lie within +-1e6"),
    ({"target": "-1e400"}, 6, 21, "number 1e400 is out of range"),
    ({"target": "1e5 * 1e5"}, 6, 24, "target of EFF_LA1 is 1e+10, out of range"),
    ({"x": "2e6"}, 4, 14, "number 2e6 is out of range"),
    ({"x": "1e4 * $a * 1e3"}, 4, 23, "ballpose x is 1e+07, out of range"),
    ({"target": "EFF_la2"}, 6, 20, "expected a number, a $parameter or '('"),  # handled
    ({"target": "$b"}, 6, 20, "parameter $b has no declaration"),  # already handled
]


@pytest.mark.parametrize("fields, line, col, fragment", SKILL_CASES,
                         ids=[f"{k}={v}" for c in SKILL_CASES for k, v in c[0].items()])
def test_skill_file_errors_name_file_line_col(tmp_path, fields, line, col, fragment):
    skl = tmp_path / "s.skl"
    skl.write_text(SKILL.format(**{**OK, **fields}))
    params = tmp_path / "s.params"
    params.write_text("a\t1\nw\t-0.5\n")
    before = snapshot(tmp_path)
    with pytest.raises(L.SkillSyntaxError) as ei:
        C.compile_file(L.parse_file(str(skl)), [str(params)])
    assert (ei.value.file, ei.value.line, ei.value.col) == (str(skl), line, col), str(ei.value)
    assert fragment in ei.value.message, ei.value.message
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("bound, col, fragment", [
    ("-1e400", 17, "number 1e400 is out of range"),
    ("-1e5 * 1e5", 21, "lower bound of $a is -1e+10, out of range"),
])
def test_skill_bounds_out_of_range(tmp_path, bound, col, fragment):
    skl = tmp_path / "s.skl"
    skl.write_text(SKILL.format(**OK).replace("lower -10", f"lower {bound}"))
    with pytest.raises(L.SkillSyntaxError) as ei:
        C.compile_file(L.parse_file(str(skl)), [])
    assert (ei.value.line, ei.value.col) == (1, col) and fragment in ei.value.message


def test_skill_param_file_names_checked_against_declarations(tmp_path):
    skl = tmp_path / "s.skl"
    skl.write_text(SKILL.format(**OK))
    params = tmp_path / "s.params"
    params.write_text("a\t1\nw\t0.5\naa\t2\n")
    with pytest.raises(L.SkillSyntaxError) as ei:
        C.compile_file(L.parse_file(str(skl)), [str(params)])
    assert (ei.value.file, ei.value.line, ei.value.col) == (str(params), 3, 1)
    assert "unknown parameter aa" in ei.value.message and "closest: $a" in ei.value.message


# -- the optimiser's own constructor (library API) ----------------------------------------------
@pytest.mark.parametrize("population, options, fragment", [
    (1, {}, "population must be an integer >= 2"),
    (0, {}, "population must be an integer >= 2"),
    (2.5, {}, "population must be an integer >= 2"),
    (8, {"std_init": -1.0}, "std_init must be a finite number > 0, got -1.0"),
    (8, {"std_init": 0.0}, "std_init must be a finite number > 0"),
    (8, {"std_init": float("nan")}, "std_init must be a finite number > 0"),
    (8, {"std_init": float("inf")}, "std_init must be a finite number > 0"),
    (8, {"std_init": "1"}, "std_init must be a finite number > 0, got '1'"),
    (8, {"bound_penalty": -1.0}, "bound_penalty must be a finite number >= 0"),
    (8, {"bound_penalty": float("nan")}, "bound_penalty must be a finite number >= 0"),
    (8, {"strategy": "CMA_EZ"}, "unknown strategy 'CMA_EZ'"),  # already handled
    (8, {"sigma": 1.0}, "unknown optimizer option(s) ['sigma']"),  # already handled
])
def test_layer_optimizer_refuses_bad_settings(population, options, fragment):
    reg = Registry([ParamBlock.uniform("a", 3)])
    problem = Problem(reg, np.arange(3), reg.defaults)
    with pytest.raises(OptimizerError) as ei:
        LayerOptimizer(problem, lambda theta, key: (theta.sum(), {}), population, options)
    assert fragment in str(ei.value), str(ei.value)


# -- run folders (scripts/train.py on a folder that is busy, foreign or broken) -----------
@pytest.fixture(scope="module")
def stopped_run(tmp_path_factory, train_script):
    """A synthetic run stopped after its first checkpoint (4 generations), to copy."""
    from oll.runner import run_curriculum

    d = tmp_path_factory.mktemp("stopped") / "run"
    cfg = compose(["budget.generations=8", "checkpoint_every=4"], d)
    cur = train_script.curriculum_from_cfg(cfg)
    from omegaconf import OmegaConf

    opt = dict(OmegaConf.to_container(cfg.optimizer, resolve=True), devices=cfg.devices)
    run_curriculum(cur, str(d), seed=cfg.seed, checkpoint_every=4, progress=False,
                   tensorboard=False, optimizer=opt, stop_after_generations=4,
                   files={"config_resolved.yaml": OmegaConf.to_yaml(cfg, resolve=True)})
    return d


def _corrupt_meta(run):
    for root, _, files in os.walk(run / "checkpoints" / "4" / "meta"):
        for f in files:
            with open(os.path.join(root, f), "w") as fh:
                fh.write("{not json")


RUN_CASES = [  # (id, overrides, how the folder is spoiled, error class name, fragment)
    ("foreign seed", ["seed=1"], None, "CheckpointError", "belongs to another run: seed"),
    ("foreign budget", ["budget.population=6"], None, "CheckpointError",
     "belongs to another run: curriculum"),
    ("foreign optimizer", ["optimizer.bound_penalty=0.5"], None, "CheckpointError",
     "belongs to another run: optimizer.bound_penalty"),
    ("no identity", [], lambda run: (run / "run.json").unlink() or
     shutil.rmtree(run / "checkpoints"), "CheckpointError", "no run.json or checkpoint"),
    ("corrupt checkpoint", [], lambda run: (run / "run.json").unlink() or _corrupt_meta(run),
     "CheckpointError", "unreadable"),
    ("unknown task option", ["+task_options.foo=1"], None, "TaskOptionError", "foo"),
    ("busy", [], "lock", "RunLockedError", "in use by another training process"),
]


@pytest.mark.parametrize("case", RUN_CASES, ids=[c[0] for c in RUN_CASES])
def test_train_refuses_a_run_folder_without_writing(train_script, stopped_run, tmp_path,
                                                    case):
    """Each refusal is one line, of the expected kind, and leaves every file of the folder
    (its config_resolved.yaml too) exactly as it was."""
    import fcntl

    _, overrides, spoil, cls_name, fragment = case
    run = tmp_path / "run"
    shutil.copytree(stopped_run, run)
    if callable(spoil):
        spoil(run)
    fd = None
    if spoil == "lock":  # another process holds the folder (flock is per open file)
        fd = os.open(run, os.O_RDONLY)
        fcntl.flock(fd, fcntl.LOCK_EX)
    before = snapshot(tmp_path)
    cfg = compose(["budget.generations=8", "checkpoint_every=4", *overrides], run)
    try:
        with pytest.raises(SystemExit) as ei:
            train_script.train(cfg)
    finally:
        if fd is not None:
            os.close(fd)
    msg = str(ei.value.code)
    assert msg.startswith("error: ") and "\n" not in msg, msg
    assert type(ei.value.__cause__).__name__ == cls_name, (type(ei.value.__cause__), msg)
    assert fragment in msg, msg
    assert snapshot(tmp_path) == before

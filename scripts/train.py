"""Train one layer or a whole curriculum with CMA-ES (hydra entry point).

    python scripts/train.py                                   # default: analytic benchmark
    python scripts/train.py variant=cll budget.generations=20
    python scripts/train.py -m variant=seam,sll,cll seed=0,1,2

Each run directory holds the resolved config, orbax checkpoints, metrics.jsonl, TensorBoard
events, learning curves and the learned parameter files (params/<layer>.txt). Running the
same command again resumes from the last checkpoint.
"""
import os

import hydra
from omegaconf import DictConfig, OmegaConf

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs")


def _group_file(group: str) -> str:
    """The file hydra composed config group ``group`` from (config dir or search path), for
    error messages; ``group=<choice>`` where hydra's runtime is not at hand."""
    try:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            rt = HydraConfig.get().runtime
            choice = rt.choices.get(group)
            for src in rt.config_sources:
                path = os.path.join(str(src.path), group, f"{choice}.yaml")
                if src.schema == "file" and os.path.isfile(path):
                    rel = os.path.relpath(path)
                    return path if rel.startswith("..") else rel
            return f"{group}={choice}"
    except (AttributeError, KeyError, TypeError, ValueError):  # only for a message
        pass
    return group


def curriculum_from_cfg(cfg: DictConfig, variant: str | None = None):
    """The Curriculum a config describes (``oll.config.build_curriculum``: budget overrides
    and task options applied; ``variant`` overrides ``cfg.variant``); a malformed curriculum
    raises one CurriculumError naming its file."""
    from oll.config import build_curriculum
    from oll.curriculum import CurriculumError

    node = cfg.get("curriculum")
    spec = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node
    try:
        return build_curriculum(spec, OmegaConf.to_container(cfg.budget, resolve=True),
                                OmegaConf.to_container(cfg.task_options, resolve=True),
                                cfg.variant if variant is None else variant)
    except CurriculumError as e:
        raise CurriculumError(f"{_group_file('curriculum')}: {e}") from None


def check(cfg: DictConfig):
    """Every config key known and every value in range (oll.config), before anything is
    compiled or written; ConfigError otherwise."""
    from oll.config import check_config, train_schema

    check_config(OmegaConf.to_container(cfg, resolve=True), train_schema(CONFIG_DIR))


def train(cfg: DictConfig):
    """Validate the whole config (keys, values, curriculum, layers, parameter files,
    devices), then run; every input error leaves as ``SystemExit("error: ...")`` before the
    run folder is touched. The resolved config is written by ``run_curriculum`` (``files``),
    only once it holds the run folder's lock and has checked the run's identity."""
    from oll.config import ConfigError, check_layers
    from oll.curriculum import CurriculumError
    from oll.params import ParamError
    from oll.tasks import set_task_packages

    try:
        check(cfg)
        set_task_packages(list(cfg.task_packages))
        cur = curriculum_from_cfg(cfg)
        check_layers(cfg.layers, list(cur.order))
        init = cur.registry.read_param_files(list(cfg.init_params)) if cfg.init_params else None
    except (ConfigError, CurriculumError, ParamError) as e:
        raise SystemExit(f"error: {e}") from e
    import jax

    if cfg.distributed.enabled:
        kw = {k: v for k, v in OmegaConf.to_container(cfg.distributed).items()
              if k != "enabled" and v is not None}
        jax.distributed.initialize(**kw)
    jax.config.update("jax_compilation_cache_dir", os.environ.get(
        "JAX_COMPILATION_CACHE_DIR", os.path.expanduser("~/.cache/oll/jax")))
    from oll.checkpoint import CheckpointError
    from oll.deadline import Deadline
    from oll.optimize import OptimizerError, population_sharding
    from oll.runner import run_curriculum
    from oll.tasks import TaskError

    run_dir = cfg.run_dir
    optimizer = dict(OmegaConf.to_container(cfg.optimizer, resolve=True), devices=cfg.devices)
    try:
        population_sharding(cfg.devices)  # as many devices as asked for are visible
        with Deadline(cfg.time_limit_s, catch_sigterm=True) as deadline:
            result = run_curriculum(
                cur, run_dir, seed=cfg.seed, checkpoint_every=cfg.checkpoint_every,
                layers=list(cfg.layers) if cfg.layers else None, init_theta=init,
                resume=cfg.resume, progress=cfg.progress, tensorboard=cfg.tensorboard,
                optimizer=optimizer, select=cfg.select, agent_card=cfg.agent_card,
                concurrent=cfg.concurrent_layers, deadline=deadline,
                files={"config_resolved.yaml": OmegaConf.to_yaml(cfg, resolve=True)})
    except (CurriculumError, ParamError, TaskError, CheckpointError, OptimizerError) as e:
        raise SystemExit(f"error: {e}") from e
    print(f"run directory: {run_dir}")
    for name, r in result.results.items():
        print(f"  {name:<26} best {r['best_fitness']:>10.4g}  (start mean "
              f"{r['initial_mean_fitness']:.4g})  {r['generations']} gens x {r['population']}"
              f"  {r['wall_time']:.1f} s + {r.get('compile_time', float('nan')):.1f} s compile")
        near = r.get("near_bounds", {}).get(r.get("selected"), [])
        if near:
            print(f"  {'':<26} warning: {len(near)} of {r['dim']} stored values within 5 % "
                  f"of a bound: {', '.join(near)}")
    for path in result.cards:
        print(f"card: {path}")
    if result.stopped:
        print(f"stopped by the {result.stopped} after a checkpoint; the same command resumes")
    return result


def drop_unused_hydra_dir(cfg: DictConfig):
    """hydra makes its run directory (``runs/<curriculum>/<overrides>``) before ``main``;
    with ``run_dir`` set elsewhere it stays empty: remove it then (only if empty)."""
    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return
    out = HydraConfig.get().runtime.output_dir
    if os.path.abspath(out) != os.path.abspath(cfg.run_dir) and os.path.isdir(out) \
            and not os.listdir(out):
        os.rmdir(out)


@hydra.main(config_path=CONFIG_DIR, config_name="config", version_base="1.3")
def main(cfg: DictConfig):
    drop_unused_hydra_dir(cfg)
    train(cfg)


if __name__ == "__main__":
    main()

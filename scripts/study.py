"""Run a study: one layer learned by several paradigm variants x seeds in one program.

    python scripts/study.py                                  # analytic benchmark, Figure 4 style
    python scripts/study.py seeds=[0,1] generations=20 preset=quick
    python scripts/study.py curriculum=oll2014 layer=Kick_Fast_Primitive variants=null
    python scripts/study.py --config-name leottau        # SLL / PCLL / CLL / scratch, dribble

The study folder holds results.json, study.md (final fitness, mean +- s.e. per variant),
metrics.jsonl, params/<variant>.s<seed>.txt and curves/study.png; running the same command
again resumes it (``heldout=false`` stops once the generations are done, before the held-out
evaluation, which the same command with ``heldout=true`` then runs). The layers the studied
layer builds on are learned first (seed 0) in <run_dir>/ancestors unless
``train_ancestors=false``. With ``tradeoff:`` set (configs/
leottau.yaml) it also writes tradeoff.json / tradeoff.md / curves/tradeoff.png (oll.tradeoff:
final index against time to threshold).
"""
import os

import hydra
from omegaconf import DictConfig, OmegaConf

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs")


def study(cfg: DictConfig):
    """Check the config, build every variant's curriculum, learn the ancestors, run."""
    from oll.checkpoint import CheckpointError
    from oll.config import (STUDY_CHECKS, ConfigError, build_curriculum, check_config,
                            check_layers, train_schema)
    from oll.curriculum import CurriculumError
    from oll.deadline import Deadline
    from oll.optimize import OptimizerError
    from oll.params import ParamError
    from oll.study import DEFERRED, StudyError, run_ancestors_then_study
    from oll.tasks import TaskError, set_task_packages
    from oll.tradeoff import check_spec, write_tradeoff

    plain = OmegaConf.to_container(cfg, resolve=True)
    try:
        check_config(plain, train_schema(CONFIG_DIR, "study.yaml"), STUDY_CHECKS)
        set_task_packages(plain["task_packages"])
        spec, budget, options = plain["curriculum"], plain["budget"], plain["task_options"]
        variants = plain["variants"] or [None]
        curricula = {v or "default": build_curriculum(spec, budget, options, v)
                     for v in variants}
        check_layers([cfg.layer], list(next(iter(curricula.values())).order))
        first = next(iter(curricula.values()))
        init = first.registry.read_param_files(list(cfg.init_params)) \
            if cfg.init_params else None
        tradeoff = check_spec(plain.get("tradeoff"))
    except (ConfigError, CurriculumError, ParamError, StudyError) as e:
        raise SystemExit(f"error: {e}") from e
    import jax

    jax.config.update("jax_compilation_cache_dir", os.environ.get(
        "JAX_COMPILATION_CACHE_DIR", os.path.expanduser("~/.cache/oll/jax")))
    optimizer = dict(plain["optimizer"], devices=cfg.devices)

    def progress(gen, last):
        if cfg.progress:
            best = {k: round(v["best_so_far"], 4) for k, v in last.items()}
            print(f"generation {gen}: best so far {best}", flush=True)

    try:
        with Deadline(cfg.time_limit_s, catch_sigterm=True) as deadline:
            result = run_ancestors_then_study(
                curricula, cfg.layer, list(cfg.seeds), cfg.run_dir, init_theta=init,
                train_ancestors=cfg.train_ancestors, generations=cfg.generations,
                checkpoint_every=cfg.checkpoint_every, optimizer=optimizer,
                heldout_seed=cfg.heldout_seed, heldout=cfg.heldout, progress_fn=progress,
                deadline=deadline,
                files={"config_resolved.yaml": OmegaConf.to_yaml(cfg, resolve=True)})
    except (CurriculumError, ParamError, TaskError, CheckpointError, OptimizerError,
            StudyError) as e:
        raise SystemExit(f"error: {e}") from e
    print(f"study directory: {cfg.run_dir}")
    if result.stopped == DEFERRED:
        print("generations done, held-out evaluation deferred: the same command with "
              "heldout=true evaluates (e.g. on a CPU)")
        return result
    if result.stopped:
        print(f"stopped by the {result.stopped} after a checkpoint; the same command resumes")
        return result
    with open(os.path.join(cfg.run_dir, "study.md")) as f:
        print(f.read())
    if tradeoff is not None and result.runs:  # performance vs learning speed (oll.tradeoff)
        try:
            write_tradeoff(cfg.run_dir, paradigms={v: c.info[cfg.layer].paradigms
                                                   for v, c in curricula.items()}, **tradeoff)
        except StudyError as e:
            raise SystemExit(f"error: {e}") from e
        with open(os.path.join(cfg.run_dir, "tradeoff.md")) as f:
            print(f.read())
    return result


@hydra.main(config_path=CONFIG_DIR, config_name="study", version_base="1.3")
def main(cfg: DictConfig):
    study(cfg)


if __name__ == "__main__":
    main()

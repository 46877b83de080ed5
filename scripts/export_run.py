"""Parameter files of a run's latest checkpoint, also from inside an unfinished layer.

    python scripts/export_run.py runs/oll2014/layers=[Kick_Fast_Primitive]
    python scripts/export_run.py RUN_DIR --json

A run killed (or out of time) mid-layer has no ``params/<layer>.txt`` yet; this writes
``params/<layer>.g<N>.mean.txt`` / ``.g<N>.best.txt`` and ``curves/<layer>.g<N>.png`` from the
last checkpoint (generation N) so the search so far can be evaluated (``scripts/
eval_layer.py --params ...``) or replayed. It reads the run's ``config_resolved.yaml``,
builds no task and leaves the checkpoints as they are; training the same command resumes.
A run started from ``init_params`` needs those files at the paths it was given (run it
from the directory train.py ran in).
"""
import argparse
import json
import sys


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_dir")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    from oll.checkpoint import CheckpointError
    from oll.config import ConfigError, run_curriculum
    from oll.curriculum import CurriculumError
    from oll.params import ParamError
    from oll.runner import export_latest

    try:
        cfg, cur = run_curriculum(a.run_dir)
        missing = [k for k in ("seed", "optimizer") if k not in cfg]
        if missing:
            raise ConfigError(f"{a.run_dir}/config_resolved.yaml: no {', '.join(missing)} "
                              "(not a train.py config)")
        init = cfg.get("init_params") or []  # paths as train.py was given them (its cwd)
        init = cur.registry.read_param_files(list(init)) if init else None
        out = export_latest(cur, a.run_dir, seed=cfg["seed"],
                            layers=list(cfg["layers"]) if cfg.get("layers") else None,
                            optimizer=cfg["optimizer"],
                            init_theta=init)
    except (CheckpointError, ConfigError, CurriculumError, ParamError) as e:
        raise SystemExit(f"error: {e}")
    if a.json:
        print(json.dumps(out))
    else:
        for name, one in out.get("stage", {}).items():
            if name != out["layer"]:
                print(f"{name}: generation {one['generation']}, best candidate fitness "
                      f"{one['best_fitness']:.4g}")
        if "generation" in out:
            print(f"{out['layer']}: generation {out['generation']}, best candidate fitness "
                  f"{out['best_fitness']:.4g}")
        else:
            print(f"{out['layer']}: {out['note']}")
        for f in out["files"]:
            print(f"  wrote {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

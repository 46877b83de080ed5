"""How a T1 getup fails in MuJoCo C, trial by trial, on the task's own scenarios: never
rising, or rising and toppling (and which way), from ``replay.getup_task(..., trace=True)``,
the same trials ``scripts/eval_layer.py --mujoco-c`` scores.

    python results/t1_getups_gpu/anatomy_c.py PARAMS|library [--layer T1_GetUp_Back]
        [--scenarios 32] [--seed 20261215]

Prints one JSON object: the C score, the counts (never standing, stood then fell forward /
backward, standing at the end), the times of rising and falling, and every trial's
``replay.anatomy``.
"""
import argparse
import contextlib
import io
import json
from pathlib import Path

import numpy as np

T1_CURRICULUM = str(Path(__file__).resolve().parents[2] / "configs/curriculum/t1.yaml")


def summary(rows: list) -> dict:
    """Counts and times over ``replay.anatomy`` rows; the four counts partition the trials
    (a trial that dipped out of standing and ended standing counts as standing)."""
    rose = [r for r in rows if r["first_standing"] is not None]
    fell = [r for r in rose if r["lost"] is not None and not r["standing_at_end"]]
    return {"never_standing": len(rows) - len(rose),
            "stood_then_fell_forward": sum(r["tilt_when_lost"] > 0 for r in fell),
            "stood_then_fell_backward": sum(r["tilt_when_lost"] <= 0 for r in fell),
            "standing_at_end": sum(r["standing_at_end"] for r in rows),
            "first_standing_s": sorted(r["first_standing"] for r in rose),
            "skill_end_s": sorted({r["skill_end"] for r in rows}),
            "standing_before_fall_s": sorted(round(r["lost"] - r["first_standing"], 2)
                                             for r in fell)}


def add_layer_arguments(p, scenarios: int = 32, held_out: bool = False):
    """The arguments these tools share: which layer of which curriculum, its scenarios and
    seed, and task options over the layer's own; ``held_out``: also ``--held-out-seed``, the
    second seed's trials that a tool checks its finding on."""
    if held_out:
        p.add_argument("--held-out-seed", type=int, default=20261216)
    p.add_argument("--curriculum", default=T1_CURRICULUM)
    p.add_argument("--layer", default="T1_GetUp_Back")
    p.add_argument("--scenarios", type=int, default=scenarios)
    p.add_argument("--seed", type=int, default=20261215)
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="a task option over the layer's own (as eval_layer.py's), e.g. "
                        "after_crouch_deg=0")


def tool_parser(doc: str, held_out: bool = False):
    """An ArgumentParser for a tool here: described by the first line of its ``doc``, a
    parameter file, then :func:`add_layer_arguments`."""
    p = argparse.ArgumentParser(description=doc.split("\n")[0])
    p.add_argument("params")
    add_layer_arguments(p, held_out=held_out)
    return p


def build(a):
    """(curriculum, layer, task) of the parsed ``add_layer_arguments``."""
    with contextlib.redirect_stdout(io.StringIO()):
        import jax  # noqa: F401  (mujoco.mjx prints on import)
    from envs.tasks.build import build_layer, parse_option

    cur, layer, _, task = build_layer(a.curriculum, a.layer, scenarios=a.scenarios,
                                      task_options=dict(parse_option(kv, "--option")
                                                        for kv in a.option))
    return cur, layer, task


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("params", help="parameter file, or 'library' for the skill's defaults")
    add_layer_arguments(p)
    a = p.parse_args(argv)
    import jax

    cur, layer, task = build(a)
    if "replay_c" not in task.info:
        raise SystemExit(f"error: task {layer.task!r} has no MuJoCo C replay")
    theta = (cur.registry.defaults if a.params == "library"
             else cur.registry.read_param_files([a.params]))
    out = task.info["replay_c"](np.asarray(theta), jax.random.PRNGKey(a.seed), trace=True)
    rows = out.pop("anatomy")
    print(json.dumps({"params": a.params, "layer": a.layer, "scenarios": a.scenarios,
                      "seed": a.seed, "fitness_c": out["fitness"], **summary(rows),
                      "trials": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

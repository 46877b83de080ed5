"""Build one layer's task from a curriculum file, as the command-line tools do
(``scripts/eval_layer.py``, ``scripts/evaluate.py course``)."""
from __future__ import annotations

import contextlib
import io


def build_layer(curriculum_path: str, layer_name: str, physics: str = "", body_type: int = 0,
                task_options: dict | None = None, **budget):
    """(curriculum, layer, task options, task) of one layer of a curriculum file, with
    ``budget`` overrides (``scenarios=64``, ``population=...``) applied to that layer only and
    ``physics`` given as ``key=value,...`` and ``task_options`` over the layer's own. An
    unknown layer is a ``SystemExit`` naming them."""
    import yaml

    from oll import tasks
    from oll.curriculum import Curriculum

    with open(curriculum_path) as f:
        spec = yaml.safe_load(f)
    names = [l["name"] for l in spec["layers"]]
    if layer_name not in names:
        raise SystemExit(f"error: unknown layer {layer_name!r}; layers: {names}")
    over = {k: v for k, v in budget.items() if v is not None}
    spec["layers"] = [dict(l, **over) if l["name"] == layer_name else l for l in spec["layers"]]
    blocks = tasks.provided_blocks(list(spec.get("blocks") or {}), body_type=body_type)
    cur = Curriculum.from_dict(spec, blocks=blocks)
    layer = cur.layers[layer_name]
    options = {"body_type": body_type, **dict(layer.task_options), **dict(task_options or {})}
    if physics:
        options["physics"] = dict(parse_option(kv, "--physics") for kv in physics.split(","))
    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        task = tasks.make(layer.task, cur, layer, **options)
    return cur, layer, options, task


def parse_option(kv: str, flag: str = "--physics"):
    """``key=value`` with the value as int, float or string (``iterations=1``)."""
    if "=" not in kv:
        raise SystemExit(f"error: {flag} wants key=value pairs, got {kv!r}")
    k, v = kv.split("=", 1)
    for cast in (int, float):
        try:
            return k.strip(), cast(v)
        except ValueError:
            pass
    return k.strip(), v.strip()

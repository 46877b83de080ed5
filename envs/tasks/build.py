"""Build one layer's task from a curriculum file, as the command-line tools do
(``scripts/eval_layer.py``, ``scripts/evaluate.py course``)."""
from __future__ import annotations

import contextlib
import io
import os


def build_layer(curriculum_path, layer_name: str, physics: str = "",
                body_type: int | None = None, task_options: dict | None = None, **budget):
    """(curriculum, layer, task options, task) of one layer of a curriculum file, with
    ``budget`` overrides (``scenarios=64``, ``population=...``) applied to that layer only and
    ``task_options`` over the layer's own, and ``physics`` given as ``key=value,...``; the
    physics options of both merge key by key into the layer's own (``physics`` winning). The
    curriculum is built as ``scripts/train.py`` builds it (``oll.config.build_curriculum``:
    its own ``task_packages`` join the task packages); ``body_type`` (a Nao option) is passed
    to the task only when given. ``curriculum_path`` may instead be an already built
    ``oll.curriculum.Curriculum`` (a run's own, as ``scripts/train.py`` resolved it: its
    layers' task options included). An unknown layer is a ``SystemExit`` naming them."""
    import dataclasses

    from oll import tasks

    over = {k: v for k, v in budget.items() if v is not None}
    if isinstance(curriculum_path, (str, os.PathLike)):
        cur = _curriculum_from_file(curriculum_path, layer_name, over, body_type)
        layer = cur.layers[layer_name]
    else:
        cur = curriculum_path
        if layer_name not in cur.layers:
            raise SystemExit(f"error: unknown layer {layer_name!r}; layers: {list(cur.layers)}")
        layer = cur.layers[layer_name]
        layer = dataclasses.replace(layer, budget=dataclasses.replace(layer.budget, **over))
    own = dict(layer.task_options)
    options = {**own, **dict(task_options or {})}
    if body_type is not None:
        options["body_type"] = body_type
    # physics overrides go over the layer's own physics options key by key
    extra_physics = {**dict((task_options or {}).get("physics") or {}), **parse_physics(physics)}
    if extra_physics:
        options["physics"] = {**dict(own.get("physics") or {}), **extra_physics}
    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        task = tasks.make(layer.task, cur, layer, **options)
    return cur, layer, options, task


def parse_physics(text: str, flag: str = "--physics") -> dict:
    """``key=value,key=value`` (``iterations=1,floor_contacts=legs``) as a dict; "" is {}."""
    return dict(parse_option(kv, flag) for kv in text.split(",")) if text else {}


def parse_option(kv: str, flag: str = "--physics"):
    """``key=value`` with the value as bool (``true``/``false``), int, float or string
    (``iterations=1``)."""
    if "=" not in kv:
        raise SystemExit(f"error: {flag} wants key=value pairs, got {kv!r}")
    k, v = kv.split("=", 1)
    if v.strip().lower() in ("true", "false"):
        return k.strip(), v.strip().lower() == "true"
    for cast in (int, float):
        try:
            return k.strip(), cast(v)
        except ValueError:
            pass
    return k.strip(), v.strip()


def _curriculum_from_file(path, layer_name: str, over: dict, body_type):
    """The curriculum of a file with ``over`` set on ``layer_name`` (which must exist)."""
    import yaml

    from oll.config import build_curriculum

    with open(path) as f:
        spec = yaml.safe_load(f)
    names = [l["name"] for l in spec["layers"]]
    if layer_name not in names:
        raise SystemExit(f"error: unknown layer {layer_name!r}; layers: {names}")
    spec["layers"] = [dict(l, **over) if l["name"] == layer_name else l for l in spec["layers"]]
    return build_curriculum(spec, task_options=None if body_type is None
                            else {"body_type": body_type})

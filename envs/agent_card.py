"""The agent card: what one parameter vector does, behaviour by behaviour, in MuJoCo C.

``agent_card(param_files)`` replays every behaviour of the 2014 agent with the project's
own replay code and measurement, so each number means what it means in training
(``envs.tasks.measure`` through the replays):

- walk: per learned walk set (goto, sprint, positioning, approach), 10 s from a stop at the
  largest command forward, backward, sideways and turning (``envs.walk_cli.run_walk``):
  the mean body-frame velocity reached and falls;
- course: Walk_GoToTarget and Walk_Sprint on the held-out course (``scripts/evaluate.py
  course``): score (Appendix C.1), falls, targets reached;
- getup: GetUp_Front and GetUp_Back from a push, from placed lying and out of walking
  (``envs.skills.cli.evaluate``): time not standing in the 4 s window, standing at the end;
- kick: each kick standing behind the ball (the primitives' trial): kicked, forward
  distance, kick time; and Kick_Fast_Behavior after a walk approach (``scripts/evaluate.py
  agent``): mean fitness, kicks, distance over ``approach_scenarios`` starts;
- kickoff: KickOff_Kick standing: kicked, forward distance, goal.

Missing parameters keep the hand-written defaults, so ``agent_card([])`` is the card of the
hand-written agent. ``quick=True`` measures one command, one start and one kick of each
kind, for tests and CPU previews. ``write_run_card(curriculum, run_dir)`` writes the card of
a completed run into its folder (``agent_card.json``, ``agent_card.md``): registered as the
``envs`` card of ``oll.tasks.write_cards``, which ``scripts/train.py`` calls at the end of a
whole curriculum (``agent_card: quick|full|none``).
"""
from __future__ import annotations

import contextlib
import glob
import io
import json
import os
import re
import tempfile
import time

CURRICULUM = "configs/curriculum/oll2014.yaml"
WALK_COMMANDS = {"forward": (1.0, 0.0, 0.0), "backward": (-1.0, 0.0, 0.0),
                 "sideways": (0.0, 1.0, 0.0), "turn": (0.0, 0.0, 2.0)}
WALK_SETS = {"goto": "default", "sprint": "sprint", "positioning": "positioning",
             "approach": "approach"}
GETUP_STARTS = ("pushed", "lying", "walking")
KICKS = {"kick_fast": None, "kick_long": None, "kick_high": "kick_high_primitive",
         "kick_low": "kick_low_primitive"}


def _merged_param_file(param_files) -> str | None:
    """One file holding every given file's lines in order (later files win), or None."""
    if not param_files:
        return None
    fd, path = tempfile.mkstemp(suffix=".txt", prefix="agent_card_")
    with os.fdopen(fd, "w") as out:
        for p in param_files:
            with open(p) as f:
                out.write(f.read().rstrip("\n") + "\n")
    return path


def _skill_param_file(merged, skill, block, body_type) -> list:
    """A skill parameter file (skill ``$names``) from the merged registry file, or []."""
    if merged is None:
        return []
    from envs.skills.compiler import load_skill
    from envs.tasks.export import skill_values
    from oll.params import read_param_file

    values = {n: v for n, v, _ in read_param_file(merged)}
    out = skill_values(values, load_skill(skill, body_type), block)
    if not out:
        return []
    fd, path = tempfile.mkstemp(suffix=".params", prefix=f"{skill}_")
    with os.fdopen(fd, "w") as f:
        f.write("".join(f"{k}\t{v!r}\n" for k, v in out.items()))
    return [path]


def walk_section(merged, body_type, quick, step_y_ratio=1.0):
    from envs.walk_cli import WalkSim, run_walk, walk_set_params

    sim, out = WalkSim(body_type), {}
    sets = {"goto": "default"} if quick else WALK_SETS
    commands = {"forward": WALK_COMMANDS["forward"]} if quick else WALK_COMMANDS
    for label, set_name in sets.items():
        params = walk_set_params(body_type, set_name, merged, ratio=step_y_ratio)
        row = {}
        for cmd_name, cmd in commands.items():
            with contextlib.redirect_stdout(io.StringIO()):
                r = run_walk(body_type, params, cmd, seconds=10.0, settle=1.0, sim=sim)
            v = r["mean_body_velocity"]
            row[cmd_name] = {"speed": round(abs(v[2] if cmd_name == "turn" else
                                                v[0] if cmd_name in ("forward", "backward")
                                                else v[1]), 4),
                             "falls": r["falls"]}
        out[label] = row
    return out


def course_section(merged, body_type, quick, step_y_ratio=1.0, curriculum=CURRICULUM):
    """The course layers on the held-out course; each is built from ``curriculum`` (a file or
    a run's built curriculum, so a run's own task options count) where it has the layer, else
    from the 2014 curriculum."""
    from envs.tasks.course_cli import evaluate_course

    out = {}
    for layer in ("Walk_GoToTarget",) if quick else ("Walk_GoToTarget", "Walk_Sprint"):
        source = curriculum if _has_layer(curriculum, layer) else CURRICULUM
        r = evaluate_course("forward10" if quick else "heldout", layer,
                            [merged] if merged else [], body_type, curriculum=source,
                            task_options={"step_y_ratio": step_y_ratio})
        out[layer] = {k: r[k] for k in ("course", "score", "falls", "targets_reached",
                                        "targets", "mean_speed")}
    return out


def _has_layer(curriculum, layer: str) -> bool:
    """Whether ``curriculum`` (a file path or a built curriculum) has ``layer``."""
    if isinstance(curriculum, (str, os.PathLike)):
        import yaml

        with open(curriculum) as f:
            return layer in [l.get("name") for l in yaml.safe_load(f).get("layers", [])]
    return layer in curriculum.layers


def getup_section(merged, body_type, quick):
    from envs.skills.cli import evaluate

    out = {}
    for skill in ("getup_front", "getup_back"):
        files = _skill_param_file(merged, skill, skill, body_type)
        rows = {}
        for start in ("pushed",) if quick else GETUP_STARTS:
            with contextlib.redirect_stdout(io.StringIO()):
                met, _, _ = evaluate(skill, body_type, param_files=files, start=start)
            rows[start] = {"time_not_standing": round(met["time_not_standing"], 3),
                           "standing_at_end": bool(met["standing_at_end"])}
        out[skill] = rows
    return out


def kick_section(merged, body_type, quick, approach_scenarios, curriculum=CURRICULUM):
    """Each kick standing behind the ball, then Kick_Fast_Behavior after a walk approach,
    built from ``curriculum`` where it has that layer (else the 2014 curriculum)."""
    from envs.skills.cli import evaluate
    from envs.tasks.agent_cli import evaluate_agent_task

    out = {}
    for skill, task in (("kick_fast", None),) if quick else KICKS.items():
        block = task.replace("_primitive", "") if task else skill
        files = _skill_param_file(merged, "kick_long" if task else skill, block, body_type)
        with contextlib.redirect_stdout(io.StringIO()):
            met, _, _ = evaluate("kick_long" if task else skill, body_type, param_files=files,
                                 task=task)
        out[block] = {k: (bool(met[k]) if k == "kicked" else round(float(met[k]), 3))
                      for k in ("kicked", "dist_forward", "kick_time", "fitness")}
    layer = "Kick_Fast_Behavior"
    r = evaluate_agent_task(layer, [merged] if merged else [], body_type,
                            1 if quick else approach_scenarios,
                            curriculum=curriculum if _has_layer(curriculum, layer) else CURRICULUM)
    out["kick_fast_after_approach"] = {
        k: r["mean"][k] for k in ("fitness", "kick_started", "kicked", "ran_into_ball", "fell",
                                  "dist_forward", "approach_time")}
    out["kick_fast_after_approach"]["scenarios"] = len(r["scenarios"])
    return out


def kickoff_section(merged, body_type):
    from envs.skills.cli import evaluate

    files = _skill_param_file(merged, "kickoff_kick", "kickoff_kick", body_type)
    with contextlib.redirect_stdout(io.StringIO()):
        met, _, _ = evaluate("kickoff_kick", body_type, param_files=files)
    return {"kicked": bool(met["kicked"]), "in_goal": bool(met["in_goal"]),
            "dist_forward": round(float(met["dist_forward"]), 3)}


def agent_card(param_files=(), body_type: int = 0, quick: bool = False,
               approach_scenarios: int = 8, step_y_ratio: float = 1.0,
               curriculum=CURRICULUM) -> dict:
    """The card (see the module docstring) of ``param_files`` over the defaults.
    ``step_y_ratio``: the walk tasks' tie of the sideways to the forward step limit, as the
    walk layers were trained (1, Appendix A's, unless their task options set it).
    ``curriculum`` (a file or a built curriculum) gives the course layers' and the kick
    approach's task options."""
    t0 = time.perf_counter()
    merged = _merged_param_file(list(param_files))
    try:
        card = {"params": list(param_files), "body_type": body_type, "quick": quick,
                "step_y_ratio": step_y_ratio,
                "walk": walk_section(merged, body_type, quick, step_y_ratio),
                "course": course_section(merged, body_type, quick, step_y_ratio, curriculum),
                "getup": getup_section(merged, body_type, quick),
                "kick": kick_section(merged, body_type, quick, approach_scenarios, curriculum)}
        if not quick:
            card["kickoff"] = kickoff_section(merged, body_type)
    finally:
        if merged:
            os.unlink(merged)
    card["wall_seconds"] = round(time.perf_counter() - t0, 1)
    return card


def card_markdown(card: dict, title: str = "Agent card") -> str:
    """The card as markdown tables, one per behaviour."""
    source = ", ".join(card["params"]) or "hand-written defaults"
    quick = " (quick)" if card["quick"] else ""
    ratio = card.get("step_y_ratio", 1.0)
    tie = f"; walk tie y = {ratio:g} x" if ratio != 1.0 else ""
    header = (f"Parameters: {source}; body type {card['body_type']}{tie}; MuJoCo C{quick}; "
              f"{card['wall_seconds']} s.\n")
    lines = [f"# {title}\n", header]
    cmds = list(next(iter(card["walk"].values())))
    lines += ["## Walk (10 s from a stop, largest command; m/s, turn rad/s)\n",
              "| set | " + " | ".join(cmds) + " |", "|---|" + "---:|" * len(cmds)]
    for s, row in card["walk"].items():
        lines.append(f"| {s} | " + " | ".join(
            f"{row[c]['speed']:.3f}{' (fell)' if row[c]['falls'] else ''}" for c in cmds) + " |")
    lines += ["\n## Walk courses\n", "| layer | course | score | falls | targets reached |",
              "|---|---|---:|---:|---:|"]
    for layer, r in card["course"].items():
        lines.append(f"| {layer} | {r['course']} | {r['score']:.3f} | {int(r['falls'])} | "
                     f"{int(r['targets_reached'])}/{int(r['targets'])} |")
    lines += ["\n## Getups (time not standing in the 4 s window; standing at the end)\n",
              "| getup | start | time not standing (s) | standing at end |", "|---|---|---:|---|"]
    for g, rows in card["getup"].items():
        for start, r in rows.items():
            lines.append(f"| {g} | {start} | {r['time_not_standing']:.2f} | "
                         f"{'yes' if r['standing_at_end'] else 'no'} |")
    lines += ["\n## Kicks\n", "| kick | kicked | forward (m) | kick time (s) | fitness |",
              "|---|---|---:|---:|---:|"]
    for k, r in card["kick"].items():
        if k == "kick_fast_after_approach":
            continue
        lines.append(f"| {k} (standing) | {'yes' if r['kicked'] else 'no'} | "
                     f"{r['dist_forward']:.2f} | {r['kick_time']:.2f} | {r['fitness']:.3f} |")
    a = card["kick"]["kick_fast_after_approach"]
    lines.append(f"\nKick_Fast after a walk approach ({a['scenarios']} starts): fitness "
                 f"{a['fitness']:.3f}, kick started {a['kick_started']:.0%}, kicked "
                 f"{a['kicked']:.0%}, ran into the ball {a['ran_into_ball']:.0%}, fell "
                 f"{a['fell']:.0%}, forward {a['dist_forward']:.2f} m, approach "
                 f"{a['approach_time']:.1f} s.")
    if "kickoff" in card:
        k = card["kickoff"]
        lines.append(f"\nKickoff kick (standing): kicked {'yes' if k['kicked'] else 'no'}, goal "
                     f"{'yes' if k['in_goal'] else 'no'}, forward {k['dist_forward']:.2f} m.")
    return "\n".join(lines) + "\n"


def run_param_files(run_dir: str) -> list:
    """The parameter files holding a run's learned values: its ``params/all.txt`` (a
    finished curriculum), else its finished layers' ``params/<layer>.txt`` in name order."""
    full = os.path.join(run_dir, "params", "all.txt")
    if os.path.isfile(full):
        return [full]
    return [p for p in sorted(glob.glob(os.path.join(run_dir, "params", "*.txt")))
            if not re.search(r"\.(mean|best|g\d+(\.mean|\.best)?)\.txt$", p)]


CARD_FILES = ("agent_card.json", "agent_card.md")


def write_card(card: dict, out_dir: str) -> list:
    """``agent_card.json`` and ``agent_card.md`` of ``card`` into ``out_dir``, each written
    to a temporary file and renamed (never half written); the paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, text in zip(CARD_FILES, (json.dumps(card, indent=1), card_markdown(card))):
        tmp = os.path.join(out_dir, f".{name}.tmp")
        with open(tmp, "w") as f:
            f.write(text)
        paths.append(os.path.join(out_dir, name))
        os.replace(tmp, paths[-1])
    return paths


def is_robot_curriculum(curriculum) -> bool:
    """Whether any layer of ``curriculum`` trains a task of ``envs.tasks`` (the Nao's; the
    Booster robots' tasks, ``envs.booster.tasks``, are not the card's)."""
    from oll import tasks as task_registry

    decls = task_registry.declarations()
    return any(layer.task in decls
               and decls[layer.task].build.__module__.startswith("envs.tasks.")
               for layer in curriculum.layers.values())


def _card_mode(run_dir: str):
    """The ``quick`` flag of the complete card in ``run_dir``, or None where there is none."""
    paths = [os.path.join(run_dir, n) for n in CARD_FILES]
    if not all(os.path.isfile(p) for p in paths):
        return None
    try:
        with open(paths[0]) as f:
            return bool(json.load(f)["quick"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def run_robot(curriculum, where: str) -> tuple:
    """(body type, walk ``step_y_ratio``) a curriculum's layers train: the layers'
    ``task_options.body_type`` (one robot) and the walk layers' tie of the sideways to the
    forward step limit (1, Appendix A's, where no walk layer sets it). A curriculum of
    several body types or ratios raises ValueError naming ``where``."""
    body_types = {int(layer.task_options.get("body_type", 0))
                  for layer in curriculum.layers.values()}
    if len(body_types) != 1:
        raise ValueError(f"{where}: the layers train body types {sorted(body_types)}; "
                         "an agent card is of one robot")
    ratios = {float(layer.task_options.get("step_y_ratio", 1.0))
              for layer in curriculum.layers.values() if layer.task.startswith("walk_")}
    if len(ratios) > 1:
        raise ValueError(f"{where}: the walk layers train step_y_ratio {sorted(ratios)}; "
                         "an agent card measures the walk with one")
    return body_types.pop(), ratios.pop() if ratios else 1.0


def write_run_card(curriculum, run_dir: str, quick: bool = True,
                   overwrite: bool = True) -> list:
    """The card of a completed run's ``params/all.txt`` into its folder; the files written
    (none for a curriculum without the Nao's tasks, or where a card of the same mode exists
    and ``overwrite`` is false). The body type is the layers' ``task_options.body_type``; the
    course layers are measured as the run trained them (its own layers' task options)."""
    if not is_robot_curriculum(curriculum):
        return []
    if not overwrite and _card_mode(run_dir) == quick:
        return []
    body_type, step_y_ratio = run_robot(curriculum, run_dir)
    card = agent_card(run_param_files(run_dir), body_type, quick, step_y_ratio=step_y_ratio,
                      curriculum=curriculum)
    return write_card(card, run_dir)

"""Performance against learning speed of a study's variants (Leottau et al., "a study of
layered learning strategies", ``../shared/papers/002``, Table 4 and its trade-off).

A finished study folder (``oll.study``: ``results.json`` and ``metrics.jsonl``) already
holds, per run, the task's metrics of every generation (population means, ``task/<name>``)
and of the final search mean on the held-out scenarios (``heldout_metrics``). From them:

- **final index**: the held-out value of ``metric`` (e.g. the dribble's ``leottau_F``) and
  of the other ``indices``, mean and standard error over seeds per variant;
- **time to threshold** of a run: the candidate evaluations (generations x population) until
  its learning curve (the population's mean ``metric`` per generation) first reaches
  ``threshold`` (at or below it when lower is better). A run that never reaches it is
  *censored*: it counts as its whole budget (a lower bound, so the mean is one too), and
  ``reached`` says how many did. The paper read its threshold (F = 27 %) off its learning
  curves; ``threshold="auto"`` takes the largest, over variants, of the best value of the
  variant's mean curve (lowest when lower is better), so every variant's mean curve reaches
  it. ``mean_curve_time`` is the time of the seed-mean curve itself (the paper's reading).

``write_tradeoff(run_dir, ...)`` writes ``tradeoff.json``, ``tradeoff.md`` (the table) and
``curves/tradeoff.png`` (final index against time to threshold, mean +- s.e. bars: the
paper's performance vs learning-speed trade-off) beside the study's files, plus
``curves/<metric>.png`` (the learning curves, mean +- s.e.: the paper's Figure 3).
"""
from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence

import numpy as np

from oll.study import StudyError, load_study, mean_se, run_label

# the dribble's indices (envs.tasks.measure.dribble) with the paper's names
LEOTTAU_INDICES = {"pct_speed_max": "%S_Fmax", "pct_fault": "%T_FS", "leottau_F": "F"}
# Leottau et al., Table 4: (F, time to threshold in episodes); for the comparison only
PAPER_TABLE4 = {"CLL": (19.92, 1391), "SLL": (27.67, 66), "PCLL": (34.4, 53),
                "scratch": (24.76, 1594)}


def time_to_threshold(curve: Sequence[float], threshold: float,
                      lower_is_better: bool = True) -> int | None:
    """1-based index of the first value of ``curve`` at or past ``threshold`` (at or below
    it when ``lower_is_better``), None if none is."""
    v = np.asarray(curve, np.float64)
    hit = v <= threshold if lower_is_better else v >= threshold
    return int(np.argmax(hit)) + 1 if hit.any() else None


def check_spec(spec: Mapping | None) -> dict | None:
    """A study config's ``tradeoff:`` entry (null, or ``{metric, threshold,
    lower_is_better, indices}``) checked and completed; ``StudyError`` naming the key."""
    if spec is None:
        return None
    if not isinstance(spec, Mapping):
        raise StudyError(f"tradeoff must be null or a mapping, got {spec!r}")
    unknown = set(spec) - {"metric", "threshold", "lower_is_better", "indices"}
    if unknown:
        raise StudyError(f"tradeoff: unknown key(s) {sorted(unknown)}; known: metric, "
                         "threshold, lower_is_better, indices")
    out = {"metric": spec.get("metric") or "leottau_F", "threshold": spec.get("threshold", 27.0),
           "lower_is_better": bool(spec.get("lower_is_better", True)),
           "indices": list(spec.get("indices") or LEOTTAU_INDICES)}
    t = out["threshold"]
    if t != "auto" and not (isinstance(t, (int, float)) and not isinstance(t, bool)
                            and math.isfinite(t)):
        raise StudyError(f"tradeoff.threshold must be a number or 'auto', got {t!r}")
    return out


def analyse(results: Mapping, history: Mapping, metric: str = "leottau_F",
            threshold: float | str = 27.0, lower_is_better: bool = True,
            indices: Sequence[str] = tuple(LEOTTAU_INDICES),
            paradigms: Mapping[str, Sequence[str]] | None = None) -> dict:
    """The trade-off of a finished study (see the module docstring) as a dict."""
    key = f"task/{metric}"
    variants = list(results["variants"])
    seeds = list(results["seeds"])
    curves = {}
    for v in variants:
        runs = []
        for s in seeds:
            rows = history.get(run_label(v, s))
            if not rows or key not in rows[0]:
                raise StudyError(f"run {run_label(v, s)}: no {key!r} in its metrics (does the "
                                 f"layer's task report {metric!r}?)")
            runs.append([r[key] for r in rows])
        curves[v] = np.asarray(runs, np.float64)
    best = (lambda c: c.min()) if lower_is_better else (lambda c: c.max())
    if threshold == "auto":
        vals = [best(curves[v].mean(axis=0)) for v in variants]
        threshold = float(max(vals) if lower_is_better else min(vals))
    threshold = float(threshold)
    out = {"metric": metric, "threshold": threshold, "lower_is_better": lower_is_better,
           "layer": results["layer"], "seeds": seeds, "generations": results["generations"],
           "indices": list(dict.fromkeys([*indices, metric])), "variants": {}}
    for v in variants:
        pop = results["runs"][run_label(v, seeds[0])]["population"]
        budget = results["generations"] * pop
        times, reached = [], 0
        for c in curves[v]:
            g = time_to_threshold(c, threshold, lower_is_better)
            reached += g is not None
            times.append(budget if g is None else g * pop)
        g_mean = time_to_threshold(curves[v].mean(axis=0), threshold, lower_is_better)
        row = {"population": pop, "budget_evaluations": budget, "reached": reached,
               "time_to_threshold": mean_se(times),
               "mean_curve_time": None if g_mean is None else g_mean * pop,
               "dim": results["variants"][v].get("dim"),
               "paradigms": list((paradigms or {}).get(v, ())),
               "curve": {"mean": curves[v].mean(axis=0).tolist(),
                         "se": _se(curves[v]).tolist()}}
        for name in dict.fromkeys([metric, *indices]):
            vals = []
            for s in seeds:
                held = results["runs"][run_label(v, s)].get("heldout_metrics") or {}
                if name not in held:
                    raise StudyError(f"run {run_label(v, s)}: no held-out {name!r} (a study "
                                     "folder from before heldout_metrics?)")
                vals.append(held[name])
            row[name] = mean_se(vals)
        out["variants"][v] = row
    return out


def _se(c):
    return c.std(axis=0, ddof=1) / np.sqrt(c.shape[0]) if c.shape[0] > 1 else 0 * c[0]


def tradeoff_table(t: Mapping) -> str:
    """Markdown: per variant the held-out indices and the time to threshold."""
    m = t["metric"]
    names = [n for n in t["indices"] if n != m] + [m]
    head = " | ".join(LEOTTAU_INDICES.get(n, n) for n in names)
    title = (f"# Trade-off: {t['layer']}, {len(t['seeds'])} seeds, {t['generations']} "
             "generations\n")
    when = (f"time to {LEOTTAU_INDICES.get(m, m)} {'<=' if t['lower_is_better'] else '>='} "
            f"{t['threshold']:.4g} (evaluations)")
    header = (f"| variant | paradigm (masks) | open | {head} | {when} | reached "
              "| mean curve's time |")
    lines = [title, header,
             "|---|---|---:|" + "---:|" * len(names) + "---:|---:|---:|"]
    for v, r in t["variants"].items():
        cells = [f"{r[n]['mean']:.2f} +- {r[n]['se']:.2f}" for n in names]
        tt = r["time_to_threshold"]
        mc = "never" if r["mean_curve_time"] is None else str(r["mean_curve_time"])
        dim = "-" if r["dim"] is None else r["dim"]
        lines.append(f"| {v} | {', '.join(r['paradigms']) or '-'} | {dim} | "
                     + " | ".join(cells) + f" | {tt['mean']:.1f} +- {tt['se']:.1f} | "
                     f"{r['reached']}/{tt['n']} | {mc} |")
    final = t.get("final", "held-out evaluation of each run's final search mean")
    return "\n".join(lines) + (
        f"\n\nIndices: {final}, mean +- s.e. over seeds. "
        "Time to threshold: evaluations until the run's population-mean curve first reaches "
        "the threshold; a run that never does counts as its whole budget "
        f"({next(iter(t['variants'].values()))['budget_evaluations']} evaluations).\n")


def plot_tradeoff(t: Mapping, path: str):
    """Final index against time to threshold, mean +- s.e. bars, one point per variant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = t["metric"]
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    for v, r in t["variants"].items():
        x, y = r["time_to_threshold"], r[m]
        ax.errorbar(x["mean"], y["mean"], xerr=x["se"], yerr=y["se"], fmt="o", capsize=3,
                    label=f"{v} ({r['reached']}/{x['n']} reached)")
        ax.annotate(v, (x["mean"], y["mean"]), textcoords="offset points", xytext=(5, 5),
                    fontsize=8)
    ax.set_xlabel(f"time to threshold ({LEOTTAU_INDICES.get(m, m)} "
                  f"{'<=' if t['lower_is_better'] else '>='} {t['threshold']:.3g}), evaluations")
    ax.set_ylabel(f"final {LEOTTAU_INDICES.get(m, m)} (held out)"
                  + (", lower is better" if t["lower_is_better"] else ""))
    ax.set_title(f"{t['layer']}: performance vs learning speed", fontsize=9)
    ax.legend(fontsize=7)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_curves(t: Mapping, path: str):
    """The population-mean ``metric`` per generation, mean +- s.e. over seeds, per variant,
    with the threshold (the paper's Figure 3)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for v, r in t["variants"].items():
        mean, se = np.asarray(r["curve"]["mean"]), np.asarray(r["curve"]["se"])
        x = np.arange(1, mean.size + 1) * r["population"]
        ax.plot(x, mean, label=v)
        ax.fill_between(x, mean - se, mean + se, alpha=0.2)
    ax.axhline(t["threshold"], color="k", lw=0.8, ls="--", label="threshold")
    ax.set_xlabel("evaluations")
    ax.set_ylabel(f"{LEOTTAU_INDICES.get(t['metric'], t['metric'])} (population mean)")
    ax.legend(fontsize=7)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def load_partial(run_dir: str) -> tuple[dict, dict]:
    """(results, history) of a study folder cut short (``metrics.jsonl`` only): the
    generations every run has completed are the budget, and each run's *final* indices are
    its last generation's population means (not a held-out evaluation of the mean)."""
    path = os.path.join(run_dir, "metrics.jsonl")
    if not os.path.isfile(path):
        raise StudyError(f"{path}: not found (not a study folder?)")
    history: dict = {}
    with open(path) as f:
        for line in f:
            row = json.loads(line)
            history.setdefault(run_label(row.pop("variant"), int(row.pop("seed"))),
                               []).append(row)
    if not history:
        raise StudyError(f"{path}: no generation finished yet")
    n = min(len(rows) for rows in history.values())
    variants = list(dict.fromkeys(k.rsplit("/s", 1)[0] for k in history))
    seeds = sorted({int(k.rsplit("/s", 1)[1]) for k in history})
    runs = {}
    for lab, rows in history.items():
        history[lab] = rows[:n]
        last = rows[n - 1]
        runs[lab] = {"population": last["evaluations"] // last["generation"],
                     "heldout_metrics": {k[5:]: v for k, v in last.items()
                                         if k.startswith("task/")}}
    results = {"layer": os.path.basename(os.path.normpath(run_dir)), "seeds": seeds,
               "generations": n, "runs": runs, "variants": {v: {} for v in variants},
               "partial": True}
    return results, history


def write_tradeoff(run_dir: str, metric: str = "leottau_F", threshold: float | str = 27.0,
                   lower_is_better: bool = True, indices: Sequence[str] = tuple(LEOTTAU_INDICES),
                   paradigms: Mapping[str, Sequence[str]] | None = None,
                   partial: bool = False) -> dict:
    """``analyse`` a finished study folder and write its files (module docstring).
    ``partial``: a folder cut short, from its ``metrics.jsonl`` alone (``load_partial``)."""
    results, history = load_partial(run_dir) if partial else load_study(run_dir)
    t = analyse(results, history, metric, threshold, lower_is_better, indices, paradigms)
    t["final"] = ("last generation's population mean (study cut short)" if partial
                  else "held-out evaluation of each run's final search mean")
    with open(os.path.join(run_dir, "tradeoff.json"), "w") as f:
        json.dump(t, f, indent=1)
    with open(os.path.join(run_dir, "tradeoff.md"), "w") as f:
        f.write(tradeoff_table(t))
    plot_tradeoff(t, os.path.join(run_dir, "curves", "tradeoff.png"))
    plot_curves(t, os.path.join(run_dir, "curves", f"{metric}.png"))
    return t

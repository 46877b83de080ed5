"""Run metrics: JSONL (one line per generation), TensorBoard scalars, a progress bar, plots.

``metrics.jsonl`` is rewritten from the checkpointed history when a run resumes, so it never
holds generations twice or misses one; TensorBoard events past the resume point are purged.
"""
from __future__ import annotations

import json
import math
import os
import sys

_PLOTTED = ("best", "mean", "best_so_far")


class MetricsLogger:
    def __init__(self, run_dir: str, history: dict, total_generations: int,
                 progress: bool = True, tensorboard: bool = True):
        self.run_dir = run_dir
        os.makedirs(run_dir, exist_ok=True)
        self.path = os.path.join(run_dir, "metrics.jsonl")
        done = sum(len(v) for v in history.values())
        with open(self.path, "w") as f:  # rewrite: exactly the checkpointed generations
            for layer, rows in history.items():
                for r in rows:
                    f.write(json.dumps({"layer": layer, **r}) + "\n")
        self._tb = None
        if tensorboard:
            from tensorboardX import SummaryWriter

            self._tb = SummaryWriter(os.path.join(run_dir, "tb"), purge_step=done)
        self._step = done
        self._bar = None
        if progress:
            from tqdm import tqdm

            self._bar = tqdm(total=total_generations, initial=done, unit="gen",
                             file=sys.stderr, dynamic_ncols=True, leave=False)

    def log(self, layer: str, rows: list):
        with open(self.path, "a") as f:
            for r in rows:
                f.write(json.dumps({"layer": layer, **r}) + "\n")
                self._step += 1
                if self._tb is not None:
                    for k, v in r.items():
                        if isinstance(v, (int, float)) and math.isfinite(v):
                            self._tb.add_scalar(f"{layer}/{k}", v, self._step)
        if self._tb is not None:
            self._tb.flush()
        if self._bar is not None:
            last = rows[-1]
            self._bar.set_description(layer)
            self._bar.set_postfix(best=f"{last['best_so_far']:.4g}", mean=f"{last['mean']:.4g}")
            self._bar.update(len(rows))

    def close(self):
        if self._bar is not None:
            self._bar.close()
        if self._tb is not None:
            self._tb.close()


def plot_learning_curve(rows: list, path: str, title: str = ""):
    """Best, mean and best-so-far fitness per generation for one layer, to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gens = [r["generation"] for r in rows]
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for k in _PLOTTED:
        ax.plot(gens, [r[k] for r in rows], label=k.replace("_", " "))
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    _finish(fig, ax, title, path)


def study_curves(history: dict, metric: str = "best_so_far") -> dict:
    """Per variant: generations, mean and standard error over seeds of ``metric``.

    ``history`` maps ``"variant/s<seed>"`` to per-generation rows (``oll.study``); runs of a
    variant are cut to the shortest, so every point averages the same seeds."""
    import numpy as np

    by_variant: dict = {}
    for label, rows in history.items():
        by_variant.setdefault(label.rsplit("/s", 1)[0], []).append(rows)
    out = {}
    for variant, runs in by_variant.items():
        n = min(len(r) for r in runs)
        if n == 0:
            continue
        values = np.array([[row[metric] for row in r[:n]] for r in runs], np.float64)
        se = values.std(axis=0, ddof=1) / np.sqrt(len(runs)) if len(runs) > 1 \
            else np.zeros(n)
        out[variant] = {"generation": [row["generation"] for row in runs[0][:n]],
                        "mean": values.mean(axis=0), "se": se, "runs": len(runs)}
    return out


def plot_study(history: dict, path: str, title: str = "", metric: str = "best_so_far",
               bars: int = 12):
    """Fitness against generation, one line per variant with standard-error bars at about
    ``bars`` generations (the article's Figure 4), to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for variant, c in study_curves(history, metric).items():
        g, m, se = c["generation"], c["mean"], c["se"]
        every = max(1, len(g) // bars)
        line, = ax.plot(g, m, label=f"{variant} ({c['runs']} runs)")
        ax.errorbar(g[::every], m[::every], yerr=se[::every], fmt="none",
                    ecolor=line.get_color(), capsize=2, lw=0.8)
    ax.set_xlabel("generation")
    ax.set_ylabel(metric.replace("_", " "))
    _finish(fig, ax, title, path)


def _finish(fig, ax, title, path):
    """Title, legend and layout of a curve plot, saved to ``path`` (folders made)."""
    import matplotlib.pyplot as plt

    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)

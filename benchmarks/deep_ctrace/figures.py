"""The figures of the deep C-Trace report: learning curves per domain, greedy return against noise."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common.stats import mean_ci


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def curve_matrix(results: list[dict[str, Any]]) -> np.ndarray:
    """The runs' curves as a (runs, points) array, NaN where a run has no point (no episode ended there)."""
    return np.array([[np.nan if v is None else v for v in r["curve"]] for r in results], dtype=float)


def curve_mean(results: list[dict[str, Any]]) -> np.ndarray:
    """Mean over seeds of each curve point (missing points ignored)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a point no seed has: NaN
        return np.nanmean(curve_matrix(results), axis=0)


def write_curves(groups: dict[tuple, list[dict[str, Any]]], steps: int, title: str, ylabel: str, path: Path,
                 reference: tuple[str, float] | None = None) -> None:
    """Learning curves (mean over seeds, 95 % band from 3 seeds on), one line per learner;
    ``reference``: a labelled horizontal line (e.g. a published score)."""
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(9, 4.5))
    for (_, name), group in groups.items():
        results = [record["result"] for record in group]
        mean = curve_mean(results)
        x = (np.arange(mean.size) + 1) * steps / mean.size
        line, = axes.plot(x, mean, label=f"{name} (n={len(results)})")
        if len(results) > 2:
            half = np.array([mean_ci(c[~np.isnan(c)])[1] if np.sum(~np.isnan(c)) > 1 else np.nan
                             for c in curve_matrix(results).T])
            axes.fill_between(x, mean - half, mean + half, color=line.get_color(), alpha=0.15)
    if reference is not None:
        axes.axhline(reference[1], color="grey", linestyle="--", linewidth=1, label=reference[0])
    axes.set_xlabel("training step")
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def write_noise_figure(groups: dict[tuple, list[dict[str, Any]]], path: Path) -> None:
    """Greedy return against the noise level, one panel per noise model (level 0 shared)."""
    plt = _pyplot()
    models = sorted({where[0] for where, _ in groups if where[1] > 0})
    names = list(dict.fromkeys(name for _, name in groups))
    figure, panels = plt.subplots(1, len(models), figsize=(11, 4.2), sharey=True, squeeze=False)
    for panel, model in zip(panels[0], models):
        for index, name in enumerate(names):
            points = sorted(((where[1], [r["result"] for r in group]) for (where, n), group in groups.items()
                             if n == name and (where[0] == model or where[1] == 0.0)), key=lambda point: point[0])
            if not points:
                continue
            levels = [100 * level + 0.12 * (index - (len(names) - 1) / 2) for level, _ in points]  # side by side
            stats = [mean_ci([r["greedy_mean"] for r in results]) for _, results in points]
            panel.errorbar(levels, [m for m, _ in stats], yerr=[0 if math.isnan(h) else h for _, h in stats],
                           marker="o", capsize=3, label=name)
        panel.set_title(f"noise model: {model}")
        panel.set_ylim(0, 520)
        panel.set_xlabel("noise level (%)")
    panels[0][0].set_ylabel("greedy return after training (mean, 95 % CI)")
    panels[0][-1].legend(fontsize=7, loc="lower left")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)

"""The hexapod experiment's figures: the paper's figure 5 shape and the sensitivity maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.common.stats import mean_ci
from benchmarks.hexapod.rollouts import WINDOW

#: fewer runs than this: the mean only, no band
MIN_RUNS_FOR_BAND = 3
LEARNER_COLOURS = {"ctrace": "tab:blue", "qlearning": "tab:red"}
LEARNER_LABELS = {"ctrace": "C-Trace", "qlearning": "1-step QL"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_five(panels: list[dict], path: Path, steps: int) -> None:
    """Mickeys per 100 steps over the first ``steps`` steps, one panel per setting.

    Each panel: ``{"title", "curves": {learner: (runs x windows) array}, "lines": [(label, value,
    style dict)]}``; mean over runs with a 95 % Student-t band (from ``MIN_RUNS_FOR_BAND`` runs on),
    references as horizontal lines, the legend outside the data on the right.
    """
    plt = _pyplot()
    figure, axes = plt.subplots(len(panels), 1, figsize=(10, 3.6 * len(panels)), squeeze=False, sharex=True)
    windows = steps // WINDOW
    x = (np.arange(windows) + 1) * WINDOW
    for ax, panel in zip(axes[:, 0], panels):
        for name, curves in panel["curves"].items():
            data = np.asarray(curves, dtype=float)[:, :windows]
            mean = data.mean(axis=0)
            colour = LEARNER_COLOURS.get(name)
            ax.plot(x, mean, color=colour, label=f"{LEARNER_LABELS.get(name, name)} (mean, n={len(data)})")
            if len(data) >= MIN_RUNS_FOR_BAND:
                half = np.array([mean_ci(data[:, i])[1] for i in range(windows)])
                ax.fill_between(x, mean - half, mean + half, color=colour, alpha=0.2, linewidth=0)
        for label, value, style in panel["lines"]:
            ax.axhline(value, label=f"{label} ({value:,.0f})", **style)
        ax.set_title(panel["title"], fontsize=10)
        ax.set_ylabel("forward mickeys / 100 steps")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[-1, 0].set_xlabel("training step (on-line: exploration included)")
    figure.tight_layout()
    figure.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(figure)


def sensitivity_maps(values: dict[str, dict[tuple[float, float, float], float]], multiples, temperatures, gammas,
                     path: Path, title: str, reference: float) -> None:
    """One heat map per (learner, gamma): rows q_init multiple, columns T, the cell's mean value
    written in it, colours relative to ``reference`` (the gait)."""
    plt = _pyplot()
    learners = list(values)
    figure, axes = plt.subplots(len(learners), len(gammas), figsize=(3.8 * len(gammas) + 1.2, 3.0 * len(learners)),
                                squeeze=False, constrained_layout=True)
    for row, name in enumerate(learners):
        for column, gamma in enumerate(gammas):
            ax = axes[row, column]
            grid = np.array([[values[name].get((m, t, gamma), np.nan) for t in temperatures] for m in multiples])
            image = ax.imshow(grid / reference, vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto")
            for i in range(len(multiples)):
                for j in range(len(temperatures)):
                    if np.isfinite(grid[i, j]):
                        ax.text(j, i, f"{grid[i, j]:,.0f}", ha="center", va="center", fontsize=8,
                                color="white" if grid[i, j] < 0.6 * reference else "black")
            ax.set_xticks(range(len(temperatures)), [f"{t:g}" for t in temperatures])
            ax.set_yticks(range(len(multiples)), [f"{m:g}" for m in multiples])
            if row == len(learners) - 1:
                ax.set_xlabel("temperature T")
            if column == 0:
                ax.set_ylabel("q_init multiple m")
            ax.set_title(f"{LEARNER_LABELS.get(name, name)}, γ {gamma:g}", fontsize=10)
    figure.colorbar(image, ax=axes, shrink=0.8, label="share of the gait")
    figure.suptitle(title, fontsize=11)
    figure.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(figure)

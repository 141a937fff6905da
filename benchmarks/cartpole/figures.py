"""Figures of the cart-pole experiment: learning time (log scale) and robustness against the noise
level, one panel per reading of the noise and model.

Each learner is drawn slightly to the side of the level (so markers do not stack). A median
learning time that is known is a filled marker with its 95 % interval; a censored median (half
the runs or more hit a cap) is a hollow marker at its lower bound with an arrow up: the true
median lies above. The legend sits below the panels, outside the data.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from benchmarks.cartpole.claims import Condition, display
from benchmarks.common.stats import mean_ci

MARKERS = {"boxes_sl": "s", "boxes": "D", "ahc": "^", "qlearning": "o", "ptrace": "v", "qtrace": "P", "ctrace": "X"}
ARROW = 2.2  # a censored median's arrow spans this factor on the log axis


def _offsets(names: list[str], spacing: float) -> dict[str, float]:
    width = 0.35 * spacing
    step = width / max(len(names) - 1, 1)
    return {n: (i - (len(names) - 1) / 2) * step for i, n in enumerate(names)}


def _spacing(levels: list[float]) -> float:
    gaps = np.diff(sorted(100 * np.array(levels)))
    return float(gaps.min()) if len(gaps) else 1.0


def _learning_time_panel(axis, condition: Condition, names: list[str], colors: dict[str, str]) -> None:
    levels = condition.levels()
    offsets = _offsets(names, _spacing(levels))
    for name in names:
        xs, known_y, known_err, lows, x_low = [], [], [], [], []
        for level in condition.levels(name):
            median = condition.median(name, level)
            x = 100 * level + offsets[name]
            if median.censored:
                lows.append(median.low)
                x_low.append(x)
                continue
            xs.append(x)
            known_y.append(median.low)
            if median.ci_low == 0.0:  # too few runs for an interval
                known_err.append((0.0, 0.0))
                continue
            high = median.ci_high if math.isfinite(median.ci_high) else median.low  # (an infinite end: not drawn)
            known_err.append((median.low - median.ci_low, high - median.low))
        color = colors[name]
        if xs:
            axis.errorbar(xs, known_y, yerr=np.array(known_err).T, color=color, marker=MARKERS[name], markersize=5,
                          linewidth=1, capsize=2)
        if x_low:
            axis.plot(x_low, lows, linestyle="none", marker=MARKERS[name], markersize=6, markerfacecolor="white",
                      markeredgecolor=color)
            for x, y in zip(x_low, lows):
                axis.annotate("", xy=(x, y * ARROW), xytext=(x, y),
                              arrowprops={"arrowstyle": "->", "color": color, "linewidth": 1})
    axis.set_yscale("log")
    axis.set_title(condition.label, fontsize=9)
    axis.set_xlabel("noise level (%)")
    axis.set_ylabel("trials to criterion (median)")
    axis.grid(True, which="major", alpha=0.3)


def _robustness_panel(axis, condition: Condition, names: list[str], colors: dict[str, str], restarts: int) -> None:
    offsets = _offsets(names, _spacing(condition.levels()))
    for name in names:
        levels = condition.levels(name)
        stats = [mean_ci(condition.robustness(name, [level])) for level in levels]
        x = [100 * level + offsets[name] for level in levels]
        half = [h if math.isfinite(h) else 0.0 for _, h in stats]
        axis.errorbar(x, [m for m, _ in stats], yerr=half, color=colors[name], marker=MARKERS[name], markersize=5,
                      linewidth=1, capsize=2)
    axis.set_ylim(-0.5, restarts + 0.5)
    axis.set_title(condition.label, fontsize=9)
    axis.set_xlabel("noise level (%)")
    axis.set_ylabel(f"robustness (mean of 0-{restarts})")
    axis.grid(True, alpha=0.3)


def write_figure(conditions: list[Condition], names: list[str], path: Path, metric: str, title: str,
                 restarts: int = 20, columns: int = 2) -> None:
    """One panel per condition; ``metric`` is ``"learning time"`` or ``"robustness"``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    rows = math.ceil(len(conditions) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(6.2 * columns, 4.2 * rows + 0.9), squeeze=False)
    palette = plt.get_cmap("tab10")
    colors = {n: palette(i) for i, n in enumerate(names)}
    for axis, condition in zip(axes.flat, conditions):
        present = [n for n in names if condition.levels(n)]
        if metric == "learning time":
            _learning_time_panel(axis, condition, present, colors)
        else:
            _robustness_panel(axis, condition, present, colors, restarts)
    for axis in list(axes.flat)[len(conditions):]:
        axis.set_visible(False)
    handles = [Line2D([], [], color=colors[n], marker=MARKERS[n], label=display(n)) for n in names]
    if metric == "learning time":
        handles.append(Line2D([], [], color="gray", marker="o", markerfacecolor="white", linestyle="none",
                              label="censored median: lower bound (true median above)"))
    figure.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)
    figure.suptitle(title, fontsize=10)
    figure.tight_layout(rect=(0, 0.9 / (4.2 * rows + 0.9) + 0.02, 1, 0.97))
    figure.savefig(path, dpi=110)
    plt.close(figure)

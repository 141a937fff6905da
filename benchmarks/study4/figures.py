"""The study's figures: score against step size per domain (mean and 95 % Student-t band over
seeds, one line per variant; the y range is that of C-Trace and replacing-trace SARSA(lambda), so
the accumulating-trace supplement, dashed, may leave it where it diverges), and the learning
curves of C-Trace and tuned SARSA(lambda) at their best step sizes. Each figure has one legend,
below the panels, so that no legend covers a curve; a panel's tuned lambda and step sizes are in
its title."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from benchmarks.study4.analysis import ACCUMULATING, CTRACE, DomainSummary  # noqa: E402


def _style(name: str, tuned: str) -> dict:
    if name == CTRACE:
        return {"color": "black", "linewidth": 2.4, "zorder": 3}
    if ACCUMULATING in name:
        return {"color": "grey", "linestyle": "--", "linewidth": 1.2}
    return {"linewidth": 2.6 if name == tuned else 1.0, "alpha": 1.0 if name == tuned else 0.6}


def _grid(n: int) -> tuple[plt.Figure, np.ndarray]:
    columns = 2 if n > 1 else 1
    rows = (n + columns - 1) // columns
    figure, axes = plt.subplots(rows, columns, figsize=(6.2 * columns, 4.2 * rows + 0.5), squeeze=False)
    for axis in axes.flat[n:]:
        axis.set_visible(False)
    return figure, axes.flat


def _finish(figure: plt.Figure, handles: dict, title: str, path: Path) -> Path:
    """One legend for the whole figure, below the panels (outside every axis), then save."""
    figure.suptitle(title)
    figure.legend(list(handles.values()), list(handles), loc="lower center", ncol=min(len(handles), 4), fontsize=8,
                  frameon=False)
    legend_rows = -(-len(handles) // 4)
    figure.tight_layout(rect=(0, (0.15 + 0.25 * legend_rows) / figure.get_figheight(), 1, 1))
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _tuned_lambda(summary: DomainSummary) -> str:
    return summary.tuned.removeprefix("SARSA(").removesuffix(")")


def step_size_figure(summaries: dict[str, DomainSummary], path: Path, title: str) -> Path:
    """Score against step size (log axis) for every variant on every domain."""
    figure, axes = _grid(len(summaries))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    names = sorted({name for s in summaries.values() for name in s.variants if name != CTRACE and ACCUMULATING not in name})
    colour_of = {name: colours[i % len(colours)] for i, name in enumerate(names)}
    handles: dict = {}
    for axis, summary in zip(axes, summaries.values()):
        for name, v in summary.variants.items():
            style = _style(name, summary.tuned)
            if name in colour_of:
                style["color"] = colour_of[name]
            line = axis.plot(v.step_sizes, v.means, marker="o", markersize=3, **style)[0]
            handles.setdefault(name, axis.plot([], [], marker="o", markersize=3, **{**style, "linewidth": 1.6,
                                                                                   "alpha": 1.0})[0])
            axis.fill_between(v.step_sizes, v.means - v.half_widths, v.means + v.half_widths,
                              color=line.get_color(), alpha=0.15, linewidth=0)
        compared = [v.means for name, v in summary.variants.items() if ACCUMULATING not in name]
        low, high = float(np.min(compared)), float(np.max(compared))
        margin = 0.08 * (high - low or 1.0)
        axis.set_ylim(low - margin, high + margin)  # a diverging supplement run must not flatten the rest
        axis.set_xscale("log")
        axis.set_xlabel("step size (α for SARSA(λ), β for C-Trace)")
        axis.set_ylabel(summary.domain.score_label + ("" if summary.domain.higher_is_better else " (lower is better)"))
        axis.set_title(f"{summary.domain.title} ({summary.seeds} seeds; tuned SARSA: {_tuned_lambda(summary)}, thick)")
        axis.grid(True, which="both", alpha=0.3)
    handles = {name: handles[name] for name in [CTRACE, *names, *sorted(set(handles) - {CTRACE, *names})] if name in handles}
    return _finish(figure, handles, title, path)


def learning_curve_figure(summaries: dict[str, DomainSummary], path: Path, title: str) -> Path:
    """Mean learning curve (blocks of episodes) of C-Trace and of tuned SARSA(lambda), each at its
    best step size."""
    figure, axes = _grid(len(summaries))
    tuned_style = {"color": "tab:blue", "linewidth": 2.0}
    handles: dict = {}
    for axis, summary in zip(axes, summaries.values()):
        steps = []
        for name, style, label in ((CTRACE, _style(CTRACE, ""), "C-Trace at its best β"),
                                   (summary.tuned, tuned_style, "tuned SARSA(λ) at its best α")):
            v = summary.variants[name]
            curve = v.curves[int(np.argmax(v.step_sizes == v.best_step_size))]
            steps.append(f"{'β' if name == CTRACE else 'α'} {v.best_step_size:g}")
            if not curve:
                continue
            blocks = np.arange(1, len(curve) + 1)
            handles[label] = axis.plot(blocks, curve, marker="o", markersize=3, **style)[0]
            axis.set_xlabel(f"block of episodes (budget split into {len(curve)} blocks)")
        axis.set_ylabel(summary.domain.score_label.replace("mean ", "").replace(" over episodes", ""))
        axis.set_title(f"{summary.domain.title}: C-Trace {steps[0]}, SARSA({_tuned_lambda(summary)}) {steps[1]}", fontsize=10)
        axis.grid(True, alpha=0.3)
    return _finish(figure, handles, title, path)

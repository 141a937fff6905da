"""Experiment 2's report (``report.md``) and figure (``payoff_curves.png``) from its runs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import format_ci, mean_ci
from benchmarks.nonmarkov.protocol import GAMMA, TEMPERATURE, TRIAL_STEPS, BLOCK
from benchmarks.nonmarkov.reference import PAYOFF_RANGE, reference_points


def write_figure(records: list[dict[str, Any]], references: dict[str, float], path: Path) -> None:
    """Mean payoff per block of trials over seeds, one line per algorithm, reference lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(9, 4.5))
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        curves = np.array([r["result"]["curve"] for r in records if r["key"]["algorithm"] == name])
        x = (np.arange(curves.shape[1]) + 1) * BLOCK
        axes.plot(x, curves.mean(axis=0), label=f"{name} (n={len(curves)})")
    for label, value, style in (("optimal", references["optimal"], "--"), ("TD greedy fixed point", references["td_greedy"], ":"),
                                ("random", references["random"], "-.")):
        axes.axhline(value, color="grey", linestyle=style, linewidth=1)
        axes.text(x[-1], value, f" {label}", va="bottom", ha="right", fontsize=8, color="grey")
    axes.set_xlabel("trial")
    axes.set_ylabel(f"payoff per trial (mean of {BLOCK}-trial blocks, over seeds)")
    axes.set_title("Non-Markov decision problem")
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def write_report(records: list[dict[str, Any]], missing: list[str], scale: str, out: Path) -> str:
    """The Markdown report: per-seed table, mean and 95 % CI per algorithm, reference points."""
    references = reference_points(TEMPERATURE, GAMMA)
    names = list(dict.fromkeys(r["key"]["algorithm"] for r in records))
    seeds = sorted({r["key"]["seed"] for r in records})
    by = {(r["key"]["algorithm"], r["key"]["seed"]): r["result"] for r in records}
    rows = [[seed, *[f"{by[(n, seed)]['mean_payoff']:.3f}" for n in names]] for seed in seeds]
    rows.append(["**mean ± 95 % CI**", *[format_ci([by[(n, s)]["mean_payoff"] for s in seeds], within=PAYOFF_RANGE)
                                         for n in names]])
    greedy = [["greedy payoff at the end (mean)", *[f"{np.mean([by[(n, s)]['greedy_payoff'] for s in seeds]):.2f}" for n in names]]]
    optimal_share = [["runs ending on the optimal policy",
                      *[f"{sum(by[(n, s)]['greedy_payoff'] == references['optimal'] for s in seeds)}/{len(seeds)}" for n in names]]]
    trials = records[0]["key"]["settings"]["trials"]
    write_figure(records, references, out / "payoff_curves.png")
    lines = [
        f"# Non-Markov decision problem ({scale} scale)",
        "",
        f"Average payoff per trial over {trials:,} trials (learning included), seeds {seeds[0]}-{seeds[-1]}. "
        f"Tabular learners: learning factor 0.5, gamma {GAMMA}, Boltzmann T = {TEMPERATURE}. Deep baselines: "
        f"SB3 defaults with the budget rule of `benchmarks/common/deep_baselines.py`, {TRIAL_STEPS * trials:,} environment "
        "steps. CI: two-sided Student-t 95 % interval over seeds.",
        "",
        markdown_table(["seed", *names], rows + greedy + optimal_share),
        "",
        "## Reference points (exact enumeration, `benchmarks/nonmarkov/reference.py`)",
        "",
        markdown_table(["reference", "payoff per trial"], [
            ["random policy", f"{references['random']:.4f}"],
            ["optimal policy (history-aware)", f"{references['optimal']:.4f}"],
            [f"best memoryless policy ({references['best_memoryless_policy']} in A, B, C, D)", f"{references['best_memoryless']:.4f}"],
            [f"best a Markov (TD) learner settles on: greedy policy {references['td_greedy_policy']} of its fixed point",
             f"{references['td_greedy']:.4f}"],
            [f"TD fixed point, acting with Boltzmann T = {TEMPERATURE}", f"{references['td_behaviour']:.4f}"],
            [f"P-Trace's good fixed point, acting with Boltzmann T = {TEMPERATURE}", f"{references['ptrace_good_behaviour']:.4f}"],
            [f"P-Trace's greedy policy at that fixed point", f"{references['ptrace_good_greedy']:.4f}"],
        ]),
        "",
        "A 1-step TD learner bootstraps A and B from the same C and D values, so it cannot tell them apart: "
        "its values of C and D average over both predecessors, action 1 looks best in C and D, and it settles "
        "on a policy worth 0 per trial. An actual-return learner's values of A and B are the real outcomes, "
        "which differ, so it can drive A to C and B to D and keep the values of C and D consistent with that.",
        "",
        "![payoff curves](payoff_curves.png)",
        "",
    ]
    if missing:
        lines += [f"Not run (not registered in `sb3_traces.ALGOS` when this ran): {', '.join(missing)}.", ""]
    lines += [f"Command: `python -m benchmarks.nonmarkov --scale {scale}`; raw results: `results.jsonl`.", ""]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def summary(records: list[dict[str, Any]]) -> dict[str, tuple[float, float]]:
    """Mean and CI half-width of the payoff per algorithm."""
    names = dict.fromkeys(r["key"]["algorithm"] for r in records)
    return {n: mean_ci([r["result"]["mean_payoff"] for r in records if r["key"]["algorithm"] == n]) for n in names}

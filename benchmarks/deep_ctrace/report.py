"""The report of ``benchmarks/deep_ctrace.py``: tables with 95 % intervals, differences, figures.

``python -m benchmarks.deep_ctrace --scale paper --report-only`` rewrites it from the records
alone, running nothing (as after the sweep stopped at its CPU budget)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.deep_ctrace import CARTPOLE, HEXAPOD, NOISE_MODELS, NOISY_CARTPOLE, NONMARKOV
from benchmarks.markdown import markdown_table
from benchmarks.stats import difference_ci, format_ci, mean_ci, verdict

#: hand-written discussion of the committed paper-scale results, appended to that report
DISCUSSION = Path(__file__).with_name("deep_ctrace_discussion.md")
CLASS_NAMES = {"dqn": "DQN", "ctrace_dqn": "CTraceDQN", "ptrace_dqn": "PTraceDQN"}
HYPER_NAMES = {"sb3": "SB3 defaults", "zoo": "rl-zoo3 CartPole"}
#: the model the noiseless cell is filed under (level 0 is one env, run once)
NOISE_MODELS_AT_ZERO = NOISE_MODELS[0]
MEASURE_NAMES = {
    CARTPOLE: ("greedy return (20 episodes)", "on-line return"),
    NOISY_CARTPOLE: ("greedy return (20 episodes)", "on-line return"),
    NONMARKOV: ("greedy policy's payoff", "payoff per trial, learning included"),
    HEXAPOD: ("greedy mickeys / 100 steps", "on-line mickeys / 100 steps"),
}


def learner(key: dict[str, Any]) -> str:
    """A learner's label: class, settings, and its variant if any (``cut_rule``)."""
    variant = ", cuts judged when training" if key["settings"]["kwargs"].get("cut_rule") == "training" else ""
    return f"{CLASS_NAMES[key['algorithm']]} ({HYPER_NAMES[key['settings']['hyper']]}{variant})"


def cell(key: dict[str, Any]) -> tuple[str, float] | None:
    """The noisy pole-and-cart's (model, level); None elsewhere."""
    env = key["settings"]["env"]
    return (env["noise_model"], env["noise_level"]) if env else None


def grouped(records: list[dict[str, Any]], domain: str) -> dict[tuple, list[dict[str, Any]]]:
    """Results of ``domain`` by (cell, learner), in the order the grid lists them."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for record in records:
        if record["key"]["domain"] == domain:
            groups.setdefault((cell(record["key"]), learner(record["key"])), []).append(record["result"])
    return groups


def ci_text(values: list[float], digits: int) -> str:
    return format_ci(values, digits) if len(values) else "-"


def measure_table(groups: dict[tuple, list[dict[str, Any]]], domain: str, digits: int) -> str:
    greedy_name, online_name = MEASURE_NAMES[domain]
    rows = []
    for (where, name), results in groups.items():
        row = [] if where is None else [where[0] if where[1] else "(none)", f"{100 * where[1]:g} %"]
        row += [name, len(results), ci_text([r["greedy_mean"] for r in results], digits),
                ci_text([r["online_mean"] for r in results], digits)]
        if domain in (CARTPOLE, NOISY_CARTPOLE):
            row.append(ci_text([r["online_last_10pct"] for r in results], digits))
            row.append(f"{sum(r['greedy_solved'] for r in results)}/{len(results[0]['greedy_returns']) * len(results)}")
        if domain == NONMARKOV:
            row.append(f"{sum(r['greedy_mean'] == 1.0 for r in results)}/{len(results)}")
        row += [f"{np.mean([r['segment_length'] for r in results]):.1f}" if "segment_length" in results[0] else "-",
                f"{np.mean([r['cpu_s'] for r in results]):.0f}"]
        rows.append(row)
    header = ([] if next(iter(groups))[0] is None else ["noise model", "level"]) + ["learner", "seeds", greedy_name, online_name]
    cartpole_columns = ["on-line, last 10 % of episodes", "greedy episodes at 500"]
    header += {CARTPOLE: cartpole_columns, NOISY_CARTPOLE: cartpole_columns,
               NONMARKOV: ["runs ending optimal"]}.get(domain, [])
    header += ["mean segment at the end (steps)", "CPU s per run"]
    return markdown_table(header, rows)


def differences(groups: dict[tuple, list[dict[str, Any]]], digits: int) -> list[list[Any]]:
    """Rows ``trace learner - DQN`` with the same settings, in the same cell: greedy and on-line."""
    rows = []
    for (where, name), results in groups.items():
        if name.startswith("DQN"):
            continue
        settings = name[name.index("(") + 1:].split(",")[0].rstrip(")")
        baseline = groups.get((where, f"DQN ({settings})"))
        if not baseline:
            continue
        row = [] if where is None else [where[0] if where[1] else "(none)", f"{100 * where[1]:g} %"]
        row.append(f"{name} − DQN ({settings})")
        for measure in ("greedy_mean", "online_mean"):
            diff, half = difference_ci([r[measure] for r in results], [r[measure] for r in baseline])
            row.append(f"{diff:+.{digits}f} ± {half:.{digits}f} ({verdict(diff, half)})" if not math.isnan(half) else f"{diff:+.{digits}f}")
        rows.append(row)
    return rows


def difference_table(groups: dict[tuple, list[dict[str, Any]]], domain: str, digits: int) -> str:
    greedy_name, online_name = MEASURE_NAMES[domain]
    header = ([] if next(iter(groups))[0] is None else ["noise model", "level"]) + ["difference (Welch 95 %)", greedy_name, online_name]
    return markdown_table(header, differences(groups, digits))


def pooled_noise_rows(records: list[dict[str, Any]], digits: int) -> list[list[Any]]:
    """Per settings, the trace learners against DQN over every noisy cell at once (level > 0),
    paired by cell and seed: the mean difference and, for each learner, the greedy return the
    noise cost it (level 0 minus the noisy cell, same seed); Student-t intervals over the pairs."""
    by_run = {(learner(r["key"]), cell(r["key"]), r["key"]["seed"]): r["result"] for r in records
              if r["key"]["domain"] == NOISY_CARTPOLE}
    rows = []
    for name in dict.fromkeys(n for n, _, _ in by_run):
        if name.startswith("DQN"):
            continue
        settings = name[name.index("(") + 1:].split(",")[0].rstrip(")")
        baseline = f"DQN ({settings})"
        pairs = [(where, seed) for n, where, seed in by_run if n == name and where[1] > 0
                 and (baseline, where, seed) in by_run
                 and all((who, (NOISE_MODELS_AT_ZERO, 0.0), seed) in by_run for who in (name, baseline))]
        if len(pairs) < 2:
            continue

        def values(who: str, measure: str) -> np.ndarray:
            return np.array([by_run[(who, where, seed)][measure] for where, seed in pairs])

        def lost(who: str) -> np.ndarray:
            zero = np.array([by_run[(who, (NOISE_MODELS_AT_ZERO, 0.0), seed)]["greedy_mean"] for _, seed in pairs])
            return zero - values(who, "greedy_mean")

        row = [f"{name} − {baseline}", len(pairs)]
        for difference in (values(name, "greedy_mean") - values(baseline, "greedy_mean"),
                           values(name, "online_mean") - values(baseline, "online_mean"),
                           lost(name) - lost(baseline)):
            mean, half = mean_ci(difference)
            row.append(f"{mean:+.{digits}f} ± {half:.{digits}f} ({verdict(mean, half)})")
        row += [format_ci(lost(baseline), digits), format_ci(lost(name), digits)]
        rows.append(row)
    return rows


def pooled_noise_table(records: list[dict[str, Any]], digits: int) -> str:
    header = ["paired difference over the noisy cells", "pairs (cell, seed)", "greedy return", "on-line return",
              "greedy return lost to noise", "lost to noise: DQN", "lost to noise: trace learner"]
    rows = pooled_noise_rows(records, digits)
    return markdown_table(header, rows) if rows else ""


# --------------------------------------------------------------------------- figures
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def curve_mean(results: list[dict[str, Any]]) -> np.ndarray:
    """Mean over seeds of each curve point (missing points ignored)."""
    curves = np.array([[np.nan if v is None else v for v in r["curve"]] for r in results], dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a point no seed has (no episode ended there): NaN
        return np.nanmean(curves, axis=0)


def write_curves(groups: dict[tuple, list[dict[str, Any]]], steps: int, title: str, ylabel: str, path: Path) -> None:
    """Learning curves (mean over seeds, 95 % band from 3 seeds on), one line per learner."""
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(9, 4.5))
    for (_, name), results in groups.items():
        mean = curve_mean(results)
        x = (np.arange(mean.size) + 1) * steps / mean.size
        line, = axes.plot(x, mean, label=f"{name} (n={len(results)})")
        if len(results) > 2:
            curves = np.array([[np.nan if v is None else v for v in r["curve"]] for r in results], dtype=float)
            half = np.array([mean_ci(c[~np.isnan(c)])[1] if np.sum(~np.isnan(c)) > 1 else np.nan for c in curves.T])
            axes.fill_between(x, mean - half, mean + half, color=line.get_color(), alpha=0.15)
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
            points = sorted((where[1], results) for (where, n), results in groups.items()
                            if n == name and (where[0] == model or where[1] == 0.0))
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


# --------------------------------------------------------------------------- report
SECTIONS = {
    CARTPOLE: ("CartPole-v1 (the must-show)", 1, "cartpole_v1.png", "episode return"),
    NOISY_CARTPOLE: ("Noisy pole-and-cart (+1 per step, 500-step episodes, random starts)", 1, "noisy_cartpole_curves.png", "episode return"),
    NONMARKOV: ("Non-Markov decision problem (one-hot observation)", 3, "nonmarkov.png", "payoff per trial (100-trial blocks)"),
    HEXAPOD: ("Hexapod (continuous observation, continuing task)", 0, "hexapod.png", "forward mickeys per 100 steps"),
}


def write_report(records: list[dict[str, Any]], scale: str, out: Path) -> str:
    """Write ``report.md`` and its figures into ``out``; return the text."""
    cpu_hours = sum(r["result"]["cpu_s"] for r in records) / 3600
    wall_hours = sum(r["elapsed_s"] for r in records) / 3600
    lines = [
        f"# C-Trace with a neural network against DQN ({scale} scale)",
        "",
        "`CTraceDQN` is SB3's DQN (same Q-network, optimiser, replay buffer sampling, exploration, target "
        "network) whose regression target is C-Trace's corrected truncated return instead of the 1-step "
        "target; `PTraceDQN` regresses on pure returns only (see `docs/deep_ctrace.md`). Every learner sees "
        "the same observation and reward as DQN. Settings: **SB3 defaults** (with the target-network and "
        "warm-up budget rule of `benchmarks/deep_baselines.py`) or **rl-zoo3 CartPole** (rl-zoo3's tuned DQN "
        "settings for CartPole-v1, on every domain), each used by DQN and the trace learners alike, so a "
        "difference between two rows with the same settings is the target's. Intervals: two-sided Student-t "
        "95 % over seeds; differences: Welch. 'Mean segment at the end': the average number of steps a "
        "sampled return runs before its bootstrap (1 for DQN), over 1,024 samples of the final buffer.",
        "",
        f"{len(records)} runs, {cpu_hours:.2f} CPU-hours ({wall_hours:.2f} worker-hours of wall-clock on a "
        "shared 2-core machine). Command: "
        f"`python -m benchmarks.deep_ctrace --scale {scale}`; raw results: `results.jsonl`.",
        "",
    ]
    for domain, (title, digits, figure, ylabel) in SECTIONS.items():
        groups = grouped(records, domain)
        if not groups:
            continue
        steps = next(r["key"]["settings"]["steps"] for r in records if r["key"]["domain"] == domain)
        seeds = sorted({r["key"]["seed"] for r in records if r["key"]["domain"] == domain})
        lines += [f"## {title}", "", f"{steps:,} training steps per run; seeds {seeds[0]}-{seeds[-1]} (the seeds column "
                  "gives each row's count).", "", measure_table(groups, domain, digits), "",
                  difference_table(groups, domain, digits), ""]
        if domain == NOISY_CARTPOLE:
            pooled = pooled_noise_table(records, digits)
            if pooled:
                lines += ["Over every noisy cell at once (4 and 8 %, both models), paired by cell and seed "
                          "(ours: the cells have few seeds each). 'Lost to noise': the noiseless run's greedy "
                          "return minus the noisy cell's, same seed; its difference says whether noise costs "
                          "the trace learner less (negative) than DQN.", "", pooled, ""]
            write_noise_figure(groups, out / "noisy_cartpole_noise.png")
            lines += ["![greedy return against noise](noisy_cartpole_noise.png)", ""]
            top_level = max(where[1] for where, _ in groups)
            curves = {k: v for k, v in groups.items() if k[0][1] == top_level and k[0][0] == "normalised"}
            write_curves(curves, steps, f"Noisy pole-and-cart, normalised noise {100 * top_level:g} %: on-line returns", ylabel, out / figure)
        else:
            write_curves(groups, steps, f"{title}: on-line learning curves", ylabel, out / figure)
        if domain == CARTPOLE:
            reloaded = [r["result"]["reloaded_acts_the_same"] for r in records if r["key"]["domain"] == domain]
            lines += [f"Saved, loaded and checked to act the same on the evaluation observations: {sum(reloaded)}/{len(reloaded)} models.", ""]
        lines += [f"![{domain}]({figure})", ""]
    if scale == "paper" and DISCUSSION.exists():
        lines += [DISCUSSION.read_text().strip(), ""]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


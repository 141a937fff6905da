"""Experiment 1: the noisy pole-and-cart (EXPERIMENTS.md, domain 1).

Learning time (trials until one trial balances 10,000 steps; runs that hit the cap are censored)
and robustness (learning frozen, 20 restarts from random small states, count those balancing
10,000 steps; a censored run scores 0) against the noise level 0-8 % for both noise models (sensor
noise and disturbance both on), for BOXES, AHC, 1-step QL, P-Trace, Q-Trace and C-Trace on the
162 boxes, 20 runs per cell, learning factor 0.5 (BOXES has none; AHC uses pole.c's constants).
Runs go through the compiled runner (``sb3_traces.runner.run_cartpole``), which gives the same
run as ``learn()``.

Exploration: the paper gives none, so the Boltzmann learners take theirs from
``exploration_rule`` (grid ``TEMPERATURES`` at zero noise on tuning seeds 100+, score the median
trials to criterion with censored runs counted at the cap), fixed for every noise level. BOXES
acts greedily on its statistics and AHC samples its actor, as in their originals.

SB3's DQN, PPO and A2C learn ``NoisyCartPole-v0`` (the 4 continuous variables, +1 per step, as the
spec offers for deep RL) under the same criterion, caps and robustness test
(``benchmarks/cartpole_deep.py``), on both noise models. PPO runs the tabular grid; at SB3's
speed (about 1,000-2,000 steps/s against the runner's millions) DQN and A2C get every other noise
level and fewer seeds per cell (``SCALES[...]["deep"]["runs"]``), and the report says how many.

An ablation runs model 1 with one noise source at a time (``SOURCES``) at two levels.

Writes ``tuning.jsonl``, ``results.jsonl``, ``ablation.jsonl``, ``report.md``, ``learning_time.png``,
``robustness.png``::

    python -m benchmarks.cartpole --scale quick
    python -m benchmarks.cartpole --scale paper
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.cartpole_deep import DEEP_DOMAIN, run_deep_cartpole
from benchmarks.experiment_cli import SweepOptions, experiment_main
from benchmarks.exploration_rule import choose_temperatures
from benchmarks.markdown import markdown_table
from benchmarks.stats import format_ci
from sb3_traces.sweep import make_grid

DOMAIN = "NoisyCartPoleBoxes-v0"
NOISE_MODELS = ("proportional", "normalised")
#: the paper's noise levels, 0-8 %
PAPER_LEVELS = tuple(round(0.01 * i, 2) for i in range(9))
CRITERION = 10_000
RESTARTS = 20
BOLTZMANN_LEARNERS = ("qlearning", "ptrace", "qtrace", "ctrace")
OWN_EXPLORATION = ("boxes", "ahc")
SCALES = {
    "quick": {
        "levels": (0.0, 0.04), "models": NOISE_MODELS, "seeds": range(2), "max_trials": 1_000, "max_steps": 300_000,
        "temperatures": (0.005, 0.02), "tuning_seeds": range(100, 101),
        "deep": {"runs": {"dqn": {"seeds": range(1), "levels": (0.0,)}}, "max_steps": 3_000},  # a smoke run
        "ablation": {"levels": (0.04,), "seeds": range(1)},
    },
    "paper": {
        "levels": PAPER_LEVELS, "models": NOISE_MODELS, "seeds": range(20),
        "max_trials": 5_000, "max_steps": 500_000,
        "temperatures": (0.005, 0.01, 0.02, 0.05), "tuning_seeds": range(100, 103),
        # PPO stops at the criterion after 35k-130k steps (under a minute a run) and gets the tabular
        # grid; DQN spends the whole 500k-step cap (about 5 min) and A2C 50k-480k steps (1-9 min), so
        # they get every other level and fewer seeds
        "deep": {"runs": {"ppo": {"seeds": range(20), "levels": PAPER_LEVELS},
                          "dqn": {"seeds": range(2), "levels": PAPER_LEVELS[::2]},
                          "a2c": {"seeds": range(1), "levels": PAPER_LEVELS[::2]}}},
        "ablation": {"levels": (0.04, 0.08), "seeds": range(20)},
    },
}


def _algorithm(name: str):
    """The class behind a name: ``ALGOS`` when registered there, else the baseline's own module."""
    from sb3_traces.registry import ALGOS

    if name in ALGOS:
        return ALGOS[name]
    if name == "boxes":
        from sb3_traces.boxes import BOXES

        return BOXES
    if name == "ahc":
        from sb3_traces.ahc import AHC

        return AHC
    raise ValueError(f"unknown cart-pole algorithm {name!r}")


def run_tabular(key: dict[str, Any]) -> dict[str, Any]:
    """One compiled learning run to the criterion (or the cap), then the robustness test."""
    from sb3_traces.runner import cartpole_robustness, run_cartpole

    s = key["settings"]
    algorithm = _algorithm(key["algorithm"])
    noise = {"noise_model": s["noise_model"], "noise_level": s["noise_level"],
             "sensor_noise": s.get("sensor_noise", True), "disturbance": s.get("disturbance", True)}
    run = run_cartpole(
        algorithm, key["seed"], **noise,
        criterion=CRITERION, max_trials=s["max_trials"], max_total_steps=s["max_steps"], **s["hyper"],
    )
    robustness = 0
    if not run.censored:
        robustness = cartpole_robustness(
            run, algorithm, 1_000_000 + key["seed"], **noise, restarts=RESTARTS, criterion=CRITERION,
        )
    return {"trials_to_criterion": run.trials_to_criterion, "censored": run.censored, "trials": run.trials,
            "steps": run.steps, "robustness": robustness}


def run_cartpole_key(key: dict[str, Any]) -> dict[str, Any]:
    """The sweep's run function: tabular keys to the compiled runner, deep ones to SB3."""
    if key["domain"] == DEEP_DOMAIN:
        return run_deep_cartpole(key, CRITERION, RESTARTS)
    return run_tabular(key)


def tabular_settings(config: dict[str, Any], model: str, level: float, hyper: dict[str, Any]) -> dict[str, Any]:
    return {"noise_model": model, "noise_level": level, "max_trials": config["max_trials"],
            "max_steps": config["max_steps"], "hyper": hyper}


def tuning_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    keys = []
    for temperature in config["temperatures"]:
        settings = tabular_settings(config, "proportional", 0.0, {"temperature": temperature})
        keys += make_grid(list(BOLTZMANN_LEARNERS), [DOMAIN], config["tuning_seeds"], [settings])
    return keys


def main_keys(config: dict[str, Any], chosen: dict[str, float]) -> list[dict[str, Any]]:
    """Every run, seed-major: a sweep stopped early still covers every cell with its first seeds."""
    keys = []
    for name in [*OWN_EXPLORATION, *BOLTZMANN_LEARNERS]:
        hyper = {"temperature": chosen[name]} if name in chosen else {}
        cells = [tabular_settings(config, m, level, hyper) for m in config["models"] for level in config["levels"]]
        keys += make_grid([name], [DOMAIN], config["seeds"], cells)
    deep = config["deep"]
    caps = {"max_trials": config["max_trials"], "max_steps": deep.get("max_steps", config["max_steps"])}
    for name, grid in deep["runs"].items():
        cells = [{"noise_model": m, "noise_level": level, **caps} for m in config["models"] for level in grid["levels"]]
        keys += make_grid([name], [DEEP_DOMAIN], grid["seeds"], cells)
    return sorted(keys, key=lambda k: k["seed"])


#: the noise sources separately (model 1): which one makes the proportional model hard
SOURCES = {"sensor noise only": {"sensor_noise": True, "disturbance": False},
           "disturbance only": {"sensor_noise": False, "disturbance": True}}


def ablation_keys(config: dict[str, Any], chosen: dict[str, float]) -> list[dict[str, Any]]:
    """Model 1 with one noise source at a time, same learners, temperatures and caps."""
    keys = []
    for name in [*OWN_EXPLORATION, *BOLTZMANN_LEARNERS]:
        hyper = {"temperature": chosen[name]} if name in chosen else {}
        cells = [{**tabular_settings(config, "proportional", level, hyper), **switches}
                 for level in config["ablation"]["levels"] for switches in SOURCES.values()]
        keys += make_grid([name], [DOMAIN], config["ablation"]["seeds"], cells)
    return sorted(keys, key=lambda k: k["seed"])


def ablation_section(records: list[dict[str, Any]]) -> list[str]:
    """Learning time and robustness per noise source (model 1)."""
    names = list(dict.fromkeys(r["key"]["algorithm"] for r in records))
    rows = []
    for source, switches in SOURCES.items():
        for level in sorted({r["key"]["settings"]["noise_level"] for r in records}):
            cell = {n: [r["result"] for r in records if r["key"]["algorithm"] == n and r["key"]["settings"]["noise_level"] == level
                        and all(r["key"]["settings"][k] == v for k, v in switches.items())] for n in names}
            rows.append([source, f"{level:.0%}", *[f"{_median_text(cell[n])}; {format_ci([r['robustness'] for r in cell[n]], 1)}"
                                                  for n in names]])
    return ["## Which noise source makes model 1 hard (ablation)", "",
            "Model 1 (proportional) with only one source switched on; each cell: trials to criterion "
            "(median [quartiles], censored) ; robustness mean ± CI.", "",
            markdown_table(["source", "noise", *names], rows), ""]


def censored_median(results: list[dict[str, Any]]) -> tuple[float, float, float]:
    """Median and quartiles of trials to criterion, censored runs counted as +inf (so a statistic
    is inf when that share of runs is censored)."""
    values = np.array([math.inf if r["censored"] else r["trials_to_criterion"] for r in results], dtype=float)
    low, median, high = np.quantile(values, [0.25, 0.5, 0.75], method="lower")
    return float(median), float(low), float(high)


def cells(records: list[dict[str, Any]]) -> dict[tuple[str, str, float], list[dict[str, Any]]]:
    grouped: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for r in records:
        s = r["key"]["settings"]
        grouped.setdefault((r["key"]["algorithm"], s["noise_model"], s["noise_level"]), []).append(r["result"])
    return grouped


def write_figures(records: list[dict[str, Any]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grouped = cells(records)
    max_trials = records[0]["key"]["settings"]["max_trials"]
    names = list(dict.fromkeys(k[0] for k in grouped))
    deep = {r["key"]["algorithm"] for r in records if r["key"]["domain"] == DEEP_DOMAIN}
    models = list(dict.fromkeys(k[1] for k in grouped))
    for metric, filename in (("learning time", "learning_time.png"), ("robustness", "robustness.png")):
        figure, axes = plt.subplots(1, len(models), figsize=(6 * len(models), 4.5), sharey=True, squeeze=False)
        for axis, model in zip(axes[0], models):
            for name in names:
                levels = sorted(level for (n, m, level) in grouped if n == name and m == model)
                x = np.array(levels) * 100
                style = {"linestyle": "--", "marker": "s", "label": f"{name} (SB3)"} if name in deep else {"marker": "o", "label": name}
                if metric == "robustness":
                    y = [np.mean([r["robustness"] for r in grouped[(name, model, level)]]) for level in levels]
                    axis.plot(x, y, **style)
                    continue
                stats = [censored_median(grouped[(name, model, level)]) for level in levels]
                median = np.array([s[0] for s in stats])
                finite = np.isfinite(median)
                cap = max_trials
                line, = axis.plot(x[finite], median[finite], **style)
                low = np.array([s[1] for s in stats])
                high = np.minimum(np.array([s[2] for s in stats]), cap)
                axis.fill_between(x[finite], low[finite], high[finite], color=line.get_color(), alpha=0.12)
                axis.plot(x[~finite], np.full((~finite).sum(), cap), marker="x", linestyle="none", color=line.get_color())
                censored = [sum(r["censored"] for r in grouped[(name, model, level)]) for level in levels]
                for xi, yi, c in zip(x, np.where(finite, median, cap), censored):
                    if c:
                        axis.annotate(str(c), (xi, yi), fontsize=7, color=line.get_color(), xytext=(2, 2), textcoords="offset points")
            axis.set_title(f"noise model: {model}")
            axis.set_xlabel("noise level (%)")
            axis.set_xlim(-0.3, 100 * max(k[2] for k in grouped if k[1] == model) + 0.3)
            if metric == "learning time":
                axis.set_yscale("log")
                axis.set_ylabel("trials to criterion (median)")
            else:
                axis.set_ylabel(f"robustness score (mean of 0-{RESTARTS}; censored runs = 0)")
        axes[0][-1].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        caption = {"learning time": f"median, quartile band; numbers: censored runs; x: median censored (at the {max_trials:,}-trial cap)",
                   "robustness": "frozen greedy policy, 20 restarts; censored runs score 0"}[metric]
        figure.suptitle(f"Noisy pole-and-cart: {metric} ({caption})", fontsize=10)
        figure.tight_layout()
        figure.savefig(out / filename, dpi=120)
        plt.close(figure)


def _median_text(results: list[dict[str, Any]]) -> str:
    median, low, high = censored_median(results)
    censored = sum(r["censored"] for r in results)
    text = "censored" if math.isinf(median) else f"{median:.0f} [{low:.0f}-{'>cap' if math.isinf(high) else f'{high:.0f}'}]"
    return f"{text} ({censored}/{len(results)} c)" if censored else text


def write_report(tuning, records, chosen, tuning_means, scale: str, out: Path, ablation=()) -> str:
    write_figures(records, out)
    tabular = [r for r in records if r["key"]["domain"] == DOMAIN]
    deep_records = [r for r in records if r["key"]["domain"] == DEEP_DOMAIN]
    grouped = cells(records)
    names = list(dict.fromkeys(r["key"]["algorithm"] for r in [*tabular, *deep_records]))
    deep_names = {r["key"]["algorithm"] for r in deep_records}
    header = ["noise", *[f"{n} (SB3)" if n in deep_names else n for n in names]]
    config = tabular[0]["key"]["settings"]

    def cell_text(name, model, level, text_of):
        results = grouped.get((name, model, level))
        return text_of(results) if results else "not run"

    sections = []
    for model in dict.fromkeys(r["key"]["settings"]["noise_model"] for r in tabular):
        levels = sorted({k[2] for k in grouped if k[1] == model})
        time_rows = [[f"{level:.0%}", *[cell_text(n, model, level, _median_text) for n in names]] for level in levels]
        robust_rows = [[f"{level:.0%}", *[cell_text(n, model, level, lambda rs: format_ci([r["robustness"] for r in rs], 1))
                                          for n in names]] for level in levels]
        sections += [f"### Noise model: {model}", "", "Trials to criterion: median [quartiles] (censored runs / runs).", "",
                     markdown_table(header, time_rows), "",
                     "Robustness score (0-20): mean ± 95 % t half-width; censored runs score 0.", "",
                     markdown_table(header, robust_rows), ""]
    deep_text = ""
    if deep_records:
        tabular_levels = sorted({r["key"]["settings"]["noise_level"] for r in tabular})

        def grid_text(name: str) -> str:
            runs = [r["key"] for r in deep_records if r["key"]["algorithm"] == name]
            levels = sorted({k["settings"]["noise_level"] for k in runs})
            shown = "every level" if levels == tabular_levels else ", ".join(f"{level:.0%}" for level in levels)
            seeds = len({k["seed"] for k in runs})
            return f"{name} {seeds} seed{'s' if seeds > 1 else ''} at {shown}"

        grids = "; ".join(grid_text(n) for n in dict.fromkeys(r["key"]["algorithm"] for r in deep_records))
        deep_caps = deep_records[0]["key"]["settings"]
        same = deep_caps["max_steps"] == config["max_steps"]
        deep_text = (f"SB3 columns: `{DEEP_DOMAIN}` (the four continuous variables, +1 per step), SB3 defaults by the "
                     f"rule in `benchmarks/deep_baselines.py`, the same criterion and frozen robustness test (deterministic "
                     f"actions; restart seeds 1,000,000 + {RESTARTS} × run seed + restart), "
                     + ("the same caps; " if same else f"caps {deep_caps['max_trials']:,} trials or {deep_caps['max_steps']:,} steps; ")
                     + 
                     f"{len(deep_records)} runs: {grids} (SB3 steps about a thousand times slower than the "
                     f"compiled tabular runner, so the slow ones get fewer runs).")
    temperatures = sorted({t for by_t in tuning_means.values() for t in by_t})
    tuning_rows = [[n, *[f"{tuning_means[n][t]:.0f}" for t in temperatures], chosen[n]] for n in tuning_means]
    seeds = sorted({r["key"]["seed"] for r in tabular})
    lines = [
        f"# Noisy pole-and-cart ({scale} scale)",
        "",
        f"{len(tabular):,} tabular runs: {len(seeds)} seeds per cell, caps {config['max_trials']:,} trials or "
        f"{config['max_steps']:,} steps (a run reaching a cap first is censored). Criterion: one trial of {CRITERION:,} "
        f"steps. Robustness: {RESTARTS} frozen greedy restarts from uniform ±0.05 states, seeds 1,000,000 + run seed.",
        "",
        deep_text,
        "",
        "![learning time](learning_time.png)",
        "",
        "![robustness](robustness.png)",
        "",
        *sections,
        "## Exploration (one rule for all: `benchmarks/exploration_rule.py`)",
        "",
        f"Boltzmann T per learner: lowest median trials to criterion (censored = cap) at zero noise over tuning seeds "
        f"{sorted({r['key']['seed'] for r in tuning})}; BOXES and AHC use their own action rules.",
        "",
        markdown_table(["learner", *[f"T = {t:g}" for t in temperatures], "chosen T"], tuning_rows),
        "",
        *(ablation_section(list(ablation)) if ablation else []),
        f"Command: `python -m benchmarks.cartpole --scale {scale}`; raw results: `results.jsonl`, `tuning.jsonl`.",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def tuning_score(record: dict[str, Any]) -> float:
    """Trials to criterion, censored runs at the cap (lower is better)."""
    result = record["result"]
    return float(record["key"]["settings"]["max_trials"] if result["censored"] else result["trials_to_criterion"])


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    out.mkdir(parents=True, exist_ok=True)
    config = SCALES[scale]
    tuning = options.run(run_cartpole_key, tuning_keys(config), out / "tuning.jsonl", "cart-pole tuning runs")
    chosen, tuning_means = choose_temperatures(tuning, tuning_score, higher_is_better=False, statistic=np.median)
    records = options.run(run_cartpole_key, main_keys(config, chosen), out / "results.jsonl", "cart-pole runs")
    ablation = options.run(run_cartpole_key, ablation_keys(config, chosen), out / "ablation.jsonl", "cart-pole ablation runs")
    write_report(tuning, records, chosen, tuning_means, scale, out, ablation)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("cartpole", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])

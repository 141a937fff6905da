"""Experiment 2: the non-Markov decision problem (docs/experiments.md, section 2; the paper's Table 1).

Protocol: 10,000 trials per run (2 steps each), seeds 0-9, metric the average payoff per trial over
all trials, learning included. Tabular learners through SB3's ``learn()``: learning factor 0.5,
gamma 0.99, Boltzmann T = 1.0 for QL, P-Trace, Q-Trace and C-Trace; AHC with its own defaults.
SB3's DQN, PPO, A2C get the same budget of environment steps (``deep_baselines``). Reference points
by exact enumeration (``nonmarkov_reference``).

Writes ``results.jsonl`` (one line per run), ``report.md`` and ``payoff_curves.png``::

    python -m benchmarks.nonmarkov --scale quick     # 1,000 trials, seeds 0-1 (well under a minute)
    python -m benchmarks.nonmarkov --scale paper     # 10,000 trials, seeds 0-9
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.monitor import Monitor

from benchmarks.deep_baselines import DEEP_ALGOS, make_deep_model
from benchmarks.common.experiment_cli import SweepOptions, experiment_main
from benchmarks.common.markdown import markdown_table
from benchmarks.nonmarkov_reference import memoryless_payoff, reference_points, deterministic
from benchmarks.common.stats import format_ci, mean_ci
from sb3_traces.registry import ALGOS
from sb3_traces.sweep import make_grid

ENV_ID = "NonMarkov-v0"
TRIAL_STEPS = 2
GAMMA = 0.99
TEMPERATURE = 1.0
TABULAR = ("ptrace", "qtrace", "ctrace", "qlearning", "ahc")
#: hyper-parameters of each tabular learner (part of the run key, so a change reruns it)
#: the initial value of the tables: ours, the paper gives none (0, as in its era's tabular learners)
Q_INIT = 0.0
_PAPER = {"learning_rate": 0.5, "gamma": GAMMA, "temperature": TEMPERATURE, "q_init": Q_INIT}
TABULAR_HYPER: dict[str, dict[str, Any]] = {"ptrace": _PAPER, "qtrace": _PAPER, "ctrace": _PAPER, "qlearning": _PAPER, "ahc": {}}
SCALES = {
    "quick": {"trials": 1_000, "seeds": range(2), "deep": ("dqn", "ppo")},
    "paper": {"trials": 10_000, "seeds": range(10), "deep": DEEP_ALGOS},
}
BLOCK = 100  # trials per point of the learning curve


def available_algorithms(names: tuple[str, ...]) -> tuple[list[str], list[str]]:
    """``(registered, missing)``: an algorithm not in ``ALGOS`` (yet) is reported, not faked."""
    return [n for n in names if n in ALGOS], [n for n in names if n not in ALGOS]


def greedy_policy(model: Any) -> tuple[int, ...]:
    """The model's deterministic action in A, B, C, D."""
    return tuple(int(model.predict(np.array([s]), deterministic=True)[0][0]) for s in range(4))


def run_nonmarkov(key: dict[str, Any]) -> dict[str, Any]:
    """One run: learn for ``trials`` trials, return the average payoff per trial and the curve."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    name, seed, settings = key["algorithm"], key["seed"], key["settings"]
    trials = settings["trials"]
    env = Monitor(gym.make(ENV_ID))
    budget = TRIAL_STEPS * trials
    if name in DEEP_ALGOS:
        model = make_deep_model(name, env, seed, budget)
    else:
        model = ALGOS[name](env, seed=seed, **settings["hyper"])
    model.learn(total_timesteps=budget)
    payoffs = np.asarray(env.get_episode_rewards()[:trials])
    if payoffs.size != trials:
        raise RuntimeError(f"{name} ran {payoffs.size} trials, expected {trials}")
    policy = greedy_policy(model)
    return {
        "mean_payoff": float(payoffs.mean()),
        "curve": [round(float(b), 4) for b in payoffs.reshape(-1, BLOCK).mean(axis=1)],
        "greedy_policy": "".join(map(str, policy)),
        "greedy_payoff": memoryless_payoff(deterministic(policy)),
    }


def make_keys(scale: str) -> tuple[list[dict[str, Any]], list[str]]:
    """The run keys of a scale and the algorithms left out because they are not registered."""
    config = SCALES[scale]
    tabular, missing = available_algorithms(TABULAR)
    keys = []
    for name in [*tabular, *config["deep"]]:
        hyper = TABULAR_HYPER.get(name, {"budget_rule": "deep_baselines"})
        keys += make_grid([name], [ENV_ID], config["seeds"], [{"trials": config["trials"], "hyper": hyper}])
    return keys, missing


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
    rows.append(["**mean ± 95 % CI**", *[format_ci([by[(n, s)]["mean_payoff"] for s in seeds]) for n in names]])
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
        f"SB3 defaults with the budget rule of `benchmarks/deep_baselines.py`, {TRIAL_STEPS * trials:,} environment "
        "steps. CI: two-sided Student-t 95 % interval over seeds.",
        "",
        markdown_table(["seed", *names], rows + greedy + optimal_share),
        "",
        "## Reference points (exact enumeration, `benchmarks/nonmarkov_reference.py`)",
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


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """Run (or resume) the sweep of ``scale`` into ``out`` and write the report."""
    out.mkdir(parents=True, exist_ok=True)
    keys, missing = make_keys(scale)
    records = options.run(run_nonmarkov, keys, out / "results.jsonl", "non-Markov runs")
    write_report(records, missing, scale, out)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("nonmarkov", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])

"""The sweep behind the Q-table learners' default exploration: ``relative_temperature`` and gamma.

Every learner starts from its class defaults (``temperature="auto"``, ``q_init="optimistic"``) with
``relative_temperature`` and ``gamma`` set by the grid, learns the 162-box cart-pole
(``NoisyCartPoleBoxes-v0``, no noise) for 200,000 steps or the hexapod (``Hexapod-v0``) for
20,000, and its greedy policy is scored: steps balanced from the zero start (a success at 1,000 or
more) and forward mickeys per 100 steps over 2,000 steps from a fixed start (seed 10,000), as a
fraction of the hand-crafted gait's 7,412 (a success at 0.8 or more).

The rule (applied to every learner alike): each learner's default ``relative_temperature`` is the
grid value with the most successes over the shipped tasks it suits, each at the discount the task
declares (the cart-pole 0.99, the hexapod 0.9), ties to the larger value (more exploration).
P-Trace suits episodic tasks only (it drops a truncated episode's returns), so the cart-pole
alone. The table of every cell is the report; ``docs/algorithms.md`` discusses it.

Writes ``results.jsonl`` and ``report.md``::

    python -m benchmarks.default_exploration --scale quick
    python -m benchmarks.default_exploration --scale paper
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from benchmarks.experiment_cli import SweepOptions, experiment_main
from benchmarks.markdown import markdown_table
from sb3_traces.sweep import make_grid, run_id

GAIT_MICKEYS = 7_412  # the hand-crafted gait, per 100 steps (benchmarks/results/hexapod)
TASKS = {
    "NoisyCartPoleBoxes-v0": {"steps": 200_000, "success": 1_000, "discount": 0.99},
    "Hexapod-v0": {"steps": 20_000, "success": 0.8, "discount": 0.9},
}
#: learner -> the tasks it suits, and any setting it needs beyond the grid
LEARNERS: dict[str, dict[str, Any]] = {
    "ctrace": {"tasks": tuple(TASKS)},
    "qtrace": {"tasks": tuple(TASKS)},
    "ptrace": {"tasks": ("NoisyCartPoleBoxes-v0",)},
    "qlearning": {"tasks": tuple(TASKS)},
    "sarsa_lambda": {"tasks": tuple(TASKS), "hyper": {"learning_rate": 0.1}},
    "q_lambda": {"tasks": tuple(TASKS), "hyper": {"learning_rate": 0.1}},
}
RATIOS = (0.01, 0.02, 0.03, 0.05, 0.1, 0.2)
#: each scale is a list of blocks; "declared" = each task at the discount it declares. The paper
#: scale: every learner at the declared discounts (the rule's data), and the two learners the
#: paper compares on the hexapod at three discounts (the sensitivity behind the declared ones)
SCALES = {
    "quick": [{"ratios": (0.05, 0.1), "gammas": "declared", "seeds": range(1), "learners": ("ctrace", "qlearning"),
               "steps_fraction": 0.1}],
    "paper": [{"ratios": RATIOS, "gammas": "declared", "seeds": range(5), "learners": tuple(LEARNERS),
               "steps_fraction": 1.0},
              {"ratios": (0.05, 0.1, 0.2), "gammas": (0.9, 0.95, 0.99), "seeds": range(5),
               "learners": ("ctrace", "qlearning"), "steps_fraction": 1.0}],
}


def cartpole_greedy_steps(model: Any) -> int:
    env = gym.make("NoisyCartPoleBoxes-v0")
    observation, _ = env.reset(seed=1_000)
    steps = 0
    while True:
        observation, _, terminated, truncated, _ = env.step(int(model.predict(observation, deterministic=True)[0]))
        steps += 1
        if terminated or truncated:
            return steps


def hexapod_greedy_fraction(model: Any, steps: int = 2_000) -> float:
    env = gym.make("Hexapod-v0")
    observation, _ = env.reset(seed=10_000)
    forward = 0
    for _ in range(steps):
        observation, _, terminated, truncated, info = env.step(int(model.predict(observation, deterministic=True)[0]))
        forward += info["forward_mickeys"]
        if terminated or truncated:
            observation, _ = env.reset()
    return 100.0 * forward / steps / GAIT_MICKEYS


def run_cell(key: dict[str, Any]) -> dict[str, Any]:
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)
    from sb3_traces.registry import ALGOS

    s = key["settings"]
    model = ALGOS[key["algorithm"]](key["domain"], seed=key["seed"], gamma=s["gamma"],
                                    relative_temperature=s["relative_temperature"], **s["hyper"])
    model.learn(s["steps"])
    score = cartpole_greedy_steps(model) if key["domain"] == "NoisyCartPoleBoxes-v0" else hexapod_greedy_fraction(model)
    return {"score": float(score), "final_temperature": float(model.policy.temperature)}


def keys(blocks: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Every block's runs, once each (blocks may overlap)."""
    grid = {}
    for block in blocks:
        for key in block_keys(block):
            grid[run_id(key)] = key
    return list(grid.values())


def block_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    grid = []
    for name in config["learners"]:
        for task in LEARNERS[name]["tasks"]:
            gammas = (TASKS[task]["discount"],) if config["gammas"] == "declared" else config["gammas"]
            cells = [{"relative_temperature": r, "gamma": g, "hyper": LEARNERS[name].get("hyper", {}),
                      "steps": int(TASKS[task]["steps"] * config["steps_fraction"])}
                     for r in config["ratios"] for g in gammas]
            grid += make_grid([name], [task], config["seeds"], cells)
    return grid


def successes(records: list[dict[str, Any]], name: str, task: str, ratio: float, gamma: float) -> tuple[int, int]:
    cell = [r["result"]["score"] for r in records if r["key"]["algorithm"] == name and r["key"]["domain"] == task
            and r["key"]["settings"]["relative_temperature"] == ratio and r["key"]["settings"]["gamma"] == gamma]
    return sum(score >= TASKS[task]["success"] for score in cell), len(cell)


def chosen_ratios(records: list[dict[str, Any]]) -> dict[str, tuple[float, int]]:
    """The rule: per learner, the ratio with the most successes over its tasks at their declared
    discounts (ties: the larger ratio)."""
    chosen = {}
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        tasks = [t for t in LEARNERS[name]["tasks"] if any(r["key"]["domain"] == t for r in records)]
        totals = {ratio: sum(successes(records, name, t, ratio, TASKS[t]["discount"])[0] for t in tasks) for ratio in ratios}
        best = max(ratios, key=lambda ratio: (totals[ratio], ratio))
        chosen[name] = (best, totals[best])
    return chosen


def write_report(records: list[dict[str, Any]], scale: str, out: Path) -> str:
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    rows = []
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        for task in LEARNERS[name]["tasks"]:
            for gamma in sorted({r["key"]["settings"]["gamma"] for r in records if r["key"]["domain"] == task}):
                counts = [successes(records, name, task, ratio, gamma) for ratio in ratios]
                if not any(n for _, n in counts):
                    continue
                declared = " (declared)" if gamma == TASKS[task]["discount"] else ""
                rows.append([name, task, f"{gamma}{declared}", *[f"{k}/{n}" if n else "-" for k, n in counts]])
    chosen = chosen_ratios(records)
    lines = [
        f"# The default exploration: relative temperature and discount ({scale} scale)",
        "",
        "Runs that reach the bar: the cart-pole's greedy policy balancing >= 1,000 steps after 200,000 steps; the "
        "hexapod's greedy policy walking >= 0.8 of the hand-crafted gait after 20,000 steps. `q_init='optimistic'`, "
        "`temperature='auto'`; SARSA(lambda) and Q(lambda) at learning rate 0.1 (their default).",
        "",
        markdown_table(["learner", "task", "gamma", *[f"ratio {r:g}" for r in ratios]], rows),
        "",
        "The rule's choice (most successes at the tasks' declared discounts, ties to the larger ratio):",
        "",
        markdown_table(["learner", "default relative_temperature", "successes"],
                       [[n, f"{ratio:g}", total] for n, (ratio, total) in chosen.items()]),
        "",
        f"Command: `python -m benchmarks.default_exploration --scale {scale}`; raw results: `results.jsonl`.",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_cell, keys(SCALES[scale]), out / "results.jsonl", "default-exploration runs")
    write_report(records, scale, out)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("default_exploration", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])

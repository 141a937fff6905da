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

Writes ``results.jsonl`` and ``report.md``; ``results_first_start_rule.jsonl`` holds the hexapod
runs made under the first optimistic start (``FIRST_RULE``), which the report shows beside the
current one::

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
from sb3_traces.sweep import ResultsFile, make_grid, run_id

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
Q_INIT_VARIANTS = (310.0, 620.0)
#: the first optimistic start, replaced because it held ~3 times a walking policy's value on the
#: hexapod; its hexapod runs (made by the version that had it) are kept as the start's sensitivity
FIRST_RULE = "every untried entry at max(0, r_max) / (1 - gamma), r_max the largest single reward: about 2,000"
FIRST_RULE_RESULTS = "results_first_start_rule.jsonl"
#: each scale is a list of blocks; "declared" = each task at the discount it declares. The paper
#: scale: every learner at the declared discounts (the rule's data), and the two learners the
#: paper compares on the hexapod at three discounts (the sensitivity behind the declared ones)
SCALES = {
    "quick": [{"ratios": (0.05, 0.1), "gammas": "declared", "seeds": range(1), "learners": ("ctrace", "qlearning"),
               "steps_fraction": 0.1}],
    "paper": [{"ratios": RATIOS, "gammas": "declared", "seeds": range(5), "learners": tuple(LEARNERS),
               "steps_fraction": 1.0},
              {"ratios": (0.05, 0.1, 0.2), "gammas": (0.9, 0.95, 0.99), "seeds": range(5),
               "learners": ("ctrace", "qlearning"), "steps_fraction": 1.0},
              # the start's sensitivity on the hexapod: fixed starts at 0.5 and 1 times the gait's
              # discounted reward (62 / (1 - 0.9)), at each learner's default ratio
              {"ratios": "default", "gammas": "declared", "seeds": range(5), "learners": ("ctrace", "qlearning"),
               "tasks": ("Hexapod-v0",), "q_inits": Q_INIT_VARIANTS, "steps_fraction": 1.0}],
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


def default_ratio(name: str) -> float:
    from sb3_traces.registry import ALGOS

    return ALGOS[name].default_relative_temperature


def block_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    grid = []
    for name in config["learners"]:
        base = LEARNERS[name].get("hyper", {})
        hypers = [{**base, "q_init": q} for q in config["q_inits"]] if "q_inits" in config else [base]
        ratios = (default_ratio(name),) if config["ratios"] == "default" else config["ratios"]
        for task in config.get("tasks", LEARNERS[name]["tasks"]):
            gammas = (TASKS[task]["discount"],) if config["gammas"] == "declared" else config["gammas"]
            cells = [{"relative_temperature": r, "gamma": g, "hyper": hyper,
                      "steps": int(TASKS[task]["steps"] * config["steps_fraction"])}
                     for r in ratios for g in gammas for hyper in hypers]
            grid += make_grid([name], [task], config["seeds"], cells)
    return grid


def scores(records: list[dict[str, Any]], name: str, task: str, ratio: float, gamma: float,
           hyper: dict[str, Any] | None = None) -> list[float]:
    """The cell's scores; ``hyper`` None: the learner's own settings (no q_init variant)."""
    hyper = LEARNERS[name].get("hyper", {}) if hyper is None else hyper
    return [r["result"]["score"] for r in records if r["key"]["algorithm"] == name and r["key"]["domain"] == task
            and r["key"]["settings"]["relative_temperature"] == ratio and r["key"]["settings"]["gamma"] == gamma
            and r["key"]["settings"]["hyper"] == hyper]


def successes(records: list[dict[str, Any]], name: str, task: str, ratio: float, gamma: float,
              hyper: dict[str, Any] | None = None) -> tuple[int, int]:
    cell = scores(records, name, task, ratio, gamma, hyper)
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


def success_rows(records: list[dict[str, Any]], ratios: list[float]) -> list[list[str]]:
    """Per learner, task and discount: runs at the bar / runs, at each ratio."""
    rows = []
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        for task in LEARNERS[name]["tasks"]:
            for gamma in sorted({r["key"]["settings"]["gamma"] for r in records if r["key"]["domain"] == task}):
                counts = [successes(records, name, task, ratio, gamma) for ratio in ratios]
                if not any(n for _, n in counts):
                    continue
                declared = " (declared)" if gamma == TASKS[task]["discount"] else ""
                rows.append([name, task, f"{gamma}{declared}", *[f"{k}/{n}" if n else "-" for k, n in counts]])
    return rows


def write_report(records: list[dict[str, Any]], scale: str, out: Path,
                 first_rule: list[dict[str, Any]] | None = None) -> str:
    """The report; ``first_rule``: the hexapod runs made under the first optimistic start
    (``FIRST_RULE``), kept as the start's sensitivity."""
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    rows = success_rows(records, ratios)
    first_rule = first_rule or []
    chosen = chosen_ratios(records)
    start_rows = []
    task = "Hexapod-v0"
    gamma = TASKS[task]["discount"]
    for name in ("ctrace", "qlearning"):
        ratio = default_ratio(name)
        starts = [("'optimistic' (the default)", None, records), ("the first rule", None, first_rule),
                  *[(f"{q:g}", {**LEARNERS[name].get("hyper", {}), "q_init": q}, records) for q in Q_INIT_VARIANTS]]
        for label, hyper, source in starts:
            cell = scores(source, name, task, ratio, gamma, hyper)
            if cell:
                k, n = successes(source, name, task, ratio, gamma, hyper)
                start_rows.append([name, label, f"{k}/{n}", " / ".join(f"{x:.2f}" for x in cell)])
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
        *(["## The start's sensitivity on the hexapod", "",
            "At each learner's default ratio and the declared discount: the optimistic start (the largest "
            "discounted run of rewards seen, about 700-800 here after 20,000 steps) against the first rule "
            f"({FIRST_RULE}) and fixed starts at 0.5 and 1 times the gait's discounted reward "
            "(62 / (1 - 0.9) = 620). Greedy / gait per seed.", "",
            markdown_table(["learner", "q_init", "runs >= 0.8", "scores"], start_rows), ""] if start_rows else []),
        *([f"Every hexapod cell under the first rule ({FIRST_RULE}):", "",
           markdown_table(["learner", "task", "gamma", *[f"ratio {r:g}" for r in ratios]], success_rows(first_rule, ratios)),
           ""] if first_rule else []),
        f"Command: `python -m benchmarks.default_exploration --scale {scale}`; raw results: `results.jsonl`.",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_cell, keys(SCALES[scale]), out / "results.jsonl", "default-exploration runs")
    first = out / FIRST_RULE_RESULTS
    first_rule = ResultsFile(first).read() if first.exists() else []
    write_report(records, scale, out, first_rule)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("default_exploration", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])

"""What the defaults reach: every learner with nothing passed but the env id and a seed.

For each discrete env this package ships, each learner is built as ``Algo(env_id, seed=seed)``
(its class defaults: the scale-free exploration, the env's declared discount), trained for the
env's recommended run (``sb3_traces.recommended``), and its greedy policy scored in the env's own
terms:

- ``NoisyCartPoleBoxes-v0``: steps the greedy policy balances from the zero start (at most the
  10,000-step criterion); a run "reaches" at 1,000 steps or more;
- ``Hexapod-v0`` and the MuJoCo robot ``HexapodPhysics-v0``: greedy forward mickeys per 100 steps
  over 2,000 steps, as a fraction of the hand-crafted gait's in the same evaluation; "reaches" at
  0.8 or more;
- ``NonMarkov-v0``: the exact expected payoff of the greedy policy (1.0 optimal, 0.0 the best a
  TD learner settles on); "reaches" at 1.0;
- ``PuddleWorldGrid-v0``, ``MountainCarTabular-v0``: the mean greedy return over 10 episodes;
- ``RandomWalk21-v0`` (prediction): the RMS error of the values against the exact ones.

Writes ``results.jsonl``, ``report.md`` (its table is the README's)::

    python -m benchmarks.defaults --scale quick     # the cart-pole and the hexapod, 1 seed
    python -m benchmarks.defaults --scale paper     # every env and learner, seeds 0-2
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from benchmarks.common.experiment_cli import SweepOptions, experiment_main
from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import proportion_ci
from benchmarks.nonmarkov.reference import deterministic, memoryless_payoff
from sb3_traces.sweep import make_grid

Q_TABLE_LEARNERS = ("ctrace", "ptrace", "qtrace", "qlearning", "sarsa_lambda", "q_lambda")
#: env id -> the learners run on it (BOXES only on its failure-signal task; AHC needs two actions)
LEARNERS: dict[str, tuple[str, ...]] = {
    "NoisyCartPoleBoxes-v0": (*Q_TABLE_LEARNERS, "ahc", "boxes", "boxes_sl"),
    "Hexapod-v0": (*Q_TABLE_LEARNERS, "ahc"),
    "HexapodPhysics-v0": (*Q_TABLE_LEARNERS, "ahc"),
    "NonMarkov-v0": (*Q_TABLE_LEARNERS, "ahc"),
    "PuddleWorldGrid-v0": (*Q_TABLE_LEARNERS, "ahc"),
    "MountainCarTabular-v0": (*Q_TABLE_LEARNERS, "ahc"),
    "RandomWalk21-v0": ("ctrace", "ptrace", "qtrace", "qlearning", "sarsa_lambda", "q_lambda"),
}
#: the score at which a run counts as having learnt the task (None: no such bar)
REACHES = {"NoisyCartPoleBoxes-v0": 1_000, "Hexapod-v0": 0.8, "HexapodPhysics-v0": 0.8, "NonMarkov-v0": 1.0}
HEXAPODS = ("Hexapod-v0", "HexapodPhysics-v0")
HEXAPOD_EVAL_STEPS = 2_000
SCALES = {
    "quick": {"envs": ("NoisyCartPoleBoxes-v0", "Hexapod-v0"), "learners": ("ctrace", "qlearning"), "seeds": range(1)},
    # the table holds seeds 0-2; on the three tasks with a bar, seeds 3-9 too, for each learner's rate
    "paper": {"envs": tuple(LEARNERS), "learners": None, "seeds": range(3),
              "rates": {"envs": ("NoisyCartPoleBoxes-v0", "Hexapod-v0", "NonMarkov-v0"), "seeds": range(10)}},
}


def greedy(model: Any):
    return lambda observation: int(np.asarray(model.predict(observation, deterministic=True)[0]).item())


def hexapod_mickeys(policy, seed: int, env_id: str = "Hexapod-v0") -> float:
    """Forward mickeys per 100 steps of ``policy`` on the hexapod ``env_id`` over :data:`HEXAPOD_EVAL_STEPS` steps."""
    env = gym.make(env_id)
    observation, _ = env.reset(seed=seed)
    forward = 0
    for _ in range(HEXAPOD_EVAL_STEPS):
        observation, _, terminated, truncated, info = env.step(policy(observation))
        forward += info["forward_mickeys"]
        if terminated or truncated:
            observation, _ = env.reset()
    return 100.0 * forward / HEXAPOD_EVAL_STEPS


def episode_returns(env_id: str, policy, seed: int, episodes: int) -> tuple[list[float], list[int]]:
    """Returns and lengths of ``episodes`` greedy episodes (the env's time limit bounds each)."""
    env = gym.make(env_id)
    returns, lengths = [], []
    for episode in range(episodes):
        observation, _ = env.reset(seed=seed + episode)
        total, length, done = 0.0, 0, False
        while not done:
            observation, reward, terminated, truncated, _ = env.step(policy(observation))
            total, length, done = total + float(reward), length + 1, terminated or truncated
        returns.append(total)
        lengths.append(length)
    return returns, lengths


def score(env_id: str, model: Any, seed: int) -> float:
    """The greedy policy's score in ``env_id``'s terms (module docstring)."""
    policy = greedy(model)
    if env_id == "NoisyCartPoleBoxes-v0":
        return float(episode_returns(env_id, policy, 10_000 + seed, 1)[1][0])
    if env_id in HEXAPODS:
        from sb3_traces.envs import alternating_tripod_gait

        evaluation_seed = 10_000 + seed
        return (hexapod_mickeys(policy, evaluation_seed, env_id)
                / hexapod_mickeys(alternating_tripod_gait, evaluation_seed, env_id))
    if env_id == "NonMarkov-v0":
        actions = tuple(policy(state) for state in range(4))
        return float(memoryless_payoff(deterministic(actions)))
    if env_id == "RandomWalk21-v0":
        from sb3_traces.envs.study.random_walk import rms_error

        return rms_error(model.q_table, gamma=model.gamma)
    return float(np.mean(episode_returns(env_id, policy, 10_000 + seed, 10)[0]))


def run_defaults(key: dict[str, Any]) -> dict[str, Any]:
    """One run: ``Algo(env_id, seed=seed).learn(recommended steps)``, then the greedy score."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)
    from sb3_traces.recommended import recommendation
    from sb3_traces.registry import ALGOS

    env_id, seed = key["domain"], key["seed"]
    steps = key["settings"]["steps"]
    model = ALGOS[key["algorithm"]](env_id, seed=seed)
    model.learn(steps)
    temperature = getattr(model.policy, "temperature", None)
    q_table_learner = isinstance(model.policy.learning_table, np.ndarray)  # AHC's and BOXES' tables have no start
    start = float(model.initial_value) if q_table_learner and model.q_init == "optimistic" else None
    return {"score": score(env_id, model, seed), "gamma": float(model.gamma),
            "final_temperature": None if temperature is None else float(temperature), "optimistic_start": start}


def keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    from sb3_traces.recommended import recommendation

    grid = []
    blocks = [(config["envs"], config["seeds"])]
    if "rates" in config:
        blocks.append((config["rates"]["envs"], [s for s in config["rates"]["seeds"] if s not in config["seeds"]]))
    for envs, seeds in blocks:
        for env_id in envs:
            names = [n for n in LEARNERS[env_id] if config["learners"] is None or n in config["learners"]]
            grid += make_grid(names, [env_id], seeds, [{"steps": recommendation(env_id).n_timesteps}])
    return grid


def cell_text(env_id: str, scores: list[float]) -> str:
    fmt = {"NoisyCartPoleBoxes-v0": "{:.0f}", "Hexapod-v0": "{:.3f}", "HexapodPhysics-v0": "{:.3f}", "NonMarkov-v0": "{:.2f}",
           "RandomWalk21-v0": "{:.3f}"}.get(env_id, "{:.0f}")
    text = " / ".join(fmt.format(s) for s in scores)
    bar = REACHES.get(env_id)
    if bar is not None:
        text += f" ({sum(s >= bar for s in scores)}/{len(scores)})"
    return text


UNITS = {
    "NoisyCartPoleBoxes-v0": "steps balanced greedily (of 10,000); (n/N): runs at >= 1,000",
    "Hexapod-v0": "greedy forward mickeys / the hand-crafted gait's; (n/N): runs at >= 0.8",
    "HexapodPhysics-v0": "as Hexapod-v0, on the MuJoCo robot",
    "NonMarkov-v0": "greedy policy's payoff per trial (optimal 1.0, TD's fixed point 0.0); (n/N): runs at 1.0",
    "PuddleWorldGrid-v0": "greedy return (10 episodes)",
    "MountainCarTabular-v0": "greedy return (10 episodes)",
    "RandomWalk21-v0": "RMS error of the values (lower is better)",
}


def scores_of(records: list[dict[str, Any]], env_id: str, name: str) -> list[float]:
    """The scores of ``name``'s runs on ``env_id``, in the order run."""
    return [r["result"]["score"] for r in records if r["key"]["domain"] == env_id and r["key"]["algorithm"] == name]


def rate_rows(records: list[dict[str, Any]], names: list[str]) -> list[list[str]]:
    """Per env with a bar: each learner's runs at the bar / runs, with Wilson's 95 % interval."""
    rows = []
    for env_id in dict.fromkeys(r["key"]["domain"] for r in records):
        cells = []
        for name in names:
            scores = scores_of(records, env_id, name)
            if not scores:
                cells.append("-")
                continue
            k = sum(s >= REACHES[env_id] for s in scores)
            low, high = proportion_ci(k, len(scores))
            cells.append(f"{k}/{len(scores)} [{low:.0%}-{high:.0%}]")
        rows.append([f"`{env_id}`", *cells])
    return rows


def write_report(records: list[dict[str, Any]], scale: str, out: Path) -> str:
    from sb3_traces.recommended import recommendation

    config = SCALES[scale]
    rated = [r for r in records if r["key"]["domain"] in config.get("rates", {}).get("envs", ())]
    records = [r for r in records if r["key"]["seed"] in config["seeds"]]
    envs = list(dict.fromkeys(r["key"]["domain"] for r in records))
    names = list(dict.fromkeys(r["key"]["algorithm"] for r in records))
    rated_names = [n for n in names if any(r["key"]["algorithm"] == n for r in rated)]
    seeds = sorted({r["key"]["seed"] for r in records})
    rows = []
    for env_id in envs:
        cells = []
        for name in names:
            scores = scores_of(records, env_id, name)
            cells.append(cell_text(env_id, scores) if scores else "-")
        rows.append([f"`{env_id}`", f"{recommendation(env_id).n_timesteps:,}", UNITS[env_id], *cells])
    lines = [
        f"# What the defaults reach ({scale} scale)",
        "",
        f"`Algo(env_id, seed=seed).learn(n)` with nothing else passed; seeds {seeds[0]}-{seeds[-1]}, one value per "
        "seed; n is the env's recommended run (`sb3_traces.recommended`). '-': the learner does not suit the env "
        "(BOXES learns from failures only; AHC needs two actions).",
        "",
        markdown_table(["env", "steps", "score", *names], rows),
        "",
        *([f"## Rates over seeds {min(config['rates']['seeds'])}-{max(config['rates']['seeds'])}", "",
           "Runs that reach the bar (the cart-pole balanced >= 1,000 steps greedily, the hexapod at >= 0.8 of the "
           "gait, the non-Markov problem's greedy policy optimal) / runs, with Wilson's 95 % interval: three seeds "
           "say little, ten a little more.", "",
           markdown_table(["env", *rated_names], rate_rows(rated, rated_names)), ""]
          if rated else []),
        f"Command: `python -m benchmarks.defaults --scale {scale}`; raw results: `results.jsonl`.",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_defaults, keys(SCALES[scale]), out / "results.jsonl", "default-settings runs")
    write_report(records, scale, out)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("defaults", run, argv)


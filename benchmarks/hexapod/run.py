"""Experiment 3, the simulated hexapod: one run per key (learner, reference, SB3 baseline), the
stages of the sweep, then the report (the protocol: :mod:`benchmarks.hexapod.protocol`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from benchmarks.common.deep_baselines import DEEP_ALGOS, make_deep_model
from benchmarks.common.experiment_cli import SweepOptions
from benchmarks.hexapod.analysis import LEARNERS
from benchmarks.hexapod.best_box import find_best_box_policy
from benchmarks.hexapod.gait_values import gait_values
from benchmarks.hexapod.markov import markov_keys, run_markov
from benchmarks.hexapod.protocol import (
    DEEP_ENV_ID,
    EVAL_STEPS,
    SCALES,
    choose_rules,
    deep_keys,
    grid_keys,
    reference_keys,
    reference_settings,
    variant_keys,
    variant_reference_keys,
)
from benchmarks.hexapod.report import write_report
from benchmarks.hexapod.rollouts import (
    ENV_ID,
    GAIT_TABLE,
    ForwardMickeys,
    boltzmann_policy,
    make_env,
    per_window,
    policy_from_string,
    policy_string,
    random_policy,
    roll_out,
    table_policy,
)
from sb3_traces.compiled.learn_loop import ACTIONS, NON_POLICY, UPDATES
from sb3_traces.registry import ALGOS
from sb3_traces.sweep import make_grid


# --------------------------------------------------------------------------- one run
class GreedyCheckpoints(BaseCallback):
    """At each checkpoint step, runs the greedy policy of the table for ``EVAL_STEPS`` steps (a
    separate env, no learning) and keeps its forward mickeys per 100 steps."""

    def __init__(self, checkpoints: list[int], seed: int, env_kwargs: dict[str, Any]) -> None:
        super().__init__()
        self.checkpoints, self.seed, self.env_kwargs = list(checkpoints), seed, env_kwargs
        self.values: list[float] = []

    def _on_step(self) -> bool:
        if len(self.values) < len(self.checkpoints) and self.num_timesteps == self.checkpoints[len(self.values)]:
            greedy = np.argmax(self.model.q_table, axis=1)  # the first largest, as predict(deterministic=True)
            seed = 1_000_000 + 1_000 * self.seed + len(self.values)
            trajectory = roll_out(table_policy(greedy), EVAL_STEPS, seed, env_kwargs=self.env_kwargs)
            self.values.append(float(per_window(trajectory.forward, EVAL_STEPS).mean()))
        return True


def run_learner(name: str, seed: int, settings: dict[str, Any]) -> dict[str, Any]:
    """Train C-Trace or QL; on-line curve, greedy checkpoints, share of non-policy actions in the
    last log window (the learner's log dump, every 1,000 steps at most, resets its counters)."""
    steps = settings["steps"]
    env = ForwardMickeys(make_env(settings["protocol"], **settings["env"]))
    model = ALGOS[name](env, seed=seed, exploration="boltzmann", **settings["hyper"])
    checkpoints = GreedyCheckpoints(settings["checkpoints"], seed, settings["env"])
    model.learn(total_timesteps=steps, callback=checkpoints)
    curve = per_window(env.counts, steps)
    stats = model._stats  # counters since the last log dump: the run's last window, not its whole
    return {
        "curve": curve.tolist(),
        "online_mean": float(curve.mean()),
        "greedy": checkpoints.values,
        "non_policy_share": float(stats[NON_POLICY] / max(stats[ACTIONS], 1)),
        "updates": int(stats[UPDATES]),
        "boxes_visited": len(env.boxes),
        "greedy_policy": policy_string(np.argmax(model.q_table, axis=1)),
    }


def run_reference(name: str, seed: int, settings: dict[str, Any]) -> dict[str, Any]:
    """Roll out a reference policy (no learning): on-line forward mickeys per 100 steps."""
    if name == "gait":
        policy = table_policy(GAIT_TABLE)
    elif name == "random":
        policy = random_policy
    elif name == "best_box":
        policy = table_policy(policy_from_string(settings["policy"]))
    elif name == "gait_boltzmann":
        q = gait_values(settings["gamma"], settings["model_steps"], settings["model_seed"],
                        tuple(sorted(settings["env"].get("params", {}).items())))
        policy = boltzmann_policy(q, settings["temperature"])
    else:
        raise ValueError(f"no hexapod reference named {name!r}; choose from {REFERENCES}")
    steps = settings["steps"]
    trajectory = roll_out(policy, steps, seed, settings["protocol"], settings["env"])
    curve = per_window(trajectory.forward, steps)
    return {"curve": curve.tolist(), "online_mean": float(curve.mean())}


def run_deep(name: str, seed: int, settings: dict[str, Any], env_id: str = DEEP_ENV_ID) -> dict[str, Any]:
    """SB3 baseline on the continuous observation ``env_id`` (truncated protocol, as committed)."""
    steps = settings["steps"]
    env = ForwardMickeys(gym.make(env_id))
    model = make_deep_model(name, env, seed, steps)
    model.learn(total_timesteps=steps)
    curve = per_window(env.counts, steps)
    evaluation = ForwardMickeys(gym.make(env_id))
    observation, _ = evaluation.reset(seed=10_000 + seed)
    for _ in range(EVAL_STEPS):
        action = int(np.asarray(model.predict(observation, deterministic=True)[0]).item())
        observation, _, terminated, truncated, _ = evaluation.step(action)
        if terminated or truncated:
            observation, _ = evaluation.reset()
    return {"curve": curve.tolist(), "online_mean": float(curve.mean()),
            "greedy_eval": float(per_window(evaluation.counts, EVAL_STEPS).mean())}


def run_hexapod(key: dict[str, Any]) -> dict[str, Any]:
    """One run of the experiment (a learner, a reference or an SB3 baseline)."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    name, seed, settings = key["algorithm"], key["seed"], key["settings"]
    if name in LEARNERS:
        return run_learner(name, seed, settings)
    if name in DEEP_ALGOS:
        return run_deep(name, seed, settings)
    return run_reference(name, seed, settings)


# --------------------------------------------------------------------------- the experiment
def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """References, tuning, the reported grid, variants, the best box policy, the non-Markov
    measurement; then the report. Every stage resumes from its file."""
    out.mkdir(parents=True, exist_ok=True)
    config = SCALES[scale]
    references = options.run(run_hexapod, reference_keys(config), out / "references.jsonl", "hexapod references")
    tuning = options.run(run_hexapod, grid_keys(config, config["tuning_seeds"], (config["steps"],)),
                         out / "tuning.jsonl", "hexapod tuning")
    rules = choose_rules(tuning)
    grid = options.run(run_hexapod, grid_keys(config, config["seeds"], config["checkpoints"]), out / "grid.jsonl",
                       "hexapod grid")
    variants = options.run(run_hexapod, variant_keys(config, rules), out / "variants.jsonl", "hexapod variants")
    references += options.run(run_hexapod, variant_reference_keys(config, rules), out / "references.jsonl",
                              "hexapod references on the simulator variants")
    best = find_best_box_policy(out / "best_box.json", [GAIT_TABLE, *best_greedy_tables(grid)], config["hill_climb"])
    references += options.run(run_hexapod, make_grid(["best_box"], [ENV_ID], config["seeds"],
                                                     [reference_settings(config["steps"], policy=best["policy"])]),
                              out / "references.jsonl", "hexapod best box policy")
    markov = options.run(run_markov, markov_keys(config, rules), out / "markov.jsonl", "hexapod non-Markov measure")
    deep = options.run(run_hexapod, deep_keys(config), out / "deep_baselines.jsonl", "hexapod SB3 baselines")
    records = references + tuning + grid + variants + markov + deep
    write_report(records, rules, best, scale, out)
    return records


def best_greedy_tables(grid: list[dict[str, Any]], count: int = 2) -> list[np.ndarray]:
    """The greedy tables of the runs whose last greedy checkpoint walked fastest (starts for the
    best-box search)."""
    ranked = sorted(grid, key=lambda r: -r["result"]["greedy"][-1])[:count]
    return [policy_from_string(r["result"]["greedy_policy"]) for r in ranked]

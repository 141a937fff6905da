"""Experiment 2's runs: one learner on the non-Markov problem per key, then the report
(the protocol: :mod:`benchmarks.nonmarkov.protocol`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.monitor import Monitor

from benchmarks.common.deep_baselines import DEEP_ALGOS, make_deep_model
from benchmarks.common.experiment_cli import SweepOptions
from benchmarks.nonmarkov.protocol import BLOCK, ENV_ID, TRIAL_STEPS, make_keys
from benchmarks.nonmarkov.reference import memoryless_payoff, deterministic
from benchmarks.nonmarkov.report import write_report
from sb3_traces.registry import ALGOS


def greedy_policy(model: Any) -> tuple[int, ...]:
    """The model's deterministic action in A, B, C, D."""
    return tuple(int(model.predict(np.array([s]), deterministic=True)[0][0]) for s in range(4))


def payoff_measures(payoffs: np.ndarray, model: Any) -> tuple[float, list[float], str, float]:
    """``(mean payoff per trial, its curve in blocks of BLOCK trials, the greedy policy as a string,
    that policy's exact payoff)``: the measures of a run on the non-Markov problem."""
    policy = greedy_policy(model)
    curve = [round(float(b), 4) for b in payoffs.reshape(-1, BLOCK).mean(axis=1)]
    return float(payoffs.mean()), curve, "".join(map(str, policy)), memoryless_payoff(deterministic(policy))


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
    mean, curve, policy, greedy = payoff_measures(payoffs, model)
    return {"mean_payoff": mean, "curve": curve, "greedy_policy": policy, "greedy_payoff": greedy}


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """Run (or resume) the sweep of ``scale`` into ``out`` and write the report."""
    out.mkdir(parents=True, exist_ok=True)
    keys, missing = make_keys(scale)
    records = options.run(run_nonmarkov, keys, out / "results.jsonl", "non-Markov runs")
    write_report(records, missing, scale, out)
    return records

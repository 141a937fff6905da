"""SB3's DQN and PPO on the noisy pole-and-cart, under the tabular runs' protocol
(docs/experiments.md, "Noisy pole-and-cart").

They learn ``NoisyCartPole-v0`` (the four continuous variables, +1 per step, the usual reward for
deep RL) with the same caps as the tabular learners: learning stops on the step the first trial
balances ``criterion`` steps (the learning time), or when ``max_trials`` trials or ``max_steps``
steps are spent (censored). The policy is then frozen, and its deterministic action is tested on
``restarts`` restarts from random small states, as ``cartpole_robustness`` tests the tables.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from benchmarks.common.deep_baselines import make_deep_model

DEEP_DOMAIN = "NoisyCartPole-v0"


class StopAtCriterionOrCap(BaseCallback):
    """Ends ``learn()`` on the step a trial reaches ``criterion`` steps, or once ``max_trials``
    trials have ended or ``max_steps`` steps are spent (an on-policy rollout would overshoot
    ``total_timesteps``); records the number of the trial that reached the criterion (1-based)."""

    def __init__(self, criterion: int, max_trials: int, max_steps: int):
        super().__init__()
        self.criterion = criterion
        self.max_trials = max_trials
        self.max_steps = max_steps
        self.episode_steps = 0
        self.trials_ended = 0
        self.trials_to_criterion: int | None = None

    def _on_step(self) -> bool:
        self.episode_steps += 1
        if self.episode_steps >= self.criterion:
            self.trials_to_criterion = self.trials_ended + 1
            return False
        if self.locals["dones"][0]:
            self.trials_ended += 1
            self.episode_steps = 0
        return self.trials_ended < self.max_trials and self.num_timesteps < self.max_steps


def deep_robustness(model: Any, env_kwargs: dict[str, Any], seeds: list[int], criterion: int) -> int:
    """How many restarts (one per seed, from ``start_state="random"``) the frozen deterministic
    policy balances for ``criterion`` steps. The restarts step side by side so that the network
    runs once per step on all of them; each restart's env and noise are its own."""
    envs = [gym.make(DEEP_DOMAIN, **env_kwargs, start_state="random", max_episode_steps=criterion) for _ in seeds]
    observations = np.stack([env.reset(seed=seed)[0] for env, seed in zip(envs, seeds)])
    running = np.ones(len(envs), dtype=bool)
    failed = np.zeros(len(envs), dtype=bool)
    while running.any():
        indices = np.flatnonzero(running)
        actions, _ = model.predict(observations[indices], deterministic=True)
        for index, action in zip(indices, actions):
            observations[index], _, terminated, truncated, _ = envs[index].step(int(action))
            failed[index] = terminated
            running[index] = not (terminated or truncated)
    return int((~failed).sum())


def run_deep_cartpole(key: dict[str, Any], criterion: int, restarts: int) -> dict[str, Any]:
    """One SB3 learning run to the criterion or a cap, then the frozen robustness test."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    s = key["settings"]
    env_kwargs = {"noise_model": s["noise_model"], "noise_level": s["noise_level"], "reward_mode": "survival"}
    env = gym.make(DEEP_DOMAIN, **env_kwargs, max_episode_steps=criterion)
    model = make_deep_model(key["algorithm"], env, key["seed"], s["max_steps"])
    stop = StopAtCriterionOrCap(criterion, s["max_trials"], s["max_steps"])
    model.learn(total_timesteps=s["max_steps"], callback=stop)
    censored = stop.trials_to_criterion is None
    robustness = 0
    if not censored:
        seeds = [1_000_000 + key["seed"] * restarts + restart for restart in range(restarts)]
        robustness = deep_robustness(model, env_kwargs, seeds, criterion)
    trials = stop.trials_ended + (0 if censored else 1)
    stopped_by = "criterion" if not censored else "max_trials" if stop.trials_ended >= s["max_trials"] else "max_total_steps"
    return {"trials_to_criterion": stop.trials_to_criterion, "censored": censored, "stopped_by": stopped_by,
            "trials": trials, "steps": int(model.num_timesteps), "robustness": robustness}

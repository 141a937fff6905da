"""The SB3 cart-pole baselines follow the tabular protocol: learning stops at the criterion trial or
a cap (exact step and trial counts), and the side-by-side robustness test counts exactly what a
one-restart-at-a-time loop counts."""

from __future__ import annotations

import gymnasium as gym
import pytest

import sb3_traces  # noqa: F401
from benchmarks.cartpole.deep import DEEP_DOMAIN, deep_robustness, run_deep_cartpole
from benchmarks.common.deep_baselines import make_deep_model

NOISY = {"noise_model": "proportional", "noise_level": 0.04, "reward_mode": "survival"}


def _key(algorithm, max_trials, max_steps, seed=0):
    settings = {"noise_model": "proportional", "noise_level": 0.04, "max_trials": max_trials, "max_steps": max_steps}
    return {"algorithm": algorithm, "domain": DEEP_DOMAIN, "seed": seed, "settings": settings}


def _one_at_a_time(model, seeds, criterion):
    """Reference: each restart alone, one predict per observation."""
    balanced = 0
    for seed in seeds:
        env = gym.make(DEEP_DOMAIN, **NOISY, start_state="random")
        observation, _ = env.reset(seed=seed)
        terminated = False
        for _ in range(criterion):
            observation, _, terminated, truncated, _ = env.step(int(model.predict(observation, deterministic=True)[0]))
            if terminated or truncated:
                break
        balanced += int(not terminated)
    return balanced


def test_side_by_side_robustness_counts_what_one_at_a_time_counts():
    model = make_deep_model("ppo", gym.make(DEEP_DOMAIN, **NOISY), seed=1, budget=4_000)
    model.learn(4_000)  # half-trained: some restarts fail, some balance
    seeds, criterion = list(range(500, 520)), 300
    expected = _one_at_a_time(model, seeds, criterion)
    assert 0 < expected < len(seeds)
    assert deep_robustness(model, NOISY, seeds, criterion) == expected


@pytest.mark.parametrize("algorithm", ["dqn", "ppo", "a2c"])
def test_learning_stops_on_the_step_the_first_trial_reaches_the_criterion(algorithm):
    result = run_deep_cartpole(_key(algorithm, max_trials=100, max_steps=10_000), criterion=5, restarts=3)
    # every cart-pole trial from rest lasts longer than 5 steps, so the first one is the criterion trial
    assert result == {"trials_to_criterion": 1, "censored": False, "stopped_by": "criterion", "trials": 1, "steps": 5,
                      "robustness": 3}


@pytest.mark.parametrize("algorithm", ["dqn", "ppo"])
def test_trial_cap_censors_the_run(algorithm):
    result = run_deep_cartpole(_key(algorithm, max_trials=4, max_steps=100_000), criterion=10_000, restarts=3)
    assert result["censored"] and result["trials_to_criterion"] is None and result["robustness"] == 0
    assert result["trials"] == 4 and 4 * 8 <= result["steps"] < 4 * 200 and result["stopped_by"] == "max_trials"


def test_step_cap_is_exact_even_mid_rollout():
    # PPO's rollout is 64 steps at this budget; the cap still stops it on step 50
    result = run_deep_cartpole(_key("ppo", max_trials=1_000, max_steps=50), criterion=10_000, restarts=3)
    assert result["censored"] and result["steps"] == 50 and result["stopped_by"] == "max_total_steps"

"""SB3's deep-RL algorithms as comparison points, on the same environment and step budget.

One rule for every experiment: SB3's default hyper-parameters, except what a default cannot do at
a small budget. DQN's target network would never update (default every 10,000 steps) and its
epsilon would be decayed over 10 % of the budget anyway, so ``target_update_interval`` is set to
``max(100, budget // 100)`` and ``learning_starts`` to ``min(1000, budget // 20)``. PPO's rollout
(2,048 steps) is cut to ``min(2048, budget // 10)`` (rounded to a multiple of 64) so that it
updates at least ten times. Torch uses one thread: a sweep runs one process per core.
"""

from __future__ import annotations

from typing import Any

import torch

from sb3_traces.registry import SB3_ALGOS

DEEP_ALGOS = ("dqn", "ppo", "a2c")


def deep_hyperparameters(name: str, budget: int) -> dict[str, Any]:
    """The keyword arguments of SB3 algorithm ``name`` for a run of ``budget`` environment steps."""
    if name == "dqn":
        return {"target_update_interval": max(100, budget // 100), "learning_starts": min(1000, budget // 20)}
    if name == "ppo":
        n_steps = max(64, min(2048, budget // 10) // 64 * 64)
        return {"n_steps": n_steps, "batch_size": 64}
    if name == "a2c":
        return {}
    raise ValueError(f"no deep baseline named {name!r}; choose from {DEEP_ALGOS}")


def make_deep_model(name: str, env: Any, seed: int, budget: int, **overrides: Any):
    """An SB3 ``MlpPolicy`` model of algorithm ``name`` on ``env`` (CPU, one torch thread)."""
    torch.set_num_threads(1)
    kwargs = {**deep_hyperparameters(name, budget), **overrides}
    return SB3_ALGOS[name]("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **kwargs)

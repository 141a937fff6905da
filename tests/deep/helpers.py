"""Shared pieces of the deep trace learners' tests: tabular (one-hot, linear) models and hand-filled buffers."""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.logger import configure

from sb3_traces import CTraceDQN


class SpacesEnv(gym.Env):
    """An env with ``Discrete(n_states)`` observations and ``Discrete(n_actions)`` actions, for models
    whose buffer a test fills by hand (stepping it is an error)."""

    def __init__(self, n_states: int, n_actions: int = 2):
        self.observation_space = spaces.Discrete(n_states)
        self.action_space = spaces.Discrete(n_actions)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        raise RuntimeError("SpacesEnv only gives a model its spaces")


def linear_tabular_model(env: gym.Env, q0: np.ndarray | None = None, algorithm: type = CTraceDQN, **kwargs) -> CTraceDQN:
    """A model whose network is ``Q(s, .) = W one_hot(s)``: no hidden layer, the bias zeroed and
    frozen, plain SGD, no gradient clipping: the tabular rule ``Q <- Q + lr (y - Q)`` per sample (in
    Huber's quadratic zone). ``q0``: the initial table (n_states, n_actions), else zeros."""
    kwargs.setdefault("learning_rate", 0.5)
    model = algorithm(
        "MlpPolicy", env, policy_kwargs={"net_arch": [], "optimizer_class": th.optim.SGD}, max_grad_norm=math.inf,
        device="cpu", **kwargs,
    )
    n_states, n_actions = env.observation_space.n, env.action_space.n
    table = np.zeros((n_states, n_actions)) if q0 is None else q0
    for network in (model.q_net, model.q_net_target):
        layer = network.q_net[0]
        layer.weight.data = th.as_tensor(table.T.copy(), dtype=th.float32)
        layer.bias.data.zero_()
        layer.bias.requires_grad_(False)
    model.set_logger(configure(None, []))  # train() without learn() records to a silent logger
    return model


def q_table_of(model: CTraceDQN) -> np.ndarray:
    """The online network's weights as a table (n_states, n_actions)."""
    return model.q_net.q_net[0].weight.detach().numpy().T.astype(float)


@dataclass
class Step:
    """One stored step: observation, action, reward, whether the action was a policy action, next
    observation; ``end`` is None (the episode goes on), ``"terminated"`` or ``"truncated"``."""

    obs: int
    action: int
    reward: float
    policy: bool
    next_obs: int
    end: str | None = None


def fill(buffer, steps: list[Step]) -> None:
    """Add ``steps`` to a one-env buffer, each with its policy flag."""
    for step in steps:
        buffer.add(
            np.array([step.obs]), np.array([step.next_obs]), np.array([step.action]), np.array([step.reward]),
            np.array([step.end is not None]), [{"TimeLimit.truncated": step.end == "truncated"}],
        )
        buffer.mark_newest_policy_actions(np.array([step.policy]))

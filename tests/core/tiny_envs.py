"""Tiny environments whose right answers are known exactly (in the spirit of SB3's IdentityEnv)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class TwoStepMDP(gym.Env):
    """A deterministic episodic MDP where the greedy policy's values differ from a random policy's.

    State 0: action 0 -> state 1 (r = 0); action 1 -> end (r = 0.5).
    State 1: action 0 -> end (r = 1.0); action 1 -> end (r = -2.0).
    With gamma: Q*(1,0) = 1, Q*(1,1) = -2, Q*(0,0) = gamma, Q*(0,1) = 0.5; under the uniform random
    policy Q(0,0) = gamma * (1 - 2) / 2 = -gamma / 2 instead.
    """

    observation_space = spaces.Discrete(2)
    action_space = spaces.Discrete(2)
    transitions = {(0, 0): (1, 0.0, False), (0, 1): (0, 0.5, True), (1, 0): (0, 1.0, True), (1, 1): (0, -2.0, True)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state = 0
        return self.state, {}

    def step(self, action):
        self.state, reward, terminated = self.transitions[(self.state, int(action))]
        return self.state, reward, terminated, False, {}

    @classmethod
    def value_iteration(cls, gamma: float, sweeps: int = 100) -> np.ndarray:
        """Q* by value iteration over the transition table."""
        q = np.zeros((2, 2))
        for _ in range(sweeps):
            for (s, a), (s_next, r, terminal) in cls.transitions.items():
                q[s, a] = r + (0.0 if terminal else gamma * q[s_next].max())
        return q


class RewardEnv(gym.Env):
    """Discrete(2) observations and actions; returns whatever reward it is given (NaN, inf, ...)."""

    observation_space = spaces.Discrete(2)
    action_space = spaces.Discrete(2)

    def __init__(self, reward: float = 0.0, bad_after: int = 0):
        self.reward, self.bad_after, self.t = reward, bad_after, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        self.t += 1
        return 0, (self.reward if self.t > self.bad_after else 0.0), False, False, {}


class MultiDiscreteCorridor(gym.Env):
    """A 3x3 grid observed as MultiDiscrete([3, 3]); reach (2, 2) by moving right (0) or down (1)."""

    observation_space = spaces.MultiDiscrete([3, 3])
    action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = np.array([0, 0])
        return self.pos.copy(), {}

    def step(self, action):
        self.pos[int(action)] = min(self.pos[int(action)] + 1, 2)
        done = bool((self.pos == 2).all())
        return self.pos.copy(), (1.0 if done else 0.0), done, False, {}


class LoopMDP(gym.Env):
    """Five states, three actions, deterministic: ``s' = (2 s + a + 1) mod 5``, a reward of either
    sign (or none) per pair, termination on entering state 4 (from (1, 1) or (3, 2)). Under a time limit it has
    episodes that terminate and episodes that are truncated; states recur within an episode.
    Rewards are exact in float32 (SB3's VecEnvs hold rewards as float32)."""

    observation_space = spaces.Discrete(5)
    action_space = spaces.Discrete(3)
    rewards = np.array([[0.0, 1.0, -1.0], [0.5, 2.0, -1.0], [-0.25, 0.0, 0.0], [1.0, -2.0, 0.5], [0.0, 0.25, 1.5]])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state = 0
        return self.state, {}

    def step(self, action):
        s, a = self.state, int(action)
        self.state = (2 * s + a + 1) % 5
        return self.state, float(self.rewards[s, a]), self.state == 4, False, {}


def loop_mdp(max_episode_steps: int = 12) -> gym.Env:
    return gym.wrappers.TimeLimit(LoopMDP(), max_episode_steps=max_episode_steps)


class RecordSteps(gym.Wrapper):
    """Record ``[s, a, is_policy, r, outcome, s']`` of every step (``is_policy`` left None for the
    reference to decide; outcome 0 continuing, 1 terminated, 2 truncated; ``s'`` the final
    observation at an episode end), split into episodes. ``r`` as the learner sees it: SB3's VecEnvs
    hand rewards on as float32."""

    def __init__(self, env):
        super().__init__(env)
        self.episodes, self._obs = [], None

    def reset(self, **kwargs):
        self._obs, info = self.env.reset(**kwargs)
        self.episodes.append([])
        return self._obs, info

    def step(self, action):
        obs, r, terminated, truncated, info = self.env.step(action)
        outcome = 1 if terminated else 2 if truncated else 0
        self.episodes[-1].append([int(self._obs), int(action), None, float(np.float32(r)), outcome, int(obs)])
        self._obs = obs
        return obs, r, terminated, truncated, info

    @property
    def steps(self) -> list:
        """Every recorded step, in order."""
        return [step for episode in self.episodes for step in episode]

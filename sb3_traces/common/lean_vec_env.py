"""A lean single-environment VecEnv for this package's own environments (docs/design.md, "Performance").

SB3's ``DummyVecEnv`` deep-copies every step's info dicts and the observation buffer (the copies
guard against an env that reuses its info dict or observation arrays); for a tabular learner on
a cheap env those copies cost more than the env step and the update together. This package's
envs return a fresh info dict and fresh observations every step, so for them the copies protect
nothing. :class:`LeanVecEnv` is ``DummyVecEnv`` with one env and that copying left out: the same
API (``seed``, ``reset`` with seeds and options, ``env_method``, ``get_attr``, ``render``, ...),
the same ``terminal_observation`` / ``TimeLimit.truncated`` infos, auto-reset and dtypes, so the
same seed gives the same transitions.
"""

from __future__ import annotations

from typing import Callable

import gymnasium as gym
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

#: module prefix of the environments whose step returns fresh info dicts and observations
OWN_ENV_MODULE = "sb3_traces."


def is_own_env(env: gym.Env) -> bool:
    """True for an environment defined in this package (whatever wrappers surround it)."""
    return type(env.unwrapped).__module__.startswith(OWN_ENV_MODULE)


class LeanVecEnv(DummyVecEnv):
    """``DummyVecEnv`` for exactly one environment with a non-Dict observation space, without the
    per-step deep copies of the info dicts and the observation buffer.

    :param env_fns: a list with one function returning the environment (as ``DummyVecEnv``)
    """

    def __init__(self, env_fns: list[Callable[[], gym.Env]]) -> None:
        if len(env_fns) != 1:
            raise ValueError(f"LeanVecEnv holds exactly one environment, got {len(env_fns)}: use DummyVecEnv")
        super().__init__(env_fns)
        if self.keys != [None]:
            raise TypeError("LeanVecEnv needs a non-Dict observation space: use DummyVecEnv for Dict observations")
        self._buffer = self.buf_obs[None]

    def step_wait(self) -> VecEnvStepReturn:
        """DummyVecEnv's step for one env: step, mark truncation, auto-reset; no deep copies."""
        env = self.envs[0]
        obs, reward, terminated, truncated, info = env.step(self.actions[0])
        done = terminated or truncated
        info["TimeLimit.truncated"] = truncated and not terminated
        if done:
            info["terminal_observation"] = obs
            obs, self.reset_infos[0] = env.reset()
        self._buffer[0] = obs
        self.buf_rews[0] = reward
        self.buf_dones[0] = done
        self.buf_infos[0] = info
        return self._buffer.copy(), self.buf_rews.copy(), self.buf_dones.copy(), [info]

    def _obs_from_buf(self) -> VecEnvObs:
        return self._buffer.copy()

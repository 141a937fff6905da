"""Base of every tabular policy: tables acted on by the class's compiled ``act_function``.

The contract: ``act(table, s, mode, temperature, epsilon, u) -> (action, is_policy)`` with
``table`` the policy's ``learning_table``; the policy and the compiled runner call the same
function, so the same uniform draws give the same actions on both paths.
"""

from __future__ import annotations

from typing import Any, Callable, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy

from sb3_traces.common.action_selection import BOLTZMANN, GREEDY
from sb3_traces.common.observation import TabularObservation, check_action_space
from sb3_traces.compiled.binding import bind


def act_rows(learner_act):
    """The loop ``actions[i], policy_flags[i] = learner_act(table, states[i], ...)`` for every row
    ``i``, compiled per act function by ``bind`` (cached on disk).

    :param learner_act: the policy class's compiled ``act_function``
    """

    def act_each(table, states, mode, temperature, epsilon, uniforms, actions, policy_flags):
        for i in range(states.shape[0]):
            actions[i], policy_flags[i] = learner_act(table, states[i], mode, temperature, epsilon, uniforms[i])

    return act_each


class TablePolicy(BasePolicy):
    """A tabular policy acting through its class's compiled ``act_function`` on ``learning_table``.

    Subclasses set ``act_function``, build their torch parameters (SB3 saves them) and define
    ``learning_table`` (what the compiled rule and ``act_function`` read and write) and ``q_table``
    (a numpy array (n_states, n_actions) whose argmax is the greedy action).

    :param observation_space: Discrete or MultiDiscrete observation space
    :param action_space: Discrete action space
    :param seed: seed of the generator used by ``predict(..., deterministic=False)``
    """

    act_function: ClassVar[Callable]

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, seed: int | None = None) -> None:
        super().__init__(observation_space, action_space)
        self.encoder = TabularObservation(observation_space, type(self).__name__)
        self.n_actions = check_action_space(action_space, type(self).__name__)
        self.temperature = 1.0  # the learn() loop sets these; act functions that do not use them ignore them
        self.epsilon = 0.0
        self.rng = np.random.default_rng(seed)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        """What ``policy.save``/``load`` need to rebuild the policy (BaseModel's own keys, such as
        ``normalize_images``, are not parameters of a table)."""
        return {"observation_space": self.observation_space, "action_space": self.action_space}

    @property
    def learning_table(self) -> Any:
        raise NotImplementedError(f"{type(self).__name__} must define learning_table (what act_function reads)")

    @property
    def q_table(self) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__} must define q_table (values whose argmax is greedy)")

    @property
    def sampling_mode(self) -> int:
        """The ``mode`` passed to ``act_function`` when sampling (``deterministic=False``)."""
        return BOLTZMANN

    def act(
        self, states: np.ndarray, deterministic: bool, uniforms: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Actions for table rows ``states`` and whether each is a policy action (numpy in and out).

        ``uniforms`` (one draw in [0, 1) per state) drive the exploration; by default they come from
        the policy's own generator, so evaluating a model does not disturb its training draws.
        """
        mode = GREEDY if deterministic else self.sampling_mode
        actions = np.empty(states.shape[0], dtype=np.int64)
        flags = np.empty(states.shape[0], dtype=np.bool_)
        if uniforms is None:
            uniforms = self.rng.random(states.shape[0])
        act = bind(act_rows, learner_act=type(self).act_function)
        act(self.learning_table, states, mode, self.temperature, self.epsilon, uniforms, actions, flags)
        return actions, flags

    def forward(self, obs: th.Tensor, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic)

    def _predict(self, observation: th.Tensor, deterministic: bool = False) -> th.Tensor:
        states = self.encoder.to_index(observation.cpu().numpy())
        return th.as_tensor(self.act(states, deterministic)[0])

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """SB3's ``predict``: one observation or a batch (as from a VecEnv); no torch on this path."""
        if isinstance(observation, tuple) and len(observation) == 2 and isinstance(observation[1], dict):
            raise ValueError(
                "You have passed a tuple to predict() instead of an observation: use `obs, info = env.reset()` "
                "(gymnasium API) and pass `obs`, or `obs = vec_env.reset()` (SB3 VecEnv API)."
            )
        observation = np.asarray(observation)
        vectorized = observation.ndim > self.encoder.single_ndim
        actions, _ = self.act(self.encoder.to_index(observation), deterministic)
        if not vectorized:
            return actions.reshape(()), state
        return actions, state

"""A Q-table policy: Boltzmann (or epsilon-greedy) over Q(s, .), greedy when deterministic."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_traces.common.action_selection import EXPLORATION_MODES, q_table_act
from sb3_traces.common.memory import check_allocation
from sb3_traces.policies.table_policy import TablePolicy


class TabularQPolicy(TablePolicy):
    """Policy holding the table ``Q`` (n_states, n_actions) as a torch parameter, so SB3's
    ``save``/``load`` carry it; ``q_table`` is its live numpy view, which the learners update.

    :param observation_space: Discrete or MultiDiscrete observation space
    :param action_space: Discrete action space
    :param lr_schedule: unused (tabular learners have no optimiser); kept for SB3's policy signature
    :param temperature: Boltzmann temperature T of ``predict(..., deterministic=False)``
    :param exploration: ``"boltzmann"`` or ``"epsilon_greedy"``
    :param epsilon: exploration probability for ``"epsilon_greedy"``
    :param q_init: initial value of every entry of Q
    :param seed: seed of the generator used by ``predict(..., deterministic=False)``
    """

    act_function: ClassVar = q_table_act

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Any = None,
        temperature: float = 1.0,
        exploration: str = "boltzmann",
        epsilon: float = 0.1,
        q_init: float = 0.0,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, seed=seed)
        if exploration not in EXPLORATION_MODES:
            raise ValueError(f"exploration must be one of {sorted(EXPLORATION_MODES)}, got {exploration!r}")
        self.temperature = float(temperature)
        self.exploration = exploration
        self.epsilon = float(epsilon)
        self.q_init = float(q_init)
        n_states, n_actions = self.encoder.n_states, self.n_actions
        check_allocation(n_states * n_actions * 8, f"a Q-table of {n_states:,} states x {n_actions} actions")
        self.q = th.nn.Parameter(
            th.full((self.encoder.n_states, self.n_actions), self.q_init, dtype=th.float64), requires_grad=False
        )

    @property
    def q_table(self) -> np.ndarray:
        """The table as a numpy array (n_states, n_actions), sharing memory with the parameter."""
        return self.q.data.numpy()

    @property
    def learning_table(self) -> np.ndarray:
        """What the compiled update rules write to: the table itself."""
        return self.q.data.numpy()

    @property
    def sampling_mode(self) -> int:
        return EXPLORATION_MODES[self.exploration]

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(temperature=self.temperature, exploration=self.exploration, epsilon=self.epsilon, q_init=self.q_init)
        return data

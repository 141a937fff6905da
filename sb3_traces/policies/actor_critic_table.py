"""The AHC policy: actor preferences w and critic values v per box (Barto, Sutton & Anderson 1983)."""

from __future__ import annotations

from collections import namedtuple
from typing import Any, ClassVar

import numba
import numpy as np
import torch as th
from gymnasium import spaces

from sb3_traces.common.action_selection import GREEDY, boltzmann_action, greedy_action, is_policy_action
from sb3_traces.common.memory import check_allocation
from sb3_traces.policies.table_policy import TablePolicy

ActorCriticTable = namedtuple("ActorCriticTable", "w v")
ActorCriticTable.__doc__ = "Numpy views of the actor weights w (n_states, n_w) and critic values v (n_states,)."

#: pole.c's clamp of the actor weight inside ``prob_push_right``
WEIGHT_CLAMP = 50.0


def n_preferences(n_actions: int) -> int:
    """Columns of w: one weight per box for two actions (pole.c), one preference per action beyond."""
    return 1 if n_actions == 2 else n_actions


@numba.njit(cache=True, _nrt=False)
def actor_critic_act(table, s, mode, temperature, epsilon, u):
    """The AHC's ``act_function``: ``(action, is_policy)`` in box ``s``; ``temperature`` and
    ``epsilon`` are unused (the actor's own probabilities explore).

    Two actions (pole.c): ``p = 1 / (1 + exp(-clamp(w[s], -50, 50)))``, action 1 ("push right") if
    ``u < p``. More actions (**generalisation**): softmax over the preferences ``w[s, :]``.
    GREEDY mode takes the most probable action (ties: the first); ``is_policy`` says whether the
    action is that one (the tie rule of every learner: a tied action other than the first is
    non-policy).
    """
    w = table.w[s]
    if w.shape[0] == 1:
        h = min(max(w[0], -WEIGHT_CLAMP), WEIGHT_CLAMP)
        p = 1.0 / (1.0 + np.exp(-h))
        greedy = 1 if p > 0.5 else 0
        a = greedy if mode == GREEDY else (1 if u < p else 0)
        return a, a == greedy
    a = greedy_action(w) if mode == GREEDY else boltzmann_action(w, 1.0, u)
    return a, is_policy_action(w, a)


class ActorCriticTablePolicy(TablePolicy):
    """Policy of the adaptive heuristic critic: actor weights ``w`` and critic values ``v`` per box,
    both torch parameters (so SB3's ``save``/``load`` carry them); ``learning_table`` is their live
    numpy views, which the compiled AHC rule updates.

    With two actions ``w`` has one column, pole.c's weight (``P(action 1) = sigmoid(w)``); with more
    it has one preference per action (softmax). ``q_table`` gives the preferences per action
    (two actions: ``(0, w)``), whose argmax is the greedy action: AHC learns no action values.

    :param observation_space: Discrete or MultiDiscrete observation space (the boxes)
    :param action_space: Discrete action space
    :param lr_schedule: unused (kept for SB3's policy signature)
    :param seed: seed of the generator used by ``predict(..., deterministic=False)``
    """

    act_function: ClassVar = actor_critic_act

    def __init__(
        self, observation_space: spaces.Space, action_space: spaces.Space, lr_schedule: Any = None, seed: int | None = None
    ) -> None:
        super().__init__(observation_space, action_space, seed=seed)
        if self.n_actions < 2:
            raise ValueError(
                f"AHC needs at least two actions, got {action_space}: with one action the actor has nothing to "
                "learn. To evaluate a fixed policy use CTrace or SarsaLambda (a one-action Q-table is V)."
            )
        n_states = self.encoder.n_states
        n_w = n_preferences(self.n_actions)
        check_allocation(n_states * (n_w + 1) * 8, f"an actor-critic table of {n_states:,} boxes")
        self.w = th.nn.Parameter(th.zeros((n_states, n_w), dtype=th.float64), requires_grad=False)
        self.v = th.nn.Parameter(th.zeros(n_states, dtype=th.float64), requires_grad=False)

    @property
    def learning_table(self) -> ActorCriticTable:
        """``(w, v)`` as numpy arrays sharing memory with the parameters."""
        return ActorCriticTable(self.w.data.numpy(), self.v.data.numpy())

    @property
    def q_table(self) -> np.ndarray:
        """The actor's preferences per action (n_states, n_actions), a copy; two actions: ``(0, w)``."""
        w = self.w.data.numpy()
        if w.shape[1] == 1:
            return np.column_stack([np.zeros(w.shape[0]), w[:, 0]])
        return w.copy()

    @property
    def state_values(self) -> np.ndarray:
        """The critic's values v (n_states,), sharing memory with the parameter."""
        return self.v.data.numpy()

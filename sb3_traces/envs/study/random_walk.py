"""The 21-state random walk: a prediction problem (Sutton 1988; Sutton & Barto 2018, Example 7.1).

States ``0 .. n_states + 1`` in a chain; ``1 .. n_states`` are non-terminal, ``0`` and
``n_states + 1`` are terminal. Every episode starts in the middle, state ``(n_states + 1) // 2``
(11 of 21). Each step moves one state left or right with probability 1/2 each. Reward 0 on every
step except the one into a terminal: ``left_reward`` (-1) into state 0, ``right_reward`` (+1) into
state ``n_states + 1``, as Sutton & Barto's 19-state walk, generalised to 21 states. With
gamma = 1 the true values are ``v(i) = -1 + 2 i / (n_states + 1)``, i.e. ``(i - 11) / 11``.

**Policy evaluation by a control learner** (interpretation): the action space is ``Discrete(1)``.
With one action the Q-table *is* the value table, and every action is a policy action, so C-Trace
never cuts a trace: it reduces to every-visit constant-alpha Monte Carlo (with its trace
bookkeeping) and SARSA(lambda) reduces to TD(lambda), which is the prediction comparison the study
wants. Column 0 of a learner's ``q_table`` is its value estimate; ``rms_error`` scores it.

Compiled pure piece (numba)::

    random_walk_step(state, u, n_states, left_reward, right_reward)
        -> (next_state, reward, terminated)     # u: a uniform [0, 1) draw, left if u < 0.5

Ground truth: ``exact_values`` (a linear solve of the Bellman equation, any gamma in [0, 1]) and
``rms_error`` (root-mean-square error over the non-terminal states, as Sutton & Barto's figures).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces

from sb3_traces.envs import time_limits

N_STATES = 21
LEFT_REWARD = -1.0
RIGHT_REWARD = 1.0
#: Time limit of ``RandomWalk21-v0``; P(an episode lasts this long) < 1e-40, so it never binds.
MAX_EPISODE_STEPS = time_limits.RANDOM_WALK


@numba.njit(cache=True)
def random_walk_step(
    state: int, u: float, n_states: int, left_reward: float, right_reward: float
) -> tuple[int, float, bool]:
    """One step of the random walk from non-terminal ``state``.

    :param state: current state in ``1 .. n_states``
    :param u: a uniform draw in [0, 1); the walk goes left if ``u < 0.5``, else right
    :param n_states: number of non-terminal states
    :param left_reward: reward for stepping into state 0
    :param right_reward: reward for stepping into state ``n_states + 1``
    :return: ``(next_state, reward, terminated)``
    """
    next_state = state - 1 if u < 0.5 else state + 1
    if next_state == 0:
        return next_state, left_reward, True
    if next_state == n_states + 1:
        return next_state, right_reward, True
    return next_state, 0.0, False


def _check_n_states(n_states: int) -> int:
    if isinstance(n_states, bool) or not hasattr(n_states, "__index__") or n_states < 1 or n_states % 2 == 0:
        raise ValueError(f"n_states must be an odd positive int (so the walk has a middle), got {n_states!r}")
    return int(n_states)


def exact_values(
    n_states: int = N_STATES,
    gamma: float = 1.0,
    left_reward: float = LEFT_REWARD,
    right_reward: float = RIGHT_REWARD,
) -> np.ndarray:
    """True state values of the random walk under its (only) policy.

    Solves ``v = r + gamma P v`` over the non-terminal states, where ``r(i)`` is the expected
    reward of a step from ``i`` and ``P`` the transitions among non-terminal states.

    :param n_states: number of non-terminal states (odd)
    :param gamma: discount in [0, 1]
    :param left_reward: reward into the left terminal
    :param right_reward: reward into the right terminal
    :return: array of length ``n_states + 2`` indexed by state; the terminals' entries are 0
    """
    n = _check_n_states(n_states)
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must be in [0, 1], got {gamma!r}")
    transitions = np.zeros((n, n))
    rewards = np.zeros(n)
    for i in range(n):  # row i is state i + 1
        if i > 0:
            transitions[i, i - 1] = 0.5
        if i < n - 1:
            transitions[i, i + 1] = 0.5
    rewards[0] += 0.5 * left_reward
    rewards[-1] += 0.5 * right_reward
    values = np.zeros(n + 2)
    values[1:-1] = np.linalg.solve(np.eye(n) - gamma * transitions, rewards)
    return values


def rms_error(estimate: np.ndarray, gamma: float = 1.0, true_values: np.ndarray | None = None) -> float:
    """Root-mean-square error of a value estimate over the non-terminal states ``1 .. n``.

    The package's learners take gamma < 1, so score them with the gamma they learnt with.

    :param estimate: values indexed by state, shape ``(n + 2,)``, or a ``(n + 2, 1)`` Q-table
    :param gamma: the discount of the reference ``exact_values(n, gamma)`` (used without ``true_values``)
    :param true_values: an explicit reference, shape ``(n + 2,)`` (e.g. for other end rewards)
    :return: ``sqrt(mean_i (estimate[i] - true[i])^2)`` over ``i = 1 .. n``
    """
    values = np.asarray(estimate, dtype=np.float64)
    if values.ndim == 2:
        if values.shape[1] != 1:
            raise ValueError(
                f"a Q-table estimate must have one action column (Discrete(1)), got shape {values.shape}"
            )
        values = values[:, 0]
    if values.ndim != 1 or values.shape[0] < 3:
        raise ValueError(f"estimate must have shape (n_states + 2,) or (n_states + 2, 1), got {values.shape}")
    reference = exact_values(values.shape[0] - 2, gamma) if true_values is None else np.asarray(true_values)
    if reference.shape != values.shape:
        raise ValueError(f"estimate has shape {values.shape} but true_values has shape {reference.shape}")
    return float(np.sqrt(np.mean((values[1:-1] - reference[1:-1]) ** 2)))


class RandomWalkEnv(gym.Env):
    """The random-walk chain as a gymnasium env: ``Discrete(n_states + 2)`` obs, ``Discrete(1)`` action.

    ``reset(options={"state": i})`` starts in non-terminal state ``i`` instead of the middle.

    :param n_states: number of non-terminal states (odd; 21 for ``RandomWalk21-v0``)
    :param left_reward: reward into the left terminal state 0
    :param right_reward: reward into the right terminal state ``n_states + 1``
    :param render_mode: ``None`` or ``"rgb_array"`` (the chain as a strip, current state in red)
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        n_states: int = N_STATES,
        left_reward: float = LEFT_REWARD,
        right_reward: float = RIGHT_REWARD,
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f'render_mode must be None or "rgb_array", got {render_mode!r}')
        self.n_states = _check_n_states(n_states)
        self.left_reward = float(left_reward)
        self.right_reward = float(right_reward)
        self.render_mode = render_mode
        self.start_state = (self.n_states + 1) // 2
        self.observation_space = spaces.Discrete(self.n_states + 2)
        self.action_space = spaces.Discrete(1)
        self.state = self.start_state

    def exact_values(self, gamma: float = 1.0) -> np.ndarray:
        """True values of this chain (see the module's ``exact_values``)."""
        return exact_values(self.n_states, gamma, self.left_reward, self.right_reward)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        state = self.start_state if not options or "state" not in options else options["state"]
        if isinstance(state, bool) or not hasattr(state, "__index__") or not 1 <= state <= self.n_states:
            raise ValueError(f"options['state'] must be a non-terminal state in 1..{self.n_states}, got {state!r}")
        self.state = int(state)
        return self.state, {}

    def step(self, action: int):
        if not self.action_space.contains(action):
            raise ValueError(f"the random walk has a single action 0 (Discrete(1)), got {action!r}")
        if self.state in (0, self.n_states + 1):
            raise RuntimeError("the episode has terminated; call reset() before step()")
        state, reward, terminated = random_walk_step(
            self.state, self.np_random.random(), self.n_states, self.left_reward, self.right_reward
        )
        self.state = int(state)
        return self.state, float(reward), bool(terminated), False, {}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        from sb3_traces.envs.study.render import random_walk_frame

        return random_walk_frame(self.state, self.n_states)

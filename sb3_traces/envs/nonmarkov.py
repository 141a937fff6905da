"""The paper's non-Markov decision problem as ``NonMarkov-v0`` (docs/experiments.md, section 2).

Four states A=0, B=1, C=2, D=3; two actions. A trial starts in A or B (equally likely); from A
or B action 0 leads to C and action 1 to D (reward 0). Any action in C or D ends the trial with a
reward that depends on the current state, the action *and the previous state*, which the agent
does not observe; so the problem is non-Markov in the observed state:

=============  ==========  ==========
state, action  previous A  previous B
=============  ==========  ==========
C, 0           +1.0        -2.0
C, 1            0.0         0.0
D, 0           -2.0        +1.0
D, 1           -0.1        -0.1
=============  ==========  ==========

The terminal observation is the state the last action was taken in (C or D); a learner never
uses its value since the trial has ended.

Signature of the dynamics (numba ``@njit``)::

    nonmarkov_step(previous: int, state: int, action: int) -> (next_state: int, reward: float, terminated: bool)
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces

A, B, C, D = 0, 1, 2, 3
STATE_NAMES = "ABCD"
#: ``REWARDS[previous, state - C, action]`` for previous in (A, B), state in (C, D).
REWARDS = np.array(
    [
        [[1.0, 0.0], [-2.0, -0.1]],  # previous A: (C, 0), (C, 1); (D, 0), (D, 1)
        [[-2.0, 0.0], [1.0, -0.1]],  # previous B
    ]
)
TRIAL_LENGTH = 2


@numba.njit(cache=True)
def nonmarkov_step(previous, state, action):
    """One step; ``previous`` is the state before ``state`` (ignored in A and B)."""
    if state == A or state == B:
        return (C if action == 0 else D), 0.0, False
    return state, REWARDS[previous, state - C, action], True


class NonMarkovEnv(gym.Env):
    """Pendrith & Ryan's 4-state non-Markov decision problem: ``Discrete(4)`` obs, ``Discrete(2)`` actions."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(4)
        self.action_space = spaces.Discrete(2)
        self.state: int | None = None
        self.previous = A
        self.last_state = A

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start in A or B, equally likely (drawn from ``self.np_random``)."""
        super().reset(seed=seed)
        self.state = int(self.np_random.integers(2))
        self.previous = self.last_state = self.state
        return self.state, {}

    def step(self, action):
        if self.state is None:
            raise RuntimeError("NonMarkov-v0: call reset() before step() (and after each trial)")
        if not self.action_space.contains(action):
            raise ValueError(f"NonMarkov-v0 action must be 0 or 1, got {action!r}")
        next_state, reward, terminated = nonmarkov_step(self.previous, self.state, int(action))
        self.previous = self.state
        self.state = None if terminated else int(next_state)
        self.last_state = int(next_state)
        info = {"previous_state": STATE_NAMES[self.previous]}
        return int(next_state), float(reward), bool(terminated), False, info

    def render(self) -> np.ndarray | None:
        """RGB strip of the four states (A, B | C, D); the current one is filled, the others outlined."""
        if self.render_mode != "rgb_array":
            return None
        image = np.full((60, 240, 3), 255, dtype=np.uint8)
        for state in range(4):
            left = 10 + 60 * state
            cell = image[10:50, left : left + 40]
            cell[:] = (40, 110, 200) if state == self.last_state else (210, 210, 210)
            cell[3:-3, 3:-3] = (40, 110, 200) if state == self.last_state else (255, 255, 255)
        return image

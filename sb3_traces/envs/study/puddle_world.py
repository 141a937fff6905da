"""Puddle-world (Boyan & Moore 1995; Sutton 1996), continuous and on a grid.

Definition followed: Sutton (1996), "Generalization in reinforcement learning: successful examples
using sparse coarse coding", NIPS 8, as its text is quoted by public ports, cross-checked against
RLPy's ``PuddleWorld`` (which cites Sutton 1996 and Jong & Stone 2006):

- State: a point ``(x, y)`` in the unit square.
- Actions (4): 0 up (+y), 1 down (-y), 2 right (+x), 3 left (-x), each moving ``STEP = 0.05``,
  with Gaussian noise of sd ``NOISE_SD = 0.01`` added to the motion along *both* dimensions
  (independent draws).
- Walls: Sutton's actions move "unless the movement would cause the agent to leave the limits of
  the space". **Interpretation** (as RLPy): each coordinate is clipped to ``[0, 1]``, so a move into
  a wall slides along it instead of being cancelled.
- Goal: ``x + y >= 1.9`` (the top-right corner), a true termination.
- Reward: -1 per step (the step that reaches the goal too), plus a penalty of
  ``-400 x`` (distance into the puddle, i.e. ``radius - distance to the puddle's axis``) for each
  puddle the new point lies in: Sutton's penalty applies if "either or both" puddles are entered,
  so the two penalties add. (RLPy takes only the larger one and pays 0 at the goal; we follow the
  paper's text.) The puddles are capsules of radius 0.1 around the segments
  (0.1, 0.75)-(0.45, 0.75) and (0.45, 0.4)-(0.45, 0.8).
- Start: uniform over the square outside the goal (RLPy's ``s0``; Sutton 1996's random starts).
  ``start_state=(x, y)`` fixes it instead (later ports fix (0.2, 0.4)).

Compiled pure pieces (numba), for the env and a compiled runner alike::

    puddle_penalty(x, y) -> float                    # 400 x total depth (>= 0)
    is_goal(x, y) -> bool
    puddle_world_step(x, y, action, noise_x, noise_y, noise_sd)
        -> (x', y', reward, terminated)              # noise_*: standard-normal draws

Envs: ``PuddleWorldEnv`` (``PuddleWorld-v0``, Box(2) float32 obs) and ``PuddleWorldGridEnv``
(``PuddleWorldGrid-v0``, Discrete obs: the index of the new point's cell in a ``bins`` grid over
the unit square, default 20 x 20 cells of side 0.05 = one action's step; index
``column * bins[1] + row`` with column from x and row from y, see ``grid.grid_index_2d``).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces

from sb3_traces.envs import time_limits
from sb3_traces.envs.study.grid import check_bins, grid_index_2d
from sb3_traces.envs.study.render import puddle_world_background, puddle_world_frame

STEP = 0.05
NOISE_SD = 0.01
GOAL_SUM = 1.9
STEP_REWARD = -1.0
PUDDLE_PENALTY_SCALE = 400.0
PUDDLE_RADIUS = 0.1
#: Time limit of the registered ids (RLPy's episode cap).
MAX_EPISODE_STEPS = time_limits.PUDDLE_WORLD
#: Each puddle's axis segment as (x0, y0, x1, y1).
PUDDLES = np.array([[0.1, 0.75, 0.45, 0.75], [0.45, 0.4, 0.45, 0.8]], dtype=np.float64)
#: Action -> (dx, dy) before noise, in Sutton's order: up, down, right, left.
ACTION_MOVES = np.array([[0.0, STEP], [0.0, -STEP], [STEP, 0.0], [-STEP, 0.0]], dtype=np.float64)


@numba.njit(cache=True)
def _distance_to_segment(x: float, y: float, x0: float, y0: float, x1: float, y1: float) -> float:
    """Euclidean distance from ``(x, y)`` to the segment ``(x0, y0)-(x1, y1)``."""
    dx = x1 - x0
    dy = y1 - y0
    t = ((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)
    t = min(max(t, 0.0), 1.0)
    return math.hypot(x - (x0 + t * dx), y - (y0 + t * dy))


@numba.njit(cache=True)
def puddle_penalty(x: float, y: float) -> float:
    """``400 * sum over puddles of max(0, radius - distance to its axis)`` at ``(x, y)``.

    Subtract it from the step reward (Sutton 1996: -400 times the distance into the puddle).
    """
    total = 0.0
    for p in range(PUDDLES.shape[0]):
        depth = PUDDLE_RADIUS - _distance_to_segment(
            x, y, PUDDLES[p, 0], PUDDLES[p, 1], PUDDLES[p, 2], PUDDLES[p, 3]
        )
        if depth > 0.0:
            total += depth
    return PUDDLE_PENALTY_SCALE * total


@numba.njit(cache=True)
def is_goal(x: float, y: float) -> bool:
    """The goal region ``x + y >= 1.9``."""
    return x + y >= GOAL_SUM


@numba.njit(cache=True)
def puddle_world_step(
    x: float, y: float, action: int, noise_x: float, noise_y: float, noise_sd: float
) -> tuple[float, float, float, bool]:
    """One step of puddle-world.

    :param x: current x in [0, 1]
    :param y: current y in [0, 1]
    :param action: 0 up, 1 down, 2 right, 3 left
    :param noise_x: a standard-normal draw for the x motion
    :param noise_y: a standard-normal draw for the y motion
    :param noise_sd: the noise scale (``NOISE_SD`` in the benchmark; 0 for a deterministic step)
    :return: ``(x', y', reward, terminated)``, reward ``-1 - puddle_penalty(x', y')``
    """
    nx = min(max(x + ACTION_MOVES[action, 0] + noise_sd * noise_x, 0.0), 1.0)
    ny = min(max(y + ACTION_MOVES[action, 1] + noise_sd * noise_y, 0.0), 1.0)
    return nx, ny, STEP_REWARD - puddle_penalty(nx, ny), is_goal(nx, ny)


class PuddleWorldEnv(gym.Env):
    """Puddle-world with a continuous ``Box(2)`` observation ``(x, y)``; see the module docstring.

    :param noise_sd: sd of the Gaussian motion noise per dimension (Sutton 1996: 0.01)
    :param start_state: ``"random"`` (uniform outside the goal) or a fixed point ``(x, y)``
    :param render_mode: ``None`` or ``"rgb_array"`` (the square, puddles shaded, agent in red)
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        noise_sd: float = NOISE_SD,
        start_state: str | tuple[float, float] = "random",
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f'render_mode must be None or "rgb_array", got {render_mode!r}')
        if not (np.isfinite(noise_sd) and noise_sd >= 0.0):
            raise ValueError(f"noise_sd must be a finite float >= 0, got {noise_sd!r}")
        if isinstance(start_state, str):
            if start_state != "random":
                raise ValueError(f'start_state must be "random" or a point (x, y), got {start_state!r}')
            self._fixed_start = None
        else:
            start = np.asarray(start_state, dtype=np.float64)
            if start.shape != (2,) or not np.all((start >= 0.0) & (start <= 1.0)) or is_goal(*start):
                raise ValueError(
                    "start_state must be a point (x, y) in the unit square outside the goal "
                    f"x + y >= {GOAL_SUM}, got {start_state!r}"
                )
            self._fixed_start = start
        self.noise_sd = float(noise_sd)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(4)
        self.observation_space = self._make_observation_space()
        self.state = np.zeros(2, dtype=np.float64)
        self._background: np.ndarray | None = None

    def _make_observation_space(self) -> spaces.Space:
        return spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)

    def _observe(self) -> Any:
        return self.state.astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if self._fixed_start is not None:
            self.state = self._fixed_start.copy()
        else:
            self.state = self.np_random.uniform(0.0, 1.0, size=2)
            while is_goal(self.state[0], self.state[1]):
                self.state = self.np_random.uniform(0.0, 1.0, size=2)
        return self._observe(), {}

    def step(self, action: int):
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an int in 0..3 (up, down, right, left), got {action!r}")
        noise = self.np_random.standard_normal(2)
        x, y, reward, terminated = puddle_world_step(
            self.state[0], self.state[1], int(action), noise[0], noise[1], self.noise_sd
        )
        self.state = np.array([x, y], dtype=np.float64)
        return self._observe(), float(reward), bool(terminated), False, {}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._background is None:
            self._background = puddle_world_background(puddle_penalty, is_goal)
        return puddle_world_frame(self._background, self.state[0], self.state[1])


class PuddleWorldGridEnv(PuddleWorldEnv):
    """Puddle-world observed as the index of its cell in a ``bins`` grid over the unit square.

    The dynamics are the continuous ones; only the observation is coarse (the learner sees a
    non-Markov view of the point). Default 20 x 20 cells of side 0.05, one action's step.

    :param bins: cells along x and along y
    :param kwargs: as ``PuddleWorldEnv``
    """

    def __init__(self, bins: tuple[int, int] = (20, 20), **kwargs: Any) -> None:
        self.bins = check_bins(bins)
        super().__init__(**kwargs)

    def _make_observation_space(self) -> spaces.Space:
        return spaces.Discrete(self.bins[0] * self.bins[1])

    def _observe(self) -> Any:
        return int(grid_index_2d(self.state[0], self.state[1], 0.0, 1.0, self.bins[0], 0.0, 1.0, self.bins[1]))

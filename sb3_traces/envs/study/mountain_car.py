"""Mountain-car (Moore 1990; Sutton 1996) with gymnasium's dynamics, and its tabular variant.

The dynamics are gymnasium's ``MountainCarEnv.step`` operation for operation (its constants are read
from that class, not retyped), so a step here equals gymnasium's bit for bit (tested)::

    velocity += (action - 1) * force + cos(3 position) * (-gravity);  clip to +-max_speed
    position += velocity;                                             clip to [min, max]_position
    if position == min_position and velocity < 0: velocity = 0       # inelastic left wall
    terminated = position >= goal_position and velocity >= goal_velocity

Reward -1 per step. The start is gymnasium's: position uniform in [-0.6, -0.4], velocity 0.

Compiled pure piece (numba), for the env and a compiled runner alike (deterministic: no noise)::

    mountain_car_step(position, velocity, action) -> (position', velocity', terminated)

``MountainCarTabularEnv`` (``MountainCarTabular-v0``) observes the index of the state's cell in a
``bins`` grid over position [-1.2, 0.6] x velocity [-0.07, 0.07], default 20 x 20 (cells of 0.09
in position and 0.007 in velocity), index ``position_cell * bins[1] + velocity_cell``.
Tile coding (CMACs: several offset grids, each state active in one cell of every tiling, as in
Sutton 1996) is the documented alternative representation; it is not implemented here, since the
tabular learners update one Discrete state per step and a tile coder needs linear function
approximation over many active tiles.
For a Box observation use gymnasium's own ``MountainCar-v0`` (the same dynamics), passing
``max_episode_steps`` to match the tabular id's limit.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control.mountain_car import MountainCarEnv as _GymMountainCar

from sb3_traces.envs import time_limits
from sb3_traces.envs.study.grid import check_bins, grid_index_2d

_GYM = _GymMountainCar()
MIN_POSITION = float(_GYM.min_position)
MAX_POSITION = float(_GYM.max_position)
MAX_SPEED = float(_GYM.max_speed)
GOAL_POSITION = float(_GYM.goal_position)
GOAL_VELOCITY = float(_GYM.goal_velocity)
FORCE = float(_GYM.force)
GRAVITY = float(_GYM.gravity)
#: gymnasium's reset bounds for the start position (velocity starts at 0)
START_LOW, START_HIGH = -0.6, -0.4
STEP_REWARD = -1.0
#: Time limit of ``MountainCarTabular-v0``: 5 x gymnasium's 200 (see ``sb3_traces.envs.study``).
MAX_EPISODE_STEPS = time_limits.MOUNTAIN_CAR
del _GYM


@numba.njit(cache=True)
def mountain_car_step(position: float, velocity: float, action: int) -> tuple[float, float, bool]:
    """One step of gymnasium's ``MountainCarEnv`` (same operations in the same order).

    :param position: car position
    :param velocity: car velocity
    :param action: 0 push left, 1 no push, 2 push right
    :return: ``(position', velocity', terminated)``
    """
    velocity = velocity + ((action - 1) * FORCE + math.cos(3 * position) * (-GRAVITY))
    velocity = min(max(velocity, -MAX_SPEED), MAX_SPEED)
    position = position + velocity
    position = min(max(position, MIN_POSITION), MAX_POSITION)
    if position == MIN_POSITION and velocity < 0:
        velocity = 0.0
    return position, velocity, position >= GOAL_POSITION and velocity >= GOAL_VELOCITY


class MountainCarEnv(gym.Env):
    """Mountain-car with a ``Box(2)`` observation (position, velocity) and reward -1 per step.

    :param render_mode: ``None`` or ``"rgb_array"`` (drawn by gymnasium's MountainCarEnv; needs pygame)
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f'render_mode must be None or "rgb_array", got {render_mode!r}')
        self.render_mode = render_mode
        self._renderer: _GymMountainCar | None = None
        self.action_space = spaces.Discrete(3)
        self.observation_space = self._make_observation_space()
        self.state = np.zeros(2, dtype=np.float64)

    def _make_observation_space(self) -> spaces.Space:
        low = np.array([MIN_POSITION, -MAX_SPEED], dtype=np.float32)
        high = np.array([MAX_POSITION, MAX_SPEED], dtype=np.float32)
        return spaces.Box(low, high, dtype=np.float32)

    def _observe(self) -> Any:
        return self.state.astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.state = np.array([self.np_random.uniform(START_LOW, START_HIGH), 0.0])
        return self._observe(), {}

    def step(self, action: int):
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an int in 0..2 (left, none, right), got {action!r}")
        position, velocity, terminated = mountain_car_step(self.state[0], self.state[1], int(action))
        self.state = np.array([position, velocity], dtype=np.float64)
        return self._observe(), STEP_REWARD, bool(terminated), False, {}

    def render(self) -> np.ndarray | None:
        """gymnasium's own mountain-car drawing of the current state."""
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = _GymMountainCar(render_mode="rgb_array")
        self._renderer.state = self.state.copy()
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class MountainCarTabularEnv(MountainCarEnv):
    """Mountain-car observed as its cell in a ``bins`` grid of position x velocity.

    :param bins: cells along position and along velocity (default 20 x 20)
    :param render_mode: ``None`` or ``"rgb_array"``
    """

    def __init__(self, bins: tuple[int, int] = (20, 20), render_mode: str | None = None) -> None:
        self.bins = check_bins(bins)
        super().__init__(render_mode=render_mode)

    def _make_observation_space(self) -> spaces.Space:
        return spaces.Discrete(self.bins[0] * self.bins[1])

    def _observe(self) -> Any:
        return int(
            grid_index_2d(
                self.state[0], self.state[1],
                MIN_POSITION, MAX_POSITION, self.bins[0],
                -MAX_SPEED, MAX_SPEED, self.bins[1],
            )
        )

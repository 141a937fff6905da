"""The four study domains as compiled ``reset`` / ``step`` pairs over a float64 state array, for
the study's compiled episode loop (``episodic_loop.py``).

Each pair calls the domain's own compiled dynamics from ``sb3_traces.envs`` and draws its noise
from ``env_rng`` exactly as the registered gymnasium env draws from ``self.np_random`` (same
calls, same order), so with ``env_rng = numpy.random.default_rng(seed)`` a run reproduces
``Algo(env_id, seed=seed).learn(...)`` draw for draw (tests/study4/test_episodic_loop.py)::

    reset(env_state, env_params, env_rng) -> observation index
    step(env_state, action, env_params, env_rng) -> (observation index, reward, terminated)

``env_state`` holds the true state (and, for cart-pole, the runner's work arrays after it);
``env_params`` the domain's constants (cart-pole's ``cartpole_params``; empty for the others).
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_traces.envs.cartpole.dynamics import cartpole_params
from sb3_traces.envs.study.grid import grid_index_2d
from sb3_traces.envs.study.mountain_car import (
    MAX_POSITION,
    MAX_SPEED,
    MIN_POSITION,
    START_HIGH,
    START_LOW,
    STEP_REWARD,
    mountain_car_step,
)
from sb3_traces.envs.study.puddle_world import NOISE_SD, is_goal, puddle_world_step
from sb3_traces.envs.study.random_walk import LEFT_REWARD, N_STATES, RIGHT_REWARD, random_walk_step
from sb3_traces.runner.cartpole import cartpole_env_step, cartpole_reset

#: cells per dimension of ``PuddleWorldGrid-v0`` and ``MountainCarTabular-v0`` (their defaults)
GRID_BINS = 20
#: redraws of a puddle-world start in the goal before giving up (the goal is a corner of the square:
#: a million draws all inside it do not happen)
MAX_START_REDRAWS = 1_000_000


# ---------------------------------------------------------------- puddle-world (PuddleWorldGrid-v0)
@numba.njit(cache=True)
def _puddle_observe(env_state):
    return grid_index_2d(env_state[0], env_state[1], 0.0, 1.0, GRID_BINS, 0.0, 1.0, GRID_BINS)


@numba.njit(cache=True)
def puddle_reset(env_state, env_params, env_rng):
    """``PuddleWorldEnv.reset``: a uniform point of the square, redrawn while in the goal."""
    env_state[0] = env_rng.uniform(0.0, 1.0)
    env_state[1] = env_rng.uniform(0.0, 1.0)
    redraws = 0
    while is_goal(env_state[0], env_state[1]):
        redraws += 1
        if redraws > MAX_START_REDRAWS:
            raise RuntimeError("puddle-world reset: every start drawn was in the goal (is_goal changed?)")
        env_state[0] = env_rng.uniform(0.0, 1.0)
        env_state[1] = env_rng.uniform(0.0, 1.0)
    return _puddle_observe(env_state)


@numba.njit(cache=True)
def puddle_step(env_state, action, env_params, env_rng):
    """``PuddleWorldEnv.step``: two standard normals (x then y), then ``puddle_world_step``."""
    noise_x = env_rng.standard_normal()
    noise_y = env_rng.standard_normal()
    x, y, reward, terminated = puddle_world_step(env_state[0], env_state[1], action, noise_x, noise_y, NOISE_SD)
    env_state[0] = x
    env_state[1] = y
    return _puddle_observe(env_state), reward, terminated


# ---------------------------------------------------------------- mountain-car (MountainCarTabular-v0)
@numba.njit(cache=True)
def _mountain_car_observe(env_state):
    return grid_index_2d(
        env_state[0], env_state[1], MIN_POSITION, MAX_POSITION, GRID_BINS, -MAX_SPEED, MAX_SPEED, GRID_BINS
    )


@numba.njit(cache=True)
def mountain_car_reset(env_state, env_params, env_rng):
    """``MountainCarEnv.reset``: position uniform in [-0.6, -0.4], velocity 0."""
    env_state[0] = env_rng.uniform(START_LOW, START_HIGH)
    env_state[1] = 0.0
    return _mountain_car_observe(env_state)


@numba.njit(cache=True)
def mountain_car_env_step(env_state, action, env_params, env_rng):
    """``MountainCarEnv.step`` (deterministic, reward -1)."""
    position, velocity, terminated = mountain_car_step(env_state[0], env_state[1], action)
    env_state[0] = position
    env_state[1] = velocity
    return _mountain_car_observe(env_state), STEP_REWARD, terminated


# ---------------------------------------------------------------- random walk (RandomWalk21-v0)
@numba.njit(cache=True)
def random_walk_reset(env_state, env_params, env_rng):
    """``RandomWalkEnv.reset``: the middle state, no draw."""
    env_state[0] = (N_STATES + 1) // 2
    return int(env_state[0])


@numba.njit(cache=True)
def random_walk_env_step(env_state, action, env_params, env_rng):
    """``RandomWalkEnv.step``: one uniform draw, left if below 0.5."""
    next_state, reward, terminated = random_walk_step(
        int(env_state[0]), env_rng.random(), N_STATES, LEFT_REWARD, RIGHT_REWARD
    )
    env_state[0] = next_state
    return next_state, reward, terminated


# ---------------------------------------------------------------- pole-and-cart (NoisyCartPoleBoxes-v0)
#: length of cart-pole's ``env_state``: the true state (4), then the runner's work arrays: the noise
#: draws (8) and the observed state (4)
CARTPOLE_STATE_SIZE = 16


@numba.njit(cache=True)
def cartpole_boxes_reset(env_state, env_params, env_rng):
    """``NoisyCartPoleBoxesEnv.reset`` with ``start_state="zero"`` (pole.c), via the runner's reset."""
    return cartpole_reset(env_rng, False, env_params, env_state[0:4], env_state[4:12], env_state[12:16])


@numba.njit(cache=True)
def cartpole_boxes_step(env_state, action, env_params, env_rng):
    """``NoisyCartPoleBoxesEnv.step`` with the failure signal: r = -1 at failure, else 0."""
    box, failed = cartpole_env_step(env_state[0:4], action, env_params, env_rng, env_state[4:12], env_state[12:16])
    return box, -1.0 if failed else 0.0, failed


def noiseless_cartpole_params() -> np.ndarray:
    """``cartpole_params`` of the noiseless pole-and-cart (noise level 0, both switches on)."""
    return cartpole_params("proportional", 0.0, True, True)

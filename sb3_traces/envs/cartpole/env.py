"""Noisy pole-and-cart as gymnasium environments ``NoisyCartPole-v0`` / ``NoisyCartPoleBoxes-v0``.

Subclasses gymnasium's ``CartPoleEnv`` for its spaces and renderer (``render_mode="rgb_array"``
draws the *true* state); the step is ``dynamics.cartpole_step`` with noise from ``self.np_random``.

What is drawn when (``dynamics.cartpole_draws_noise``): with a noise level above 0 and either switch
on, every step draws 8 standard normals (4 for the disturbance, then 4 for the sensor) and every
reset 4 (the sensor), after the 4 uniforms of a random start; both sets whichever switch is on, so
the true trajectory does not depend on ``sensor_noise``. Without noise (level 0, or both switches
off) a step draws nothing and a reset only a random start's uniforms. The compiled runner
(``sb3_traces.runner.cartpole``) draws the same, in the same order. The readings of the
disturbance (``disturbance_interval``, ``disturbance_target``: ``dynamics``) change what is applied,
never what is drawn.

The env has no time limit of its own: the registered ``TimeLimit`` of 10,000 steps is the paper's
criterion (one trial balancing 200 s); ``gymnasium.make(id, max_episode_steps=-1)`` removes it.
Stepping after ``terminated`` is undefined, as in gymnasium.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

from sb3_traces.envs import time_limits
from sb3_traces.envs.cartpole.boxes import N_BOXES, cartpole_box_unchecked
from sb3_traces.envs.cartpole.dynamics import (
    NOISE_DRAWS_PER_STEP,
    cartpole_draws_noise,
    cartpole_next_step_disturbed,
    cartpole_observe,
    cartpole_params,
    cartpole_start_trial,
    cartpole_step,
)

REWARD_MODES = ("failure", "survival")
START_STATES = ("zero", "random")
#: gymnasium CartPole's reset range, used for ``start_state="random"`` (robustness restarts).
RANDOM_START_HALF_WIDTH = 0.05
MAX_EPISODE_STEPS = time_limits.CARTPOLE
#: the noise of a step without noise (never read: the noise is off)
_NO_DRAWS = np.zeros(NOISE_DRAWS_PER_STEP)


class NoisyCartPoleEnv(CartPoleEnv):
    """Pole-and-cart with the paper's noise models (Pendrith & Ryan 1996, Sec. 5; docs/experiments.md).

    Observation: float32 ``[x, x_dot, theta, theta_dot]`` as the agent senses it (gymnasium's
    bounds; a noisy reading is clipped into them). Actions: 0 push left, 1 push right (10 N).

    :param noise_model: ``"proportional"`` (model 1: scale ``sigma * |v|``) or ``"normalised"``
        (model 2: scale ``sigma * sd(v)``, ``state_sd.STATE_SD``).
    :param noise_level: sigma as a fraction, 0.0 to 0.08 in the paper.
    :param sensor_noise: perturb what the agent observes (the true state is untouched).
    :param disturbance: perturb the true state after a physics step (every ``disturbance_interval``-th).
    :param disturbance_interval: k >= 1: the disturbance acts on steps k, 2k, ... of each trial
        (1, the default: every step, the literal reading; larger k: a labelled alternative reading).
    :param disturbance_target: ``"state"`` (default: scale ``sigma |v|`` of the new value, the literal
        reading) or ``"increment"`` (scale ``sigma |dv|`` of the step's change; model 1 only).
    :param reward_mode: ``"failure"`` (r = -1 at failure, else 0; the paper's signal) or
        ``"survival"`` (+1 every step, as gymnasium CartPole, for deep-RL baselines).
    :param start_state: ``"zero"`` (all zeros, as pole.c) or ``"random"`` (uniform +-0.05 per
        variable, for the robustness restarts). ``reset(options={"state": s})`` starts at ``s``.
    :param render_mode: ``None``, ``"rgb_array"`` or ``"human"`` (gymnasium's renderer).
    """

    def __init__(
        self,
        noise_model: str = "proportional",
        noise_level: float = 0.0,
        sensor_noise: bool = True,
        disturbance: bool = True,
        disturbance_interval: int = 1,
        disturbance_target: str = "state",
        reward_mode: str = "failure",
        start_state: str = "zero",
        render_mode: str | None = None,
    ) -> None:
        if reward_mode not in REWARD_MODES:
            raise ValueError(f"reward_mode must be 'failure' or 'survival', got {reward_mode!r}")
        if start_state not in START_STATES:
            raise ValueError(f"start_state must be 'zero' or 'random', got {start_state!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")
        super().__init__(render_mode=render_mode)
        self.params = cartpole_params(
            noise_model, noise_level, disturbance, sensor_noise,
            disturbance_interval=disturbance_interval, disturbance_target=disturbance_target,
        )
        self._draws_noise = bool(cartpole_draws_noise(self.params))
        self.noise_model = noise_model
        self.noise_level = float(noise_level)
        self.disturbance_interval = int(disturbance_interval)
        self.disturbance_target = disturbance_target
        self.reward_mode = reward_mode
        self.start_state = start_state

    def _observation(self, sensor_noise_draws: np.ndarray):
        observed = cartpole_observe(self.state, self.params, sensor_noise_draws)
        low, high = self.observation_space.low, self.observation_space.high
        return np.clip(observed, low, high).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super(CartPoleEnv, self).reset(seed=seed)  # gym.Env.reset: seeding only; the start is ours
        if options is not None and "state" in options:
            state = np.array(options["state"], dtype=np.float64)
            if state.shape != (4,) or not np.all(np.isfinite(state)):
                raise ValueError("options['state'] must be 4 finite numbers [x, x_dot, theta, theta_dot]")
        elif self.start_state == "random":
            w = RANDOM_START_HALF_WIDTH
            state = self.np_random.uniform(-w, w, size=4)
        else:
            state = np.zeros(4)
        self.state = state
        self.steps_beyond_terminated = None
        cartpole_start_trial(self.params)
        observation = self._observation(self.np_random.standard_normal(4) if self._draws_noise else _NO_DRAWS[4:])
        if self.render_mode == "human":
            self.render()
        return observation, {"state": self.state.copy()}

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"cart-pole action must be 0 (left) or 1 (right), got {action!r}")
        if self.state is None:
            raise RuntimeError("Call reset() before step()")
        draws = self.np_random.standard_normal(NOISE_DRAWS_PER_STEP) if self._draws_noise else _NO_DRAWS
        disturb = cartpole_next_step_disturbed(self.params)
        self.state, failed = cartpole_step(self.state, int(action), self.params, draws[:4], disturb)
        terminated = bool(failed)
        if self.reward_mode == "failure":
            reward = -1.0 if terminated else 0.0
        else:
            reward = 1.0
        if self.render_mode == "human":
            self.render()
        return self._observation(draws[4:]), reward, terminated, False, {"state": self.state.copy()}


class NoisyCartPoleBoxesEnv(NoisyCartPoleEnv):
    """:class:`NoisyCartPoleEnv` observed through pole.c's 162 BOXES (``Discrete(162)``).

    The noisy *observed* state is boxed. At failure pole.c's ``get_box`` returns -1; here the
    episode terminates and the terminal observation is ``cartpole_box_unchecked`` of the observed
    state: the outermost box on the side the state left (a valid index, its value never used by
    a learner since the state is terminal). Same keyword arguments as :class:`NoisyCartPoleEnv`.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.observation_space = spaces.Discrete(N_BOXES)

    def _observation(self, sensor_noise_draws: np.ndarray):
        observed = cartpole_observe(self.state, self.params, sensor_noise_draws)
        return int(cartpole_box_unchecked(observed))

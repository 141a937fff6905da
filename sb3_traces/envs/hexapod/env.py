"""The simulated hexapod as gymnasium environments ``Hexapod-v0`` and ``HexapodContinuous-v0``.

A continuing task (never ``terminated``); the registered ``TimeLimit`` of
``constants.MAX_EPISODE_STEPS`` = 1000 steps truncates it for reporting (10 of the paper's 100-step
windows). The paper's robot walked without resets: ``gym.make("Hexapod-v0", max_episode_steps=-1)``
drops the limit (gymnasium keeps the registered one for ``max_episode_steps=None``). Each step: the
reflexes turn the action into servo targets, the servos move for one control period, the body
follows its planted feet and the dragged mouse counts the motion (``simulator.hexapod_step``;
noise drawn from ``self.np_random``).

Reward (docs/experiments.md: positive for forward motion, negative for backward and lateral
motion)::

    r = reward_scale * (forward_mickeys - lateral_penalty * |lateral_mickeys|)

Magnitudes with the default constants (measured over 20,000 steps): the reference gait
(``hexapod_gait``) makes ~7400 forward mickeys per 100 steps (~74 a step, ~37 mm) and earns ~62 a
step, uniformly random actions ~2000, triggering neither or both ~0 after the first strokes.
Choose an exploration temperature relative to these values (or set ``reward_scale``: scaling the
reward by c is the same as dividing the temperature by c).

**The lateral penalty costs the tripod gait ~17 % of its reward** (74 forward, 12 lateral a
step). In each half-cycle one tripod carries the body alone, and a tripod has two legs on one
side, so its push drifts the body sideways (``drift`` = 0.15 mm per mm pushed, plus random sway
and the mouse's count noise). The drift changes sign with the tripod and cancels over a cycle, but
the reward charges ``|lateral|`` every step, so the gait pays it every step; a policy that walks
as fast with less single-tripod support would earn more (none over the boxes does:
``benchmarks/hexapod/best_box.py``).

**Loaded servos** (a labelled refinement, off by default): ``params=constants.LOADED_SERVOS``
slows an alpha servo pushing the body and makes a servo that starts from rest or reverses lose
part of the period (``servos.loaded_servo_step``); which servos are still turning is then state
the boxes do not show.

``info`` carries ``forward_mickeys`` and ``lateral_mickeys`` (what the mouse reported, ints) and
the true ``forward_mm`` / ``lateral_mm`` body motion of the step.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_traces.envs.hexapod.constants import (
    ALPHA_MAX,
    ALPHA_MIN,
    BETA_MAX,
    BETA_MIN,
    CONTROL_PERIOD_S,
    N_ACTIONS,
    N_BOXES,
    N_JOINTS,
    P_STANCE_SPEED,
    P_START_LAG,
    draw_noise,
    hexapod_params,
)
from sb3_traces.envs.hexapod.encoding import encode_box
from sb3_traces.envs.hexapod.reflexes import action_triggers
from sb3_traces.envs.hexapod.simulator import hexapod_step, loaded_hexapod_step

def hexapod_reward(forward_mickeys: float, lateral_mickeys: float, reward_scale: float, lateral_penalty: float) -> float:
    """The domain's reward, ``reward_scale * (forward - lateral_penalty * |lateral|)`` in mickeys:
    positive for forward motion, negative for backward and lateral motion (docs/experiments.md, domain 3).
    The simulator and the serial hardware env (a real mouse) both use it."""
    return reward_scale * (forward_mickeys - lateral_penalty * abs(lateral_mickeys))


#: Half-width of the uniform jitter on each alpha at reset (the legs start near a neutral stance).
RESET_ALPHA_JITTER = 0.05


class HexapodEnv(gym.Env):
    """Simulated hexapod with two tripods, built-in reflexes and a dragged mouse (domain 3).

    Observation: ``Discrete(1024)`` boxes (``encoding.encode_box``), or with
    ``continuous_observation=True`` a float32 ``Box(6)``
    ``[alpha_A, beta_A, alpha_B, beta_B, triggered_A, triggered_B]`` for DQN/PPO.
    Actions ``Discrete(4)``: 0 trigger both tripods, 1 A only, 2 B only, 3 neither.

    :param continuous_observation: give the 6 continuous variables instead of the box index.
    :param noise_scale: multiplies every noise draw (0 gives a deterministic robot).
    :param lateral_penalty: weight of ``|lateral_mickeys|`` in the reward.
    :param reward_scale: multiplies the reward (units: mickeys at 1.0).
    :param params: overrides of the model constants, e.g. ``{"dropout_prob": 0.0}``
        (names and reasons in ``constants.PARAMETERS``).
    :param render_mode: ``None`` or ``"rgb_array"`` (a top view of the legs).
    """

    #: for learners that take them (``gamma=None``, ``relative_temperature=None``;
    #: ``sb3_traces/common/task_declarations.py``): ``discount``, the task's own horizon, about ten
    #: steps, more than one 6-step gait cycle; ``relative_temperature``, the exploration at which
    #: every Q-table learner walks within 5 % of its best while it learns (docs/algorithms.md)
    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1.0 / CONTROL_PERIOD_S), "discount": 0.9,
                "relative_temperature": 0.1}

    def __init__(
        self,
        continuous_observation: bool = False,
        noise_scale: float = 1.0,
        lateral_penalty: float = 1.0,
        reward_scale: float = 1.0,
        params: dict[str, float] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        for name, value in (("noise_scale", noise_scale), ("lateral_penalty", lateral_penalty)):
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        if not np.isfinite(reward_scale) or reward_scale <= 0.0:
            raise ValueError(f"reward_scale must be finite and > 0, got {reward_scale}")
        self.continuous_observation = bool(continuous_observation)
        self.noise_scale = float(noise_scale)
        self.lateral_penalty = float(lateral_penalty)
        self.reward_scale = float(reward_scale)
        self.params = hexapod_params(**(params or {}))
        #: the loaded-servo refinement is on (``servos.loaded_servo_step``); else the ideal servos
        self.loaded_servos = bool(self.params[P_STANCE_SPEED] != 1.0 or self.params[P_START_LAG] != 0.0)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(N_ACTIONS)
        if self.continuous_observation:
            low = np.array([ALPHA_MIN, BETA_MIN, ALPHA_MIN, BETA_MIN, 0.0, 0.0], dtype=np.float32)
            high = np.array([ALPHA_MAX, BETA_MAX, ALPHA_MAX, BETA_MAX, 1.0, 1.0], dtype=np.float32)
            self.observation_space = spaces.Box(low, high, dtype=np.float32)
        else:
            self.observation_space = spaces.Discrete(N_BOXES)
        self.joints = np.zeros(N_JOINTS)
        self.servos_moving = np.zeros(N_JOINTS)  # loaded servos: sign of each one still turning
        self.triggers = (False, False)
        self.mouse_residual = np.zeros(2)
        self.body_position_mm = np.zeros(2)  # true forward, lateral position (for rendering)

    def _observation(self) -> int | np.ndarray:
        if self.continuous_observation:
            return np.concatenate([self.joints, np.asarray(self.triggers, float)]).astype(np.float32)
        return int(encode_box(self.joints, self.triggers[0], self.triggers[1]))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start from a neutral stance: all feet down, alphas jittered by +-0.05, nothing triggered."""
        super().reset(seed=seed)
        self.joints = np.zeros(N_JOINTS)
        self.joints[0::2] = self.np_random.uniform(-RESET_ALPHA_JITTER, RESET_ALPHA_JITTER, 2)
        self.servos_moving = np.zeros(N_JOINTS)
        self.triggers = (False, False)
        self.mouse_residual = np.zeros(2)
        self.body_position_mm = np.zeros(2)
        return self._observation(), {}

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"Hexapod action must be 0, 1, 2 or 3, got {action!r}")
        action = int(action)
        servo_noise, body_noise = draw_noise(self.np_random, self.noise_scale)
        if self.loaded_servos:
            joints, self.servos_moving, forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual = (
                loaded_hexapod_step(self.joints, self.servos_moving, action, self.mouse_residual, servo_noise,
                                    body_noise, self.params)
            )
        else:
            joints, forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual = hexapod_step(
                self.joints, action, self.mouse_residual, servo_noise, body_noise, self.params
            )
        self.joints, self.mouse_residual = joints, residual
        self.triggers = action_triggers(action)
        self.body_position_mm += (forward_mm, lateral_mm)
        reward = self.reward_from_mickeys(forward_mickeys, lateral_mickeys)
        info = {
            "forward_mickeys": int(forward_mickeys),
            "lateral_mickeys": int(lateral_mickeys),
            "forward_mm": float(forward_mm),
            "lateral_mm": float(lateral_mm),
        }
        return self._observation(), float(reward), False, False, info

    def reward_from_mickeys(self, forward_mickeys: int, lateral_mickeys: int) -> float:
        """The domain's reward for this env's constants (see :func:`hexapod_reward`)."""
        return hexapod_reward(forward_mickeys, lateral_mickeys, self.reward_scale, self.lateral_penalty)

    def render(self) -> np.ndarray | None:
        """Return an RGB top view (legs, which feet are down, the floor moving past)."""
        if self.render_mode != "rgb_array":
            return None
        from sb3_traces.envs.hexapod.render import render_top_view

        return render_top_view(self.joints, self.body_position_mm, self.params)

"""The MuJoCo hexapod as gymnasium environments ``HexapodPhysics-v0`` and ``HexapodPhysicsContinuous-v0``.

The same task as ``Hexapod-v0``, on a rigid-body robot (``robot.PhysicsHexapod``): the same four
actions, the same reflexes (``hexapod.reflexes.reflex_targets``), the same 0.36 s control period,
the same 1,024 boxes (``hexapod.encoding.encode_box``) and the same reward
(``hexapod.env.hexapod_reward``: forward minus lateral mickeys), all imported from the kinematic
model. What differs is what the boxes hide.

**What the controller knows.** The paper's PC drove hobby servos, which report nothing back, so
its state was what it had commanded. Here the box encodes each tripod's *commanded* position (the
board's speed-limited ramp toward the reflexes' targets, what a Maestro's Get Position returns)
and the two trigger bits, exactly the quantities ``HexapodSerial-v0`` encodes. The reflexes read
the same commanded positions. Where the legs really are (each lags its command by its load), how
the body moves and tilts, which feet carry it, slip and the mouse's drag are physics the boxes do
not show.

``HexapodPhysicsContinuous-v0`` (``continuous_observation=True``) gives the full proprioception
instead, a float32 ``Box(33)``: the 12 servo angles (radians), their 12 velocities (rad/s, divided
by ``VELOCITY_SCALE``), the world's vertical in the body frame (3: the body's tilt), the 4
commanded tripod positions and the 2 trigger bits; for SB3's PPO/DQN.

A continuing task; the registered ``TimeLimit`` of 1,000 steps is for reporting, as for
``Hexapod-v0`` (``max_episode_steps=-1`` drops it). ``info`` carries the mouse's
``forward_mickeys`` and ``lateral_mickeys``, the cradle point's true ``forward_mm`` and
``lateral_mm``, and ``dropout_frames`` (pulse frames of the period with the mouse off the floor).
``render_mode="rgb_array"`` renders a following camera through ``mujoco.Renderer`` (off-screen:
with no display, the package sets ``MUJOCO_GL=egl`` before MuJoCo is imported, unless it is set).
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from sb3_traces.envs.hexapod.constants import CONTROL_PERIOD_S, N_ACTIONS, N_BOXES
from sb3_traces.envs.hexapod.encoding import encode_box
from sb3_traces.envs.hexapod.env import RESET_ALPHA_JITTER, hexapod_reward
from sb3_traces.envs.hexapod.reflexes import action_triggers, reflex_targets
from sb3_traces.envs.hexapod_physics.robot import PhysicsHexapod

#: joint velocities in the Box observation are divided by this (rad/s; a servo's no-load speed ~5)
VELOCITY_SCALE = 5.0
OBSERVATION_SIZE = 12 + 12 + 3 + 4 + 2
RENDER_SIZE = (240, 320)  # height, width


def new_renderer(model: mujoco.MjModel) -> mujoco.Renderer:
    """An off-screen ``mujoco.Renderer`` of :data:`RENDER_SIZE`. Under EGL the process has one
    display, which another library (SDL's off-screen video driver, say pygame's) may have
    terminated when it shut down; re-initialising it first is a no-op if it is still up."""
    if os.environ.get("MUJOCO_GL") == "egl":
        from mujoco import egl  # loads PyOpenGL's EGL platform: only under MUJOCO_GL=egl

        if egl.EGL_DISPLAY is not None:
            egl.EGL.eglInitialize(egl.EGL_DISPLAY, None, None)
    return mujoco.Renderer(model, *RENDER_SIZE)


class HexapodPhysicsEnv(gym.Env):
    """The hexapod on MuJoCo (module docstring), with ``Hexapod-v0``'s interface.

    :param continuous_observation: the Box(33) proprioception instead of the box index.
    :param noise_scale: multiplies every noise draw (servo strength, mouse counts; 0: deterministic).
    :param lateral_penalty: weight of ``|lateral_mickeys|`` in the reward.
    :param reward_scale: multiplies the reward (units: mickeys at 1.0).
    :param params: overrides of the model's constants, e.g. ``{"timestep": 0.0025}`` (names and
        reasons in ``hexapod_physics.constants.PARAMETERS``).
    :param render_mode: ``None`` or ``"rgb_array"``.
    """

    #: the kinematic hexapod's declarations (the same task, the same reward scale)
    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1.0 / CONTROL_PERIOD_S), "discount": 0.9,
                "relative_temperature": 0.1}

    def __init__(self, continuous_observation: bool = False, noise_scale: float = 1.0, lateral_penalty: float = 1.0,
                 reward_scale: float = 1.0, params: dict[str, float] | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if not np.isfinite(lateral_penalty) or lateral_penalty < 0.0:
            raise ValueError(f"lateral_penalty must be finite and >= 0, got {lateral_penalty}")
        if not np.isfinite(reward_scale) or reward_scale <= 0.0:
            raise ValueError(f"reward_scale must be finite and > 0, got {reward_scale}")
        self.robot = PhysicsHexapod(params, noise_scale)
        self.continuous_observation = bool(continuous_observation)
        self.lateral_penalty, self.reward_scale = float(lateral_penalty), float(reward_scale)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(N_ACTIONS)
        if self.continuous_observation:
            self.observation_space = spaces.Box(-np.inf, np.inf, (OBSERVATION_SIZE,), dtype=np.float32)
        else:
            self.observation_space = spaces.Discrete(N_BOXES)
        self.triggers = (False, False)
        self._renderer = None

    @property
    def params(self) -> dict[str, float]:
        return self.robot.params

    @property
    def joints(self) -> np.ndarray:
        """The commanded tripod positions ``[alpha_A, beta_A, alpha_B, beta_B]`` (what the boxes encode)."""
        return self.robot.commanded

    def _observation(self) -> int | np.ndarray:
        if self.continuous_observation:
            robot = self.robot
            return np.concatenate([robot.joint_angles, robot.joint_velocities / VELOCITY_SCALE, robot.up_in_body,
                                   robot.commanded, np.asarray(self.triggers, float)]).astype(np.float32)
        return int(encode_box(self.robot.commanded, self.triggers[0], self.triggers[1]))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Stand on all six feet, tripod alphas jittered by +-0.05 (as ``Hexapod-v0``), settled."""
        super().reset(seed=seed)
        alphas = self.np_random.uniform(-RESET_ALPHA_JITTER, RESET_ALPHA_JITTER, 2)
        self.robot.reset(self.np_random, (float(alphas[0]), float(alphas[1])))
        self.triggers = (False, False)
        return self._observation(), {}

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"HexapodPhysics action must be 0, 1, 2 or 3, got {action!r}")
        action = int(action)
        targets = reflex_targets(self.robot.commanded, action, self.robot.reflex_params)
        result = self.robot.step(targets, self.np_random)
        self.triggers = action_triggers(action)
        reward = hexapod_reward(result.forward_mickeys, result.lateral_mickeys, self.reward_scale,
                                self.lateral_penalty)
        info = {"forward_mickeys": result.forward_mickeys, "lateral_mickeys": result.lateral_mickeys,
                "forward_mm": result.forward_mm, "lateral_mm": result.lateral_mm,
                "dropout_frames": result.dropout_frames}
        return self._observation(), float(reward), False, False, info

    def render(self) -> np.ndarray | None:
        """An RGB frame from a camera following the body (``mujoco.Renderer``, off-screen)."""
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = new_renderer(self.robot.model)
        self._renderer.update_scene(self.robot.data, camera="follow")
        return self._renderer.render().copy()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()

"""The MuJoCo hexapod behind its servo board and its dragged mouse: one control period at a time.

:class:`PhysicsHexapod` plays the board, the servos and the mouse; it takes tripod targets
``[alpha_A, beta_A, alpha_B, beta_B]`` (normalised, as the kinematic model's reflexes give them)
and returns what the mouse saw. What happens in one control period, pulse frame by pulse frame
(20 ms, ``constants.PARAMETERS["pulse_frame"]``):

1. **The board** moves each tripod's *commanded* position toward its target at its speed limit
   (the kinematic model's noise-free ``servos.servo_step`` over one frame, the ramp a Maestro's
   speed setting makes). This commanded position is all the controller knows (hobby servos give
   no position feedback), so it is what the observation encodes.
2. **The servos**: each of the 12 position actuators is set to its leg's commanded angle, unless
   the joint is within the dead band of it, then to where the joint is (no drive that frame). How
   far each servo lags, under the load its leg carries, is left to the physics (torque limit,
   torque-speed line, armature: ``model``); each servo's strength is scaled once per period by
   ``1 + servo_strength_sd * n`` (supply voltage, load).
3. **The mouse** reads the floor-plane motion of the cradle point behind the body in the body's
   frame (forward along the body's heading, lateral positive to the right), only in frames in
   which the cradle point is within ``cradle_travel`` of the floor; in the others its ball is off
   the floor and the motion is lost (a dropout, counted per frame). It drags on the cradle point
   with ``mouse_drag`` newtons against its motion. At the end of the period the counts
   (motion x ``counts_per_mm`` + ``mouse_sd_counts * n`` per axis) are quantised keeping the
   sub-count remainder, as the kinematic model's mouse does (``mechanics.whole_counts``).

Randomness comes only from the generator given to :meth:`PhysicsHexapod.step` and
:meth:`PhysicsHexapod.reset` (MuJoCo itself is deterministic), so a seeded run repeats bit for bit
on one machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from sb3_traces.envs.hexapod.constants import N_JOINTS, SERVO_NOISE_SIZE, hexapod_params
from sb3_traces.envs.hexapod.mechanics import whole_counts
from sb3_traces.envs.hexapod.servos import servo_step
from sb3_traces.envs.hexapod_physics.constants import (
    ALPHA_RANGE_DEG,
    BETA_RANGE_DEG,
    LEGS,
    frames_per_period,
    physics_params,
    substeps_per_frame,
)
from sb3_traces.envs.hexapod_physics.model import hexapod_mjcf, leg_name, standing_height

#: seconds the robot stands still at reset so that it settles onto its feet
SETTLE_S = 0.5
#: cradle speed (m/s) below which the mouse's drag fades linearly (keeps the force smooth at rest)
DRAG_SPEED_SCALE = 0.005
_NO_RAMP_NOISE = np.zeros(SERVO_NOISE_SIZE)


@dataclass
class PeriodResult:
    """What one control period did: the mouse's counts, the cradle point's true motion (mm, body
    frame), and the pulse frames in which the mouse's ball was off the floor."""

    forward_mickeys: int
    lateral_mickeys: int
    forward_mm: float
    lateral_mm: float
    dropout_frames: int


class PhysicsHexapod:
    """The board + servos + robot + mouse (module docstring).

    :param params: overrides of ``constants.PARAMETERS`` (raises ``ValueError`` on a bad one).
    :param noise_scale: multiplies every noise draw (0: a deterministic robot).
    """

    def __init__(self, params: dict[str, float] | None = None, noise_scale: float = 1.0) -> None:
        if not math.isfinite(noise_scale) or noise_scale < 0.0:
            raise ValueError(f"noise_scale must be finite and >= 0, got {noise_scale}")
        self.params = physics_params(**(params or {}))
        self.noise_scale = float(noise_scale)
        self.model = mujoco.MjModel.from_xml_string(hexapod_mjcf(self.params))
        self.data = mujoco.MjData(self.model)
        p = self.params
        self.frames = frames_per_period(p)
        self.substeps = substeps_per_frame(p)
        # the board's ramp over one pulse frame: the kinematic model's servo motion at the board's speeds
        self.ramp_params = hexapod_params(control_period=p["pulse_frame"], alpha_speed=p["alpha_speed"],
                                          beta_speed=p["beta_speed"], lifted_beta=p["lifted_beta"])
        #: the reflexes' parameters (the kinematic model's array; only ``lifted_beta`` is read)
        self.reflex_params = hexapod_params(lifted_beta=p["lifted_beta"])
        joints = [f"{leg_name(k)}_{j}" for k in range(len(LEGS)) for j in ("alpha", "beta")]
        self.qpos_index = np.array([self.model.joint(name).qposadr[0] for name in joints])
        self.qvel_index = np.array([self.model.joint(name).dofadr[0] for name in joints])
        tripod_offset = {"A": 0, "B": 2}
        #: actuator k follows commanded joint command_index[k], scaled to radians
        self.command_index = np.array([tripod_offset[t] + j for t, _, _ in LEGS for j in (0, 1)])
        self.command_scale = np.tile([math.radians(ALPHA_RANGE_DEG), math.radians(BETA_RANGE_DEG)], len(LEGS))
        self.dead_band = math.radians(p["dead_band_deg"])
        self.kp = p["stall_torque"] / math.radians(p["proportional_band_deg"])
        self.torso = self.model.body("torso").id
        self.cradle = self.model.site("cradle").id
        self.commanded = np.zeros(N_JOINTS)
        self.residual = np.zeros(2)
        self._cradle_before = np.zeros(3)
        self._cradle_velocity = np.zeros(2)

    # -- state -------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator, alphas: tuple[float, float] = (0.0, 0.0)) -> None:
        """Stand the robot on its six feet with tripod alphas ``alphas`` (normalised), beta 0,
        and let it settle for ``SETTLE_S``; the mouse's remainder is cleared."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[2] = standing_height(self.params) + 0.002
        self.commanded = np.array([alphas[0], 0.0, alphas[1], 0.0])
        self.data.qpos[self.qpos_index] = self._command_angles()
        self._set_strength(np.ones(len(self.command_index)))
        mujoco.mj_forward(self.model, self.data)
        self._cradle_before = self.data.site_xpos[self.cradle].copy()
        self._cradle_velocity[:] = 0.0
        for _ in range(round(SETTLE_S / self.params["pulse_frame"])):
            self._frame(self.commanded)
        self.residual = np.zeros(2)

    def _command_angles(self) -> np.ndarray:
        return self.commanded[self.command_index] * self.command_scale

    def _set_strength(self, factors: np.ndarray) -> None:
        """Each servo's torque limit and gain times ``factors`` (its supply voltage, relative)."""
        torque = self.params["stall_torque"] * factors
        self.model.actuator_forcerange[:, 0] = -torque
        self.model.actuator_forcerange[:, 1] = torque
        self.model.actuator_gainprm[:, 0] = self.kp * factors
        self.model.actuator_biasprm[:, 1] = -self.kp * factors

    @property
    def joint_angles(self) -> np.ndarray:
        """The 12 servo angles (radians), leg by leg ``(alpha, beta)`` in ``constants.LEGS`` order."""
        return self.data.qpos[self.qpos_index].copy()

    @property
    def joint_velocities(self) -> np.ndarray:
        return self.data.qvel[self.qvel_index].copy()

    @property
    def up_in_body(self) -> np.ndarray:
        """The world's vertical in the body frame (``[0, 0, 1]`` when level): the body's tilt."""
        return self.data.xmat[self.torso].reshape(3, 3)[2].copy()

    # -- one pulse frame, one period -----------------------------------------------------------
    def _frame(self, targets: np.ndarray) -> tuple[np.ndarray, bool]:
        """One pulse frame; returns the cradle point's floor motion (m, world) and whether the
        mouse's ball was on the floor."""
        self.commanded = servo_step(self.commanded, targets, _NO_RAMP_NOISE, self.ramp_params)
        control = self._command_angles()
        angles = self.data.qpos[self.qpos_index]
        within = np.abs(control - angles) <= self.dead_band
        control[within] = angles[within]
        self.data.ctrl[:] = control
        cradle = self.data.site_xpos[self.cradle]
        on_floor = cradle[2] <= self.params["cradle_travel"]
        applied = self.data.xfrc_applied[self.torso]
        applied[:] = 0.0
        if on_floor and self.params["mouse_drag"] > 0.0:
            vx, vy = self._cradle_velocity
            scale = -self.params["mouse_drag"] / max(math.hypot(vx, vy), DRAG_SPEED_SCALE)
            fx, fy = scale * vx, scale * vy
            rx, ry, rz = cradle - self.data.xipos[self.torso]
            applied[0], applied[1] = fx, fy  # a horizontal force at the cradle point: r x F
            applied[3], applied[4], applied[5] = -rz * fy, rz * fx, rx * fy - ry * fx
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        after = self.data.site_xpos[self.cradle].copy()
        motion = after[:2] - self._cradle_before[:2]
        self._cradle_before = after
        self._cradle_velocity = motion / self.params["pulse_frame"]
        return motion, bool(on_floor and after[2] <= self.params["cradle_travel"])

    def heading(self) -> tuple[float, float]:
        """The body's forward direction in the floor plane (a unit vector; its right is ``(y, -x)``)."""
        matrix = self.data.xmat[self.torso]  # row-major 3 x 3: the body's x axis is column 0
        x, y = matrix[0], matrix[3]
        norm = max(math.hypot(x, y), 1e-12)
        return x / norm, y / norm

    def draw_strength(self, rng: np.random.Generator) -> None:
        """Scale each servo's torque and gain by ``1 + servo_strength_sd * n`` (once a period)."""
        self._set_strength(np.maximum(0.0, 1.0 + self.noise_scale * self.params["servo_strength_sd"]
                                      * rng.standard_normal(len(self.command_index))))

    def run_frames(self, targets: np.ndarray, frames: int) -> tuple[np.ndarray, np.ndarray, int]:
        """``frames`` pulse frames toward ``targets``: the cradle point's motion the mouse saw and
        its true motion (m, body frame: forward, right), and the frames with the ball off the floor."""
        seen = np.zeros(2)
        true = np.zeros(2)
        dropouts = 0
        for _ in range(frames):
            motion, on_floor = self._frame(targets)
            hx, hy = self.heading()
            ahead, right = motion[0] * hx + motion[1] * hy, motion[0] * hy - motion[1] * hx
            true += (ahead, right)
            if on_floor:
                seen += (ahead, right)
            else:
                dropouts += 1
        return seen, true, dropouts

    def count(self, seen: np.ndarray, noise_counts: np.ndarray) -> tuple[int, int]:
        """The mouse's whole counts for the motion ``seen`` (m) plus ``noise_counts``, keeping the remainder."""
        counts = self.residual + 1e3 * seen * self.params["counts_per_mm"] + noise_counts
        forward_mickeys, self.residual[0] = whole_counts(counts[0])
        lateral_mickeys, self.residual[1] = whole_counts(counts[1])
        return int(forward_mickeys), int(lateral_mickeys)

    def step(self, targets: np.ndarray, rng: np.random.Generator) -> PeriodResult:
        """One control period toward the tripod ``targets`` (module docstring)."""
        self.draw_strength(rng)
        mouse_noise = self.noise_scale * self.params["mouse_sd_counts"] * rng.standard_normal(2)
        seen, true, dropouts = self.run_frames(targets, self.frames)
        forward_mickeys, lateral_mickeys = self.count(seen, mouse_noise)
        return PeriodResult(forward_mickeys, lateral_mickeys, 1e3 * true[0], 1e3 * true[1], dropouts)

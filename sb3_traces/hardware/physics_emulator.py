"""The emulated servo board and mouse with the MuJoCo hexapod behind them (``emulator --physics``).

:class:`PhysicsEmulator` is :class:`~sb3_traces.hardware.emulator.HexapodEmulator` (the same
protocols, error register, watchdog, counters and PS/2 stream) whose robot is
``envs.hexapod_physics.robot.PhysicsHexapod`` instead of the kinematic simulator: the commanded
pulses become tripod targets, the board ramps its commands at its speed limits (so Get Position
reports the ramped command, as a Maestro with speed limits does), and the servos, the body and
the dragged mouse are simulated in whole 20 ms pulse frames as emulated time passes (a remainder
waits for the next advance). Each servo's strength is redrawn once per control period of frames;
the mouse's count noise of a stretch of ``dt`` seconds is the one-period noise scaled by
``sqrt(dt / period)``, as in the kinematic emulator.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_traces.envs.hexapod_physics.robot import PhysicsHexapod
from sb3_traces.hardware import ps2
from sb3_traces.hardware.emulator import HexapodEmulator


class PhysicsEmulator(HexapodEmulator):
    """The board of :class:`HexapodEmulator` on the MuJoCo robot (module docstring).

    :param physics_params: overrides of ``envs.hexapod_physics.constants.PARAMETERS``
    :param kwargs: everything else as :class:`HexapodEmulator` (its ``params`` still set the
        host-side constants it shares, e.g. the reflexes' ``lifted_beta``)
    """

    def __init__(self, *args: Any, physics_params: dict[str, float] | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.robot = PhysicsHexapod(physics_params, self.noise_scale)
        self.robot.reset(self.rng)
        self.joints = self.robot.commanded.copy()
        self._unsimulated = 0.0  # emulated seconds not yet run (less than one pulse frame)
        self._frames_to_redraw = 0

    def _simulate(self, dt: float, period: float) -> None:
        frame = self.robot.params["pulse_frame"]
        self._unsimulated += dt
        frames = int(self._unsimulated / frame + 1e-9)
        if frames == 0:
            return
        self._unsimulated -= frames * frame
        pulses = self._servo_pulses()
        current = self.calibration.pulses(self.joints)
        targets = self.calibration.joints(np.where(pulses == 0, current, pulses))  # limp servos hold
        stretch = math.sqrt(frames * frame / period)
        seen, true = np.zeros(2), np.zeros(2)
        while frames > 0:
            if self._frames_to_redraw == 0:
                self.robot.draw_strength(self.rng)
                self._frames_to_redraw = self.robot.frames
            chunk = min(frames, self._frames_to_redraw)
            chunk_seen, chunk_true, _ = self.robot.run_frames(targets, chunk)
            seen += chunk_seen
            true += chunk_true
            frames -= chunk
            self._frames_to_redraw -= chunk
        noise = self.noise_scale * self.robot.params["mouse_sd_counts"] * stretch * self.rng.standard_normal(2)
        forward, lateral = self.robot.count(seen, noise)
        self.joints = self.robot.commanded.copy()
        self.body_mm += 1e3 * true
        self.counters[0] += forward
        self.counters[1] += lateral
        if forward or lateral:
            self._mouse += ps2.encode_motion(lateral, forward)  # PS/2: +X right, +Y forward

"""One simulated hexapod step, composed from the pure parts (reflexes, servos, mechanics).

Signature (numba ``@njit``; a compiled runner can loop over it)::

    hexapod_step(joints: float64[4], action: int, residual: float64[2],
                 servo_noise: float64[8], body_noise: float64[6], params)
        -> (joints_after: float64[4], forward_mm, lateral_mm,
            forward_mickeys: int, lateral_mickeys: int, residual_after: float64[2])

    loaded_hexapod_step(joints, moving: float64[4], action, residual, servo_noise, body_noise, params)
        -> (joints_after, moving_after: float64[4], forward_mm, lateral_mm,
            forward_mickeys, lateral_mickeys, residual_after)

``loaded_hexapod_step`` plays the servos with the load and start-lag refinements
(``servos.loaded_servo_step``; ``moving`` is the servos' state between steps). The observation
after the step is ``encoding.encode_box(joints_after, *action_triggers(action))``.
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_traces.envs.hexapod.mechanics import body_displacement, mouse_counts
from sb3_traces.envs.hexapod.reflexes import reflex_targets
from sb3_traces.envs.hexapod.servos import loaded_servo_step, servo_step


@numba.njit(cache=True)
def hexapod_step(joints, action, residual, servo_noise, body_noise, params):
    """Reflexes pick targets, the servos move for one period, the body and the mouse follow."""
    targets = reflex_targets(joints, action, params)
    joints_after = servo_step(joints, targets, servo_noise, params)
    forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual_after = _body_and_mouse(
        joints, joints_after, residual, body_noise, params
    )
    return joints_after, forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual_after


@numba.njit(cache=True)
def loaded_hexapod_step(joints, moving, action, residual, servo_noise, body_noise, params):
    """:func:`hexapod_step` with the loaded servos (``servos.loaded_servo_step``)."""
    targets = reflex_targets(joints, action, params)
    joints_after, moving_after = loaded_servo_step(joints, targets, moving, servo_noise, params)
    forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual_after = _body_and_mouse(
        joints, joints_after, residual, body_noise, params
    )
    return joints_after, moving_after, forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual_after


@numba.njit(cache=True)
def _body_and_mouse(joints, joints_after, residual, body_noise, params):
    """``(forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual_after)`` of the motion."""
    forward_mm, lateral_mm = body_displacement(joints, joints_after, body_noise, params)
    forward_mickeys, lateral_mickeys, res_f, res_l = mouse_counts(
        forward_mm, lateral_mm, residual[0], residual[1], body_noise, params
    )
    residual_after = np.empty(2)
    residual_after[0] = res_f
    residual_after[1] = res_l
    return forward_mm, lateral_mm, forward_mickeys, lateral_mickeys, residual_after

"""Servo motion over one control period: joints move toward their targets at a limited speed.

A hobby servo runs at (roughly) constant speed toward its commanded position and stops there.
Over one period of ``params[P_CONTROL_PERIOD]`` seconds a joint covers at most
``speed * period * (1 + servo_speed_sd * n)`` normalised units (n standard normal: battery sag
and load), then settles with a small position error ``servo_position_sd * n'`` (dead band and
backlash). Positions are clipped to the joint limits. In the hardware emulator this stands in for
the real servos; on the robot the servos themselves do it.

Two labelled refinements (``constants.PARAMETERS``: ``stance_speed``, ``start_lag``; the
loaded-servos variant ``constants.LOADED_SERVOS``), off by default, are played by
:func:`loaded_servo_step`: an alpha servo whose tripod pushes the body (feet down, not lifting)
runs at ``stance_speed`` of its free speed, and a servo that starts from rest or reverses loses
``start_lag`` seconds of the period (one still turning the same way does not). Which servos are
still turning (``moving``: the sign of the last period's travel if it ended short of its target,
else 0) is carried from step to step and is not in the observation.

Signatures (numba ``@njit``)::

    servo_step(joints: float64[4], targets: float64[4], noise: float64[8], params) -> float64[4]
    loaded_servo_step(joints, targets, moving: float64[4], noise, params)
        -> (joints_after: float64[4], moving_after: float64[4])

``noise[0:4]`` scale each joint's travel, ``noise[4:8]`` its settle error (standard normals,
``constants.SERVO_NOISE_SIZE``). With the refinements at their defaults both give the same joints,
bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_traces.envs.hexapod.constants import (
    ALPHA_MAX,
    ALPHA_MIN,
    BETA_MAX,
    BETA_MIN,
    N_JOINTS,
    P_ALPHA_SPEED,
    P_BETA_SPEED,
    P_CONTACT_BETA,
    P_CONTROL_PERIOD,
    P_SERVO_POSITION_SD,
    P_SERVO_SPEED_SD,
    P_STANCE_SPEED,
    P_START_LAG,
)


@numba.njit(cache=True)
def servo_step(joints, targets, noise, params):
    """Return the joint positions after one control period (see the module docstring)."""
    return _move(joints, targets, noise, params, np.ones(N_JOINTS))[0]


@numba.njit(cache=True)
def loaded_servo_step(joints, targets, moving, noise, params):
    """:func:`servo_step` with the load and start-lag refinements: ``(joints_after, moving_after)``."""
    period = params[P_CONTROL_PERIOD]
    scale = np.ones(N_JOINTS)
    for j in range(N_JOINTS):
        error = targets[j] - joints[j]
        if error != 0.0 and np.sign(error) != moving[j]:
            scale[j] = 1.0 - params[P_START_LAG] / period  # starts from rest or reverses
    for j in (0, 2):  # alpha of A, of B: pushing the body while the feet are down and stay down
        if joints[j + 1] <= params[P_CONTACT_BETA] and targets[j + 1] <= joints[j + 1]:
            scale[j] *= params[P_STANCE_SPEED]
    return _move(joints, targets, noise, params, scale)


@numba.njit(cache=True)
def _move(joints, targets, noise, params, scale):
    """Each joint toward its target by at most its travel times ``scale[j]``, then the settle
    error and the joint limits; also the sign of the travel of joints that stopped short."""
    period = params[P_CONTROL_PERIOD]
    after = np.empty(N_JOINTS)
    moving = np.zeros(N_JOINTS)
    for j in range(N_JOINTS):
        is_alpha = j % 2 == 0
        speed = params[P_ALPHA_SPEED] if is_alpha else params[P_BETA_SPEED]
        travel = speed * period * max(0.0, 1.0 + params[P_SERVO_SPEED_SD] * noise[j]) * scale[j]
        error = targets[j] - joints[j]
        if abs(error) <= travel:
            position = targets[j]
        else:
            position = joints[j] + np.sign(error) * travel
            moving[j] = np.sign(error)
        position += params[P_SERVO_POSITION_SD] * noise[N_JOINTS + j]
        low = ALPHA_MIN if is_alpha else BETA_MIN
        high = ALPHA_MAX if is_alpha else BETA_MAX
        after[j] = min(max(position, low), high)
    return after, moving

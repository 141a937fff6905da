"""Hexapod model constants, each with the physical reasoning behind it (docs/experiments.md, domain 3).

The robot: six legs, two hobby servos each, alpha (horizontal hip swing) and beta (vertical lift).
The legs move as two tripods: A = left-front, right-middle, left-rear; B = the mirror image.
All joint positions are *normalised*:

- ``alpha`` in [-1, 1]: -1 fully back, +1 fully forward (+-25 degrees of hip swing).
- ``beta`` in [0, 1]: 0 foot down (pressed onto the ground), 1 fully lifted (~30 degrees).

Joint vectors are float64 arrays ``[alpha_A, beta_A, alpha_B, beta_B]`` (indices below).
The hardware layer (``sb3_traces.hardware``) maps these normalised values to servo pulses with
its calibration file; nothing here knows about pulses.

Numeric parameters live in one float64 array (numba-callable, no Python objects); build it with
:func:`hexapod_params` and read entries by the ``P_*`` indices.
"""

from __future__ import annotations

import numpy as np

from sb3_traces.envs import time_limits

# --- joint vector layout ------------------------------------------------------------------------
ALPHA_A, BETA_A, ALPHA_B, BETA_B = 0, 1, 2, 3
N_JOINTS = 4

# --- joint limits (normalised) ------------------------------------------------------------------
ALPHA_MIN, ALPHA_MAX = -1.0, 1.0
BETA_MIN, BETA_MAX = 0.0, 1.0

# --- actions (docs/experiments.md): which tripods the action triggers ----------------------------------
TRIGGER_BOTH, TRIGGER_A, TRIGGER_B, TRIGGER_NEITHER = 0, 1, 2, 3
N_ACTIONS = 4

#: Nominal control period: the paper's robot took about 5000 steps in 30 minutes, ~0.36 s a step.
CONTROL_PERIOD_S = 0.36

#: Default TimeLimit for reporting: 1000 steps = 10 of the paper's 100-step performance windows
#: (about 6 minutes of robot time); the task itself is continuing.
MAX_EPISODE_STEPS = time_limits.HEXAPOD

# --- observation boxes (docs/experiments.md: 4 ranges per continuous variable, 2 trigger flags) ------
#: Inner edges of the 4 alpha ranges: back / back-of-centre / front-of-centre / front. A stroke's
#: mid-point (alpha ~ 0) falls on the middle edge, so each mid-stroke phase splits into two boxes.
ALPHA_EDGES = np.array([-0.5, 0.0, 0.5])
#: Inner edges of the 4 beta ranges: down / low / high / up.
BETA_EDGES = np.array([0.25, 0.5, 0.75])
N_RANGES = 4
N_BOXES = N_RANGES**4 * 2 * 2  # 1024

# --- parameter array layout ---------------------------------------------------------------------
(
    P_CONTROL_PERIOD,
    P_ALPHA_SPEED,
    P_BETA_SPEED,
    P_SERVO_SPEED_SD,
    P_SERVO_POSITION_SD,
    P_LIFTED_BETA,
    P_CONTACT_BETA,
    P_STRIDE_MM,
    P_SLIP_MEAN,
    P_SLIP_SD,
    P_DRIFT,
    P_SWAY_SD_MM,
    P_COUNTS_PER_MM,
    P_MOUSE_SD_COUNTS,
    P_DROPOUT_PROB,
    P_STANCE_SPEED,
    P_START_LAG,
) = range(17)
N_PARAMS = 17

#: Default value and physical reasoning for every parameter (name -> (index, value, reason)).
PARAMETERS: dict[str, tuple[int, float, str]] = {
    "control_period": (
        P_CONTROL_PERIOD,
        CONTROL_PERIOD_S,
        "seconds per action; the paper's ~0.36 s (5000 steps in ~30 minutes).",
    ),
    "alpha_speed": (
        P_ALPHA_SPEED,
        1.0 / CONTROL_PERIOD_S,
        "normalised units/s = ~70 deg/s: a loaded hobby servo (0.2 s/60 deg unloaded) under the "
        "board's speed limit; a full back-to-front swing (2 units) takes about two periods.",
    ),
    "beta_speed": (
        P_BETA_SPEED,
        0.6 / CONTROL_PERIOD_S,
        "normalised units/s = ~50 deg/s: the lift servo carries the leg's weight, so a full lift "
        "or drop takes two periods and a half-way position is often observed.",
    ),
    "servo_speed_sd": (
        P_SERVO_SPEED_SD,
        0.10,
        "relative sd of a servo's travel in one period (battery sag, load, friction).",
    ),
    "servo_position_sd": (
        P_SERVO_POSITION_SD,
        0.02,
        "sd of the settled position (normalised; ~0.5 deg): servo dead band and gear backlash.",
    ),
    "lifted_beta": (
        P_LIFTED_BETA,
        0.5,
        "the reflexes call a group lifted above this beta; below it the group counts as down.",
    ),
    "contact_beta": (
        P_CONTACT_BETA,
        0.15,
        "feet touch the ground below this beta (foot clearance ~4 deg of lift). It is lower than "
        "lifted_beta, so a dropping group starts its backward swing before its feet are down and "
        "part of that stroke is wasted in the air, as on a real robot.",
    ),
    "stride_mm": (
        P_STRIDE_MM,
        25.0,
        "body travel per normalised unit of alpha for a planted foot: 60 mm hip-to-foot times "
        "sin(25 deg) ~ 25 mm, so a full stance stroke moves the body ~50 mm (linearised).",
    ),
    "slip_mean": (
        P_SLIP_MEAN,
        0.10,
        "mean fraction of a stance stroke lost to foot slip on a smooth floor.",
    ),
    "slip_sd": (P_SLIP_SD, 0.05, "sd of that slip fraction per tripod and step (clipped to [0, 1])."),
    "drift": (
        P_DRIFT,
        0.15,
        "lateral mm per forward mm when one tripod carries the body alone: a tripod has two legs "
        "on one side, so its push yaws the body (A to the right, +; B to the left, -).",
    ),
    "sway_sd_mm": (
        P_SWAY_SD_MM,
        0.5,
        "sd of random lateral body sway (mm) in a step with any foot on the ground.",
    ),
    "counts_per_mm": (
        P_COUNTS_PER_MM,
        200.0 / 25.4,
        "mouse resolution: a 1990s ball mouse, 200 counts per inch.",
    ),
    "mouse_sd_counts": (
        P_MOUSE_SD_COUNTS,
        1.0,
        "sd of the mouse's count error per axis and step (ball skid while dragged).",
    ),
    "dropout_prob": (
        P_DROPOUT_PROB,
        0.02,
        "probability that the dragged mouse loses contact for a step and reports no motion.",
    ),
    "stance_speed": (
        P_STANCE_SPEED,
        1.0,
        "share of its free speed an alpha servo keeps while its tripod pushes the body (stance "
        "stroke, feet down): a hobby servo's speed falls about linearly with load torque. 1 (the "
        "default) ignores the load; the loaded-servos variant (LOADED_SERVOS) uses 0.75, a push of "
        "about a quarter of the servo's stall torque.",
    ),
    "start_lag": (
        P_START_LAG,
        0.0,
        "seconds of a period a servo loses when it starts from rest or reverses (the next 20 ms "
        "pulse frame, motor spin-up, gear backlash); a servo still turning the same way keeps its "
        "speed. 0 (the default) responds at once; the loaded-servos variant uses 0.05 s. Which "
        "servos are still turning is state the boxes do not show.",
    ),
}

#: The labelled "loaded servos" refinement (not the default): ``gym.make("Hexapod-v0",
#: params=LOADED_SERVOS)``. Values from the reasoning in ``PARAMETERS``, fixed before any run.
LOADED_SERVOS = {"stance_speed": 0.75, "start_lag": 0.05}

#: Noise draws per step: servo travel (4 normals), servo settle (4 normals).
SERVO_NOISE_SIZE = 8
#: Body draws per step: slip A, slip B, sway (normals); mouse forward, lateral (normals);
#: dropout (one uniform in [0, 1), the last entry).
BODY_NOISE_SIZE = 6
NOISE_SIZE = SERVO_NOISE_SIZE + BODY_NOISE_SIZE


def hexapod_params(**overrides: float) -> np.ndarray:
    """Return the float64 parameter array, defaults from :data:`PARAMETERS` with ``overrides``.

    :param overrides: parameter name -> value, e.g. ``hexapod_params(dropout_prob=0.0)``.
    :raises ValueError: on an unknown name (the message lists the valid ones) or a bad value.
    """
    params = np.empty(N_PARAMS)
    for index, value, _ in PARAMETERS.values():
        params[index] = value
    for name, value in overrides.items():
        if name not in PARAMETERS:
            raise ValueError(
                f"Unknown hexapod parameter {name!r}; valid names: {', '.join(PARAMETERS)}"
            )
        value = float(value)
        if not np.isfinite(value) or value < 0.0:
            raise ValueError(f"Hexapod parameter {name!r} must be finite and >= 0, got {value}")
        params[PARAMETERS[name][0]] = value
    if params[P_CONTROL_PERIOD] <= 0.0:
        raise ValueError("Hexapod parameter 'control_period' must be > 0 seconds")
    if not 0.0 < params[P_STANCE_SPEED] <= 1.0:
        raise ValueError("Hexapod parameter 'stance_speed' is a share of the free speed; give a value in (0, 1]")
    if not params[P_START_LAG] < params[P_CONTROL_PERIOD]:
        raise ValueError("Hexapod parameter 'start_lag' must be shorter than 'control_period'")
    for name in ("dropout_prob", "slip_mean"):
        if params[PARAMETERS[name][0]] > 1.0:
            raise ValueError(f"Hexapod parameter {name!r} is a fraction; give a value in [0, 1]")
    if not params[P_CONTACT_BETA] < params[P_LIFTED_BETA]:
        raise ValueError("Hexapod parameter 'contact_beta' must be below 'lifted_beta'")
    return params


def draw_noise(rng: np.random.Generator, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Draw one step's noise from ``rng`` (an env's ``self.np_random``).

    :param rng: the generator to draw from.
    :param scale: multiplies every normal draw; ``0.0`` gives a noise-free robot (the uniform is
        then set to 1.0 so no mouse dropout happens either).
    :return: ``(servo_noise, body_noise)`` of sizes :data:`SERVO_NOISE_SIZE`, :data:`BODY_NOISE_SIZE`.
    """
    servo_noise = scale * rng.standard_normal(SERVO_NOISE_SIZE)
    body_noise = np.empty(BODY_NOISE_SIZE)
    body_noise[:-1] = scale * rng.standard_normal(BODY_NOISE_SIZE - 1)
    body_noise[-1] = rng.random() if scale > 0.0 else 1.0
    return servo_noise, body_noise

"""Pole-and-cart dynamics as pure compiled functions (docs/experiments.md, "Noisy pole-and-cart").

Physics: Barto, Sutton & Anderson 1983 as in Sutton's pole.c, with exactly gymnasium CartPole's
equations, constants and operation order (Euler, tau = 0.02 s), so at zero noise a step matches
``gymnasium.envs.classic_control.CartPoleEnv.step`` bit for bit. Failure: ``|x| > 2.4`` m or
``|theta| > 12`` degrees (gymnasium's ``12 * 2 * pi / 360``).

Noise (``noise_model``, level ``sigma`` as a fraction, e.g. 0.03 for 3 %), white Gaussian:

- model 1, proportional: variable ``v`` gets ``sigma * |v| * n``;
- model 2, normalised: ``v`` gets ``sigma * sd(v) * n``, ``sd(v)`` from ``state_sd.STATE_SD``.

It is applied to the true state after a physics step when ``disturbance`` is on (the scale
taken from the freshly integrated state; failure is then judged on the disturbed state), and to
what the agent observes when ``sensor_noise`` is on (:func:`cartpole_observe`; the true state is
untouched).

Readings of the disturbance (the paper says only "white noise perturbation applied to each state
variable ... proportional to the current absolute value" and "noise and disturbance"; see
``docs/experiments.md``). The literal one is the default; the others are labelled alternatives:

- ``disturbance_interval = k``: the disturbance acts on every k-th step of a trial only (steps k,
  2k, ... since the reset; k = 1, every step, is the literal reading). The draws are the same
  whatever k (common random numbers): the steps in between draw their 4 disturbance normals and
  leave them unused.
- ``disturbance_target = "increment"`` (model 1 only): the perturbation is proportional to each
  variable's change in this step, not to its value: ``v' = v + dv + sigma |dv| n`` with ``dv`` the
  Euler step's change (noise in the integrated rates); ``"state"`` (default) is ``sigma |v'| n``.

All settings travel in one float64 parameter array (numba-callable); build it with
:func:`cartpole_params`, read it by the ``P_*`` indices. It also carries one counter,
``P_TRIAL_STEP``, the steps since the last reset, which the disturbance interval reads: the
stateful callers (the gymnasium env, the runner's reset and step) keep it with
:func:`cartpole_start_trial` and :func:`cartpole_next_step_disturbed`; the pure functions below
take the step's ``disturb`` flag as an argument and never write it.

Signatures (numba ``@njit``)::

    cartpole_physics(state: float64[4], action: int, params) -> float64[4]
    cartpole_failed(state: float64[4], params) -> bool
    noise_scales(state: float64[4], params) -> float64[4]
    cartpole_step(state: float64[4], action: int, params, noise: float64[4], disturb=True)
        -> (next_state: float64[4], failed: bool)
    cartpole_observe(state: float64[4], params, noise: float64[4]) -> float64[4]

and the same without allocation, writing into ``out`` (a float64[4], ``state`` itself allowed), for
compiled loops (the runner's 50-million-step runs; an allocation costs as much as the physics);
these are compiled without reference counting (``_nrt=False``, see ``common/traces.py``)::

    cartpole_physics_into(state, action, params, out) -> None
    cartpole_step_into(state, action, params, noise, out, disturb) -> failed: bool
    cartpole_observe_into(state, params, noise, out) -> None
    noise_scale(value: float, i: int, params) -> float
    cartpole_draws_noise(params) -> bool
    cartpole_start_trial(params) -> None            # the counter to 0 (a reset)
    cartpole_next_step_disturbed(params) -> bool    # counts a step; whether the interval falls on it

``noise`` holds 4 standard normal draws (one per state variable) for that use.
"""

from __future__ import annotations

import math
import operator

import numba
import numpy as np

from sb3_traces.envs.cartpole.state_sd import STATE_SD

# --- parameter array layout ---------------------------------------------------------------------
(
    P_GRAVITY,
    P_MASSCART,
    P_MASSPOLE,
    P_LENGTH,
    P_FORCE_MAG,
    P_TAU,
    P_X_THRESHOLD,
    P_THETA_THRESHOLD,
    P_NOISE_MODEL,
    P_NOISE_LEVEL,
    P_DISTURBANCE,
    P_SENSOR_NOISE,
    P_DISTURBANCE_INTERVAL,
    P_DISTURBANCE_TARGET,
    P_TRIAL_STEP,  # a counter, not a setting: steps since the last reset
    P_SD,  # 4 entries: sd of x, x_dot, theta, theta_dot for model 2
) = range(16)
N_PARAMS = P_SD + 4

# gymnasium CartPoleEnv's constants (= pole.c's)
GRAVITY = 9.8
MASSCART = 1.0
MASSPOLE = 0.1
LENGTH = 0.5  # half the pole's length
FORCE_MAG = 10.0
TAU = 0.02
X_THRESHOLD = 2.4
THETA_THRESHOLD = 12 * 2 * math.pi / 360

NOISE_MODELS = {"proportional": 1, "normalised": 2}
#: what the disturbance is proportional to: the new value (the literal reading) or this step's change
STATE_TARGET, INCREMENT_TARGET = 0, 1
DISTURBANCE_TARGETS = {"state": STATE_TARGET, "increment": INCREMENT_TARGET}
#: standard normals a noisy step draws: 4 for the disturbance, then 4 for the sensor
NOISE_DRAWS_PER_STEP = 8
#: Largest noise level the paper studies (8 %); larger levels are refused as a likely unit error.
MAX_NOISE_LEVEL = 1.0


def cartpole_params(
    noise_model: str = "proportional",
    noise_level: float = 0.0,
    disturbance: bool = True,
    sensor_noise: bool = True,
    state_sd: np.ndarray | None = None,
    disturbance_interval: int = 1,
    disturbance_target: str = "state",
) -> np.ndarray:
    """Return the parameter array for :func:`cartpole_step` / :func:`cartpole_observe`.

    :param noise_model: ``"proportional"`` (model 1) or ``"normalised"`` (model 2).
    :param noise_level: sigma as a fraction (the paper: 0.0 to 0.08 in steps of 0.01).
    :param disturbance: perturb the true state (every ``disturbance_interval``-th step).
    :param sensor_noise: perturb the observation.
    :param state_sd: model 2's sd per variable; default ``state_sd.STATE_SD``.
    :param disturbance_interval: k >= 1: the disturbance acts on steps k, 2k, ... of a trial (1: every step).
    :param disturbance_target: ``"state"`` (scale ``sigma |v|`` of the new value) or ``"increment"``
        (scale ``sigma |dv|`` of this step's change; model 1 only).
    :raises ValueError: on an unknown model, target or a level outside [0, 1], an interval below 1.
    """
    if noise_model not in NOISE_MODELS:
        raise ValueError(
            f"noise_model must be 'proportional' (model 1) or 'normalised' (model 2), got {noise_model!r}"
        )
    noise_level = float(noise_level)
    if not 0.0 <= noise_level <= MAX_NOISE_LEVEL:
        raise ValueError(
            f"noise_level is a fraction (0.03 means 3 %), must be in [0, 1]; got {noise_level}"
        )
    try:
        interval = operator.index(disturbance_interval)  # an int or a numpy integer
    except TypeError:
        interval = 0
    if isinstance(disturbance_interval, bool) or interval < 1:
        raise ValueError(
            f"disturbance_interval is a whole number of steps >= 1 (1: every step), got {disturbance_interval!r}"
        )
    if disturbance_target not in DISTURBANCE_TARGETS:
        raise ValueError(f"disturbance_target must be 'state' or 'increment', got {disturbance_target!r}")
    if disturbance_target == "increment" and noise_model != "proportional":
        raise ValueError(
            "disturbance_target='increment' scales the perturbation by |change| (model 1's reading); "
            "use noise_model='proportional' with it, or disturbance_target='state'"
        )
    sd = STATE_SD if state_sd is None else np.asarray(state_sd, dtype=np.float64)
    if sd.shape != (4,) or not np.all(np.isfinite(sd)) or np.any(sd < 0):
        raise ValueError(f"state_sd must be 4 finite non-negative numbers, got {state_sd!r}")
    params = np.empty(N_PARAMS)
    params[P_GRAVITY] = GRAVITY
    params[P_MASSCART] = MASSCART
    params[P_MASSPOLE] = MASSPOLE
    params[P_LENGTH] = LENGTH
    params[P_FORCE_MAG] = FORCE_MAG
    params[P_TAU] = TAU
    params[P_X_THRESHOLD] = X_THRESHOLD
    params[P_THETA_THRESHOLD] = THETA_THRESHOLD
    params[P_NOISE_MODEL] = NOISE_MODELS[noise_model]
    params[P_NOISE_LEVEL] = noise_level
    params[P_DISTURBANCE] = 1.0 if disturbance else 0.0
    params[P_SENSOR_NOISE] = 1.0 if sensor_noise else 0.0
    params[P_DISTURBANCE_INTERVAL] = float(interval)
    params[P_DISTURBANCE_TARGET] = DISTURBANCE_TARGETS[disturbance_target]
    params[P_TRIAL_STEP] = 0.0
    params[P_SD : P_SD + 4] = sd
    return params


@numba.njit(cache=True, _nrt=False)
def cartpole_physics_into(state, action, params, out):
    """One noiseless Euler step into ``out`` (no allocation; ``out`` may be ``state``: it is read
    first), gymnasium CartPoleEnv.step's arithmetic in its order."""
    x, x_dot, theta, theta_dot = state[0], state[1], state[2], state[3]
    masspole = params[P_MASSPOLE]
    total_mass = masspole + params[P_MASSCART]
    length = params[P_LENGTH]
    polemass_length = masspole * length
    tau = params[P_TAU]
    force = params[P_FORCE_MAG] if action == 1 else -params[P_FORCE_MAG]
    costheta = math.cos(theta)
    sintheta = math.sin(theta)
    temp = (force + polemass_length * (theta_dot * theta_dot) * sintheta) / total_mass
    thetaacc = (params[P_GRAVITY] * sintheta - costheta * temp) / (
        length * (4.0 / 3.0 - masspole * (costheta * costheta) / total_mass)
    )
    xacc = temp - polemass_length * thetaacc * costheta / total_mass
    out[0] = x + tau * x_dot
    out[1] = x_dot + tau * xacc
    out[2] = theta + tau * theta_dot
    out[3] = theta_dot + tau * thetaacc


@numba.njit(cache=True)
def cartpole_physics(state, action, params):
    """One noiseless Euler step, gymnasium CartPoleEnv.step's arithmetic in its order."""
    next_state = np.empty(4)
    cartpole_physics_into(state, action, params, next_state)
    return next_state


@numba.njit(cache=True, _nrt=False)
def cartpole_failed(state, params):
    """pole.c / gymnasium failure: the cart left the track or the pole passed 12 degrees."""
    x_thr = params[P_X_THRESHOLD]
    theta_thr = params[P_THETA_THRESHOLD]
    return state[0] < -x_thr or state[0] > x_thr or state[2] < -theta_thr or state[2] > theta_thr


@numba.njit(cache=True, _nrt=False)
def cartpole_draws_noise(params):
    """Whether a step draws its 8 normals (and a reset its 4): a level above 0 and either switch on."""
    return params[P_NOISE_LEVEL] != 0.0 and (params[P_DISTURBANCE] != 0.0 or params[P_SENSOR_NOISE] != 0.0)


@numba.njit(cache=True, _nrt=False)
def noise_scale(value, i, params):
    """Noise scale of state variable ``i`` at ``value``: model 1 ``sigma * |v|``, model 2 ``sigma * sd(v)``."""
    return params[P_NOISE_LEVEL] * (abs(value) if params[P_NOISE_MODEL] == 1.0 else params[P_SD + i])


@numba.njit(cache=True)
def noise_scales(state, params):
    """Per-variable noise scale: model 1 ``sigma * |v|``, model 2 ``sigma * sd(v)``."""
    scales = np.empty(4)
    for i in range(4):
        scales[i] = noise_scale(state[i], i, params)
    return scales


@numba.njit(cache=True, _nrt=False)
def cartpole_start_trial(params):
    """A reset: the step counter ``params[P_TRIAL_STEP]`` back to 0."""
    params[P_TRIAL_STEP] = 0.0


@numba.njit(cache=True, _nrt=False)
def cartpole_next_step_disturbed(params):
    """Count one step of the trial; return whether the disturbance interval falls on it (step k,
    2k, ... since the reset). The switch and the level are checked by the step itself."""
    params[P_TRIAL_STEP] += 1.0
    return params[P_TRIAL_STEP] % params[P_DISTURBANCE_INTERVAL] == 0.0


@numba.njit(cache=True, _nrt=False)
def _disturbed(new, old, i, params, draw):
    """Variable ``i`` after the disturbance: scale ``sigma |v'|`` / ``sigma sd(v)`` (target "state")
    or ``sigma |v' - v|`` (target "increment")."""
    if params[P_DISTURBANCE_TARGET] == INCREMENT_TARGET:
        return new + params[P_NOISE_LEVEL] * abs(new - old) * draw
    return new + noise_scale(new, i, params) * draw


@numba.njit(cache=True, _nrt=False)
def cartpole_step_into(state, action, params, noise, out, disturb):
    """:func:`cartpole_step` into ``out`` (no allocation; ``out`` may be ``state``); returns ``failed``."""
    x, x_dot, theta, theta_dot = state[0], state[1], state[2], state[3]
    cartpole_physics_into(state, action, params, out)
    if disturb and params[P_DISTURBANCE] != 0.0 and params[P_NOISE_LEVEL] != 0.0:
        out[0] = _disturbed(out[0], x, 0, params, noise[0])
        out[1] = _disturbed(out[1], x_dot, 1, params, noise[1])
        out[2] = _disturbed(out[2], theta, 2, params, noise[2])
        out[3] = _disturbed(out[3], theta_dot, 3, params, noise[3])
    return cartpole_failed(out, params)


@numba.njit(cache=True)
def cartpole_step(state, action, params, noise, disturb=True):
    """Physics step, then the state disturbance if switched on and ``disturb`` (the interval's
    verdict for this step: :func:`cartpole_next_step_disturbed`); return ``(next_state, failed)``."""
    next_state = np.empty(4)
    failed = cartpole_step_into(state, action, params, noise, next_state, disturb)
    return next_state, failed


@numba.njit(cache=True, _nrt=False)
def cartpole_observe_into(state, params, noise, out):
    """:func:`cartpole_observe` into ``out`` (no allocation)."""
    sensing = params[P_SENSOR_NOISE] != 0.0 and params[P_NOISE_LEVEL] != 0.0
    for i in range(4):
        out[i] = state[i] + noise_scale(state[i], i, params) * noise[i] if sensing else state[i]


@numba.njit(cache=True)
def cartpole_observe(state, params, noise):
    """What the agent sees: ``state`` plus sensor noise if switched on (a new array either way)."""
    observed = np.empty(4)
    cartpole_observe_into(state, params, noise, observed)
    return observed

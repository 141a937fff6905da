"""Checks of hyper-parameters, step counts and rewards, each raising an error that names the fix.

The hyper-parameter checks take a number or, where SB3 allows one, a schedule (a function of the
progress remaining, 1 at the start of ``learn()`` and 0 at its end). A schedule is checked at every
point of ``PROGRESS_GRID``, not only at its ends, and the error names the progress where it leaves
its range. Named modes (a string option such as ``"auto"``) are the caller's business: it resolves
them before calling these, which refuse any string with a hint to convert it.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterator

import numpy as np

#: progress-remaining points at which a schedule is checked: 1, 0.999, ..., 0 (each k / 1000 exactly as
#: the literal reads, so that a message's progress is the value the schedule was given)
PROGRESS_GRID = np.arange(1000, -1, -1) / 1000.0

Setting = float | Callable[[float], float]


def _number(value: object, what: str, algorithm: str, expected: str = "a number", convert: str = "float") -> float:
    """``value`` as a float, or a TypeError naming ``what`` (a string gets a hint: configs give strings)."""
    if isinstance(value, (str, bytes)):
        raise TypeError(
            f"{algorithm}: {what} must be {expected}, got the string {value!r}; convert it first "
            f"(a value read from a config file or the command line is a string: {convert}({value!r}))."
        )
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TypeError(f"{algorithm}: {what} must be {expected}, got {value!r} ({type(value).__name__}).") from None


def _values_of(setting: Setting, name: str, algorithm: str) -> Iterator[tuple[float | None, float]]:
    """``(progress, value)``: ``(None, value)`` for a number, a schedule's value at every point of
    ``PROGRESS_GRID`` for a schedule."""
    if not callable(setting):
        expected = "a number or a schedule (a function of the progress remaining)"
        yield None, _number(setting, name, algorithm, expected=expected)
        return
    for progress in PROGRESS_GRID:
        p = float(progress)
        try:
            raw = setting(p)
        except Exception as error:
            raise ValueError(
                f"{algorithm}: the {name} schedule raised {type(error).__name__}: {error} at progress remaining {p:g} "
                "(a schedule must accept every progress from 1 to 0)."
            ) from error
        yield p, _number(raw, f"the {name} schedule's value at progress remaining {p:g}", algorithm)


def _at(progress: float | None) -> str:
    if progress is None:
        return ""
    return (
        f" at progress remaining {progress:g} (a schedule is evaluated from 1 at the start of learn() to 0 "
        "at its end)"
    )


def check_learning_rate(learning_rate: Setting, algorithm: str) -> None:
    """beta (SB3 ``learning_rate``) must lie in (0, 1]: it is the weight of the new target."""
    for progress, beta in _values_of(learning_rate, "learning_rate", algorithm):
        learning_rate_value(beta, progress, algorithm)


def learning_rate_value(beta: float, progress: float | None, algorithm: str) -> float:
    """``beta`` if it lies in (0, 1], else the error naming the value (and, for a schedule's value,
    the progress remaining it was given): what ``learn()`` calls on every value a schedule gives."""
    if not (0.0 < beta <= 1.0):  # NaN fails too
        raise ValueError(
            f"{algorithm}: learning_rate (beta) must be in (0, 1], got {beta}{_at(progress)}. It is the weight of "
            "the new target in Q <- (1-beta) Q + beta y; the paper uses 0.5."
        )
    return beta


def check_gamma(gamma: float, algorithm: str) -> None:
    """gamma must lie in [0, 1) so that returns and the traces' gamma^k weights stay bounded."""
    value = _number(gamma, "gamma", algorithm)
    if not (0.0 <= value < 1.0):
        raise ValueError(f"{algorithm}: gamma must be in [0, 1), got {gamma}. Use e.g. gamma=0.99.")


def check_temperature(temperature: Setting, algorithm: str) -> None:
    """The Boltzmann temperature T must be finite and > 0 (T -> 0 is greedy: use deterministic=True)."""
    for progress, value in _values_of(temperature, "temperature", algorithm):
        temperature_value(value, progress, algorithm)


def temperature_value(value: float, progress: float | None, algorithm: str) -> float:
    """``value`` if it is a finite T > 0, else the error (as :func:`learning_rate_value`)."""
    if not (0.0 < value < math.inf):
        raise ValueError(
            f"{algorithm}: temperature must be > 0 and finite, got {value}{_at(progress)}. Small T (e.g. 0.02) is "
            "nearly greedy, large T nearly random; for a purely greedy policy use exploration='epsilon_greedy' "
            "with epsilon=0."
        )
    return value


def check_relative_temperature(ratio: float, algorithm: str) -> None:
    """``relative_temperature`` (T as a fraction of the table's mean action gap) must be finite and > 0."""
    value = _number(ratio, "relative_temperature", algorithm)
    if not (0.0 < value < math.inf):
        raise ValueError(
            f"{algorithm}: relative_temperature must be a finite number > 0, got {ratio!r}: the automatic T is this "
            "fraction of the table's mean action gap (sb3_traces/common/scale_free.py; e.g. 0.1)."
        )


def check_epsilon(epsilon: Setting, algorithm: str) -> None:
    """The epsilon-greedy exploration probability must lie in [0, 1]."""
    for progress, value in _values_of(epsilon, "epsilon", algorithm):
        epsilon_value(value, progress, algorithm)


def epsilon_value(value: float, progress: float | None, algorithm: str) -> float:
    """``value`` if it lies in [0, 1], else the error (as :func:`learning_rate_value`)."""
    if not (0.0 <= value <= 1.0):
        raise ValueError(f"{algorithm}: epsilon must be in [0, 1], got {value}{_at(progress)}.")
    return value


def check_q_init(q_init: float, algorithm: str) -> float:
    """The initial table value must be a finite number (a NaN or infinite entry never recovers)."""
    value = _number(q_init, "q_init", algorithm)
    if not math.isfinite(value):
        raise ValueError(
            f"{algorithm}: q_init must be finite, got {value}: every table entry starts there, and "
            "Q <- (1-beta) Q + beta y never brings a NaN or infinite entry back. Use e.g. q_init=0.0."
        )
    return value


def check_total_timesteps(total_timesteps: object, algorithm: str) -> int:
    """``learn()``'s step count as an int: a whole number >= 0 (``1e5`` is accepted, as SB3 does)."""
    if isinstance(total_timesteps, numbers.Integral) and not isinstance(total_timesteps, bool):
        value: float | int = int(total_timesteps)
    else:
        what = "total_timesteps (the number of environment steps)"
        if isinstance(total_timesteps, bool):
            raise TypeError(f"{algorithm}.learn: {what} must be a number, got {total_timesteps!r}.")
        value = _number(total_timesteps, what, algorithm + ".learn", convert="int")
        if not (math.isfinite(value) and value == int(value)):
            raise ValueError(f"{algorithm}.learn: {what} must be a whole number, got {total_timesteps!r}.")
    if value < 0:
        raise ValueError(f"{algorithm}.learn: total_timesteps must be >= 0, got {total_timesteps!r}.")
    return int(value)


def check_rewards(rewards: np.ndarray, num_timesteps: int, algorithm: str) -> None:
    """Raise if any reward of this step is NaN or infinite (a table would be poisoned for good)."""
    if not np.all(np.isfinite(rewards)):
        env_index = int(np.flatnonzero(~np.isfinite(rewards))[0])
        raise ValueError(
            f"{algorithm}: env {env_index} returned the reward {rewards[env_index]} at timestep "
            f"{num_timesteps}. Rewards must be finite: fix the environment's reward (or the reward "
            "wrapper / VecNormalize statistics producing it). The table was not updated with it."
        )


def check_lambda(lambda_: float, algorithm: str) -> float:
    """lambda must lie in [0, 1] (0: 1-step backups; 1: Monte Carlo-like returns)."""
    if not (0.0 <= float(lambda_) <= 1.0):
        raise ValueError(f"{algorithm}: lambda_ must be in [0, 1], got {lambda_}. Sutton & Barto use e.g. 0.9.")
    return float(lambda_)

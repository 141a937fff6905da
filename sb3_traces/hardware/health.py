"""Checks on what the board and the mouse report, so a fault can never pass for a reading.

- :func:`max_step_counts`: the most mouse counts one step can honestly produce. The host sends
  one set of reflex targets per step, so in one step each tripod swings at most its whole alpha
  range (``ALPHA_MAX - ALPHA_MIN`` = 2 units) and a planted tripod pushes the body at most
  ``stride_mm`` per unit of swing (``envs.hexapod.constants``: 60 mm hip-to-foot, 25 mm per unit,
  so one full stance stroke is 50 mm). In mouse counts that is ``2 * stride_mm * counts_per_mm``
  (394 counts with the defaults). :data:`ODOMETRY_MARGIN` doubles it, to cover what the
  linearised model leaves out, lateral drift and sway, the mouse's own noise and motion that
  arrives a step late. The constants are the host's ``params``: on a robot of other dimensions
  or with a finer mouse (``counts_per_mm`` = counts per inch / 25.4), set them.
- :class:`SilentMouseWatch`: servos that keep moving while the mouse reads exactly zero mean the
  odometry is not connected to the floor (a wrong device, counters the board does not have).
- :class:`ErrorStreak`: board errors on every check in a row, or on half the checks of a long
  window, are a setting that disagrees, not noise on the line; the env ends the episode after
  ``limit`` in a row (or that rate) and stops if they outlive a reset.
"""

from __future__ import annotations

import collections

import numpy as np

from sb3_traces.envs.hexapod.constants import ALPHA_MAX, ALPHA_MIN, P_COUNTS_PER_MM, P_STRIDE_MM

#: Factor on the largest honest one-step motion before a reading counts as a fault.
ODOMETRY_MARGIN = 2.0
#: A step in which some tripod joint moved by more than this (normalised units) moved the servos.
SERVO_MOVED = 0.05


def max_step_counts(params: np.ndarray) -> float:
    """The most counts per axis one step can produce (module docstring), for ``params``."""
    stroke_mm = params[P_STRIDE_MM] * (ALPHA_MAX - ALPHA_MIN)
    return ODOMETRY_MARGIN * stroke_mm * params[P_COUNTS_PER_MM]


class SilentMouseWatch:
    """Count steps in which the servos moved but the odometry read exactly (0, 0).

    :param limit: after this many such steps in a row :meth:`update` returns True, once
    """

    def __init__(self, limit: int):
        if int(limit) < 1:
            raise ValueError(f"silent_mouse_steps must be >= 1, got {limit}")
        self.limit = int(limit)
        self.silent_steps = 0
        self.warned = False

    def update(self, joints_before: np.ndarray, joints_after: np.ndarray, counts: tuple[int, int]) -> bool:
        """Record one step; True the first time the limit is reached."""
        if counts != (0, 0):
            self.silent_steps = 0
        elif np.max(np.abs(np.asarray(joints_after) - np.asarray(joints_before))) > SERVO_MOVED:
            self.silent_steps += 1
        if self.silent_steps >= self.limit and not self.warned:
            self.warned = True
            return True
        return False


class ErrorStreak:
    """Board error checks that found flags set: in a row, or at a high rate.

    :param limit: K, the checks in a row after which the errors count as persistent; also, errors
        on at least half of the last ``RATE_WINDOW_FACTOR * K`` checks count as persistent (an
        error on 4 checks of every 5 never makes K in a row)

    :meth:`update` answers ``"continue"``, ``"end episode"`` (errors persist) or ``"stop"`` (they
    had ended an episode and came back after the reset before they had cleared: for a streak,
    with no clean step between; for a rate, with the rate still high).
    """

    CONTINUE, END_EPISODE, STOP = "continue", "end episode", "stop"
    RATE_WINDOW_FACTOR = 10

    def __init__(self, limit: int):
        if int(limit) < 1:
            raise ValueError(f"board_error_steps must be >= 1, got {limit}")
        self.limit = int(limit)
        self.length = 0
        self.flags = 0  # every flag seen during the streak (or in the window)
        self.ended_episode = False
        self.recent: collections.deque[bool] = collections.deque(maxlen=self.RATE_WINDOW_FACTOR * self.limit)

    @property
    def rate_too_high(self) -> bool:
        """Errors on at least half of the window's checks (counted out of a full window)."""
        return 2 * sum(self.recent) >= self.recent.maxlen

    def describe(self) -> str:
        """``"on 5 checks in a row"`` or ``"on 26 of the last 50 checks"``."""
        if self.length >= self.limit or not self.rate_too_high:
            return f"on {self.length} checks in a row"
        return f"on {sum(self.recent)} of the last {len(self.recent)} checks"

    def update(self, flags: int, *, at_reset: bool = False) -> str:
        """Record one check (``at_reset``: the check after the reset's move to the stance)."""
        self.recent.append(bool(flags))
        if not flags:
            if at_reset and self.ended_episode:
                return self.CONTINUE  # a clean reset alone does not end the streak: a clean step must
            self.length = 0
            if not self.rate_too_high:
                self.flags, self.ended_episode = 0, False
            return self.CONTINUE
        self.length += 1
        self.flags |= int(flags)
        if self.ended_episode:
            return self.STOP
        if self.length >= self.limit or self.rate_too_high:
            self.ended_episode = True
            return self.END_EPISODE
        return self.CONTINUE

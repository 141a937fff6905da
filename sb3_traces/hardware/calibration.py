"""Servo calibration: the two tripods' (alpha, beta) joint targets -> 12 clamped servo pulses.

The hexapod's legs are L1, R1 (front), L2, R2 (middle), L3, R3 (rear); tripod A is L1, R2, L3
and tripod B is R1, L2, R3 (docs/experiments.md, the hexapod domain). Each leg has an alpha servo (horizontal
swing) and a beta servo (vertical lift). A calibration file lists, per servo, the board channel,
its ``min_us`` / ``neutral_us`` / ``max_us`` pulse limits and its ``direction`` (+1 or -1; the
left and right sides are mirror images, so one side's alpha servos usually run reversed).

Mapping (piecewise linear through neutral): a joint value ``j`` in the joint range
``[low, high]`` with neutral ``mid`` gives ``neutral_us + direction * (j - mid) / (high - mid) *
(max_us - neutral_us)`` above neutral (and likewise towards ``min_us`` below it), then the pulse
is clamped to ``[min_us, max_us]`` whatever was asked, in quarter-microseconds (the Maestro's
unit); a NaN joint value gives the neutral pulse. File format (JSON)::

    {"joint_range": {"alpha": [-1.0, 0.0, 1.0], "beta": [0.0, 0.5, 1.0]},
     "servos": [{"name": "L1.alpha", "channel": 0, "min_us": 1000, "neutral_us": 1500,
                 "max_us": 2000, "direction": 1}, ...]}
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import os
from typing import Any, Sequence

import numba
import numpy as np

from sb3_traces.envs.hexapod.constants import ALPHA_MAX, ALPHA_MIN, BETA_MAX, BETA_MIN

LEGS = ("L1", "R1", "L2", "R2", "L3", "R3")
TRIPOD_OF_LEG = {"L1": 0, "R2": 0, "L3": 0, "R1": 1, "L2": 1, "R3": 1}
JOINTS = ("alpha", "beta")
SERVO_NAMES = tuple(f"{leg}.{joint}" for leg in LEGS for joint in JOINTS)
#: Index into the tripod joint vector (alpha_A, beta_A, alpha_B, beta_B) for each servo name.
TRIPOD_JOINT_INDEX = {
    f"{leg}.{joint}": 2 * TRIPOD_OF_LEG[leg] + j for leg in LEGS for j, joint in enumerate(JOINTS)
}
MAX_PULSE_US = 4095.75  # the Maestro's 14-bit quarter-microsecond target
#: The simulator's normalised joint limits (``envs.hexapod.constants``) with their midpoints.
SIMULATOR_JOINT_RANGE = {
    "alpha": (ALPHA_MIN, 0.5 * (ALPHA_MIN + ALPHA_MAX), ALPHA_MAX),
    "beta": (BETA_MIN, 0.5 * (BETA_MIN + BETA_MAX), BETA_MAX),
}


@dataclasses.dataclass(frozen=True)
class ServoCalibration:
    """One servo: ``name`` (e.g. ``"L1.alpha"``), board ``channel`` and pulse limits in us."""

    name: str
    channel: int
    min_us: float
    neutral_us: float
    max_us: float
    direction: int = 1

    def __post_init__(self) -> None:
        if self.name not in SERVO_NAMES:
            raise ValueError(f"unknown servo name {self.name!r}; use one of {SERVO_NAMES}")
        if not isinstance(self.channel, int) or isinstance(self.channel, bool) or not 0 <= self.channel <= 23:
            raise ValueError(f"{self.name}: channel must be an int in 0..23, got {self.channel!r}")
        for field in ("min_us", "neutral_us", "max_us"):
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"{self.name}: {field} must be a number of microseconds, got {value!r}")
        if not 0 < self.min_us <= self.neutral_us <= self.max_us <= MAX_PULSE_US:
            raise ValueError(
                f"{self.name}: need 0 < min_us <= neutral_us <= max_us <= {MAX_PULSE_US}, got "
                f"{self.min_us}, {self.neutral_us}, {self.max_us}"
            )
        if isinstance(self.direction, bool) or self.direction not in (1, -1):
            raise ValueError(f"{self.name}: direction must be 1 or -1, got {self.direction!r}")


@numba.njit(cache=True)
def joints_to_quarter_us(joints, joint_index, low, mid, high, min_q, neutral_q, max_q, direction):
    """Tripod joints (alpha_A, beta_A, alpha_B, beta_B) -> clamped integer quarter-us per servo.

    Each joint value becomes ``u`` in [-1, 1] (``low`` -> -1, ``mid`` -> 0, ``high`` -> +1,
    linear on each side), ``s = direction * u`` is the servo's side of neutral, and ``s`` maps
    linearly onto ``neutral_q .. max_q`` (s > 0) or ``min_q .. neutral_q`` (s < 0). The result is
    clamped to ``[min_q, max_q]`` (this also catches +-inf); NaN gives ``neutral_q``.
    """
    out = np.empty(joint_index.shape[0], dtype=np.int64)
    for i in range(joint_index.shape[0]):
        j = joints[joint_index[i]]
        if np.isnan(j):
            out[i] = neutral_q[i]
            continue
        u = (j - mid[i]) / (high[i] - mid[i]) if j >= mid[i] else (j - mid[i]) / (mid[i] - low[i])
        side = direction[i] * min(max(u, -1.0), 1.0)
        if side >= 0.0:
            q = neutral_q[i] + side * (max_q[i] - neutral_q[i])
        else:
            q = neutral_q[i] + side * (neutral_q[i] - min_q[i])
        out[i] = min(max(np.int64(np.rint(q)), min_q[i]), max_q[i])
    return out


@numba.njit(cache=True)
def quarter_us_to_joints(quarter_us, joint_index, low, mid, high, min_q, neutral_q, max_q, direction):
    """Inverse of :func:`joints_to_quarter_us`, averaging each tripod's three legs; 0 (off) -> mid."""
    total = np.zeros(4)
    count = np.zeros(4)
    for i in range(joint_index.shape[0]):
        q = float(quarter_us[i])
        if q == 0.0:
            j = mid[i]
        else:
            if q >= neutral_q[i]:
                span = max_q[i] - neutral_q[i]
            else:
                span = neutral_q[i] - min_q[i]
            side = (q - neutral_q[i]) / span if span > 0 else 0.0
            u = direction[i] * side
            j = mid[i] + u * (high[i] - mid[i]) if u >= 0.0 else mid[i] + u * (mid[i] - low[i])
        total[joint_index[i]] += j
        count[joint_index[i]] += 1.0
    return total / np.maximum(count, 1.0)


class Calibration:
    """Twelve :class:`ServoCalibration` entries plus the joint range of alpha and beta.

    :param servos: one entry per name in :data:`SERVO_NAMES`, channels distinct
    :param joint_range: ``{"alpha": (low, mid, high), "beta": (low, mid, high)}`` in the
        simulator's joint units, ``low < mid < high``
    """

    def __init__(self, servos: Sequence[ServoCalibration], joint_range: dict[str, Sequence[float]]):
        names = sorted(s.name for s in servos)
        if names != sorted(SERVO_NAMES):
            missing = sorted(set(SERVO_NAMES) - set(names))
            raise ValueError(f"a calibration needs each of the 12 servos exactly once; missing {missing}, got {names}")
        channels = [s.channel for s in servos]
        if len(set(channels)) != len(channels):
            raise ValueError(f"servo channels must be distinct, got {channels}")
        self.joint_range = {}
        for joint in JOINTS:
            if joint not in joint_range:
                raise ValueError(f"joint_range needs {JOINTS}, got {sorted(joint_range)}")
            values = joint_range[joint]
            if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) != 3:
                raise ValueError(f"joint_range[{joint!r}] needs three values (low, mid, high), got {values!r}")
            try:
                low, mid, high = (float(v) for v in values)
            except (TypeError, ValueError):
                raise ValueError(f"joint_range[{joint!r}] needs three numbers (low, mid, high), got {values!r}") from None
            if not all(math.isfinite(v) for v in (low, mid, high)):
                raise ValueError(f"joint_range[{joint!r}] must be finite, got {values!r}")
            if not low < mid < high:
                raise ValueError(f"joint_range[{joint!r}] must be (low, mid, high) with low < mid < high")
            self.joint_range[joint] = (low, mid, high)
        order = {name: k for k, name in enumerate(SERVO_NAMES)}
        self.servos = tuple(sorted(servos, key=lambda s: order[s.name]))
        self.channels = np.array([s.channel for s in self.servos], dtype=np.int64)
        self._joint_index = np.array([TRIPOD_JOINT_INDEX[s.name] for s in self.servos], dtype=np.int64)
        ranges = np.array([self.joint_range[s.name.split(".")[1]] for s in self.servos])
        self._low, self._mid, self._high = ranges[:, 0].copy(), ranges[:, 1].copy(), ranges[:, 2].copy()
        self.min_q = np.array([math.ceil(4 * s.min_us) for s in self.servos], dtype=np.int64)
        self.max_q = np.array([math.floor(4 * s.max_us) for s in self.servos], dtype=np.int64)
        for servo, low, high in zip(self.servos, self.min_q, self.max_q):
            if low > high:
                raise ValueError(f"{servo.name}: min_us..max_us must contain a whole quarter-microsecond")
        self.neutral_q = np.clip(
            np.array([round(4 * s.neutral_us) for s in self.servos], dtype=np.int64), self.min_q, self.max_q
        )
        self._direction = np.array([s.direction for s in self.servos], dtype=np.float64)

    def _args(self):
        return (self._joint_index, self._low, self._mid, self._high,
                self.min_q, self.neutral_q, self.max_q, self._direction)

    def pulses(self, tripod_joints: Sequence[float]) -> np.ndarray:
        """Clamped quarter-us per servo (in :data:`SERVO_NAMES` order) for tripod joints.

        :param tripod_joints: (alpha_A, beta_A, alpha_B, beta_B) in joint units; any value,
            out-of-range and infinite ones are clamped, NaN gives the neutral pulse
        """
        joints = np.asarray(tripod_joints, dtype=np.float64)
        if joints.shape != (4,):
            raise ValueError(f"tripod joints are (alpha_A, beta_A, alpha_B, beta_B), got shape {joints.shape}")
        return joints_to_quarter_us(joints, *self._args())

    def joints(self, quarter_us: Sequence[int]) -> np.ndarray:
        """Tripod joints read back from 12 pulses in quarter-us (each tripod's legs averaged)."""
        pulses = np.asarray(quarter_us, dtype=np.int64)
        if pulses.shape != (12,):
            raise ValueError(f"need 12 pulses in SERVO_NAMES order, got shape {pulses.shape}")
        return quarter_us_to_joints(pulses, *self._args())

    @classmethod
    def default(cls, joint_range: dict[str, Sequence[float]] | None = None) -> "Calibration":
        """A plausible starting file: channels 0-11 in :data:`SERVO_NAMES` order, 1000-2000 us,
        neutral 1500 us at the middle of the simulator's joint range, right-side alpha servos
        reversed. Measure and edit before real use."""
        servos = [
            ServoCalibration(name, k, 1000.0, 1500.0, 2000.0, -1 if name.startswith("R") and name.endswith("alpha") else 1)
            for k, name in enumerate(SERVO_NAMES)
        ]
        return cls(servos, joint_range or SIMULATOR_JOINT_RANGE)

    def to_dict(self) -> dict[str, Any]:
        return {"joint_range": {k: list(v) for k, v in self.joint_range.items()},
                "servos": [dataclasses.asdict(s) for s in self.servos]}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Calibration":
        try:
            servos = [ServoCalibration(**entry) for entry in data["servos"]]
            return cls(servos, data["joint_range"])
        except (KeyError, TypeError) as exc:
            raise ValueError(f"malformed calibration ({exc}); see sb3_traces.hardware.calibration for the format") from exc

    def save(self, path: str | os.PathLike) -> None:
        with open(path, "w") as fh:
            json.dump(self.to_dict(), fh, indent=2)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Calibration":
        with open(path) as fh:
            return cls.from_dict(json.load(fh))

"""Observation encoder: joint positions + trigger flags -> one of 1024 boxes (domain 3).

Each of the four continuous variables (alpha_A, beta_A, alpha_B, beta_B) falls in one of 4 ranges
(inner edges ``constants.ALPHA_EDGES`` and ``BETA_EDGES``; a value on an edge goes to the upper
range), and each tripod has a flag "triggered at the last action". The box index is mixed-radix,
most significant first::

    box = ((((r_alpha_A * 4 + r_beta_A) * 4 + r_alpha_B) * 4 + r_beta_B) * 2 + trig_A) * 2 + trig_B

Coarse on purpose: the paper calls its domain noisy and non-Markov through this representation.
In this simulator the boxes turn out nearly Markov (``benchmarks/hexapod/markov.py`` measures
it): the servos move about one alpha range per step, so the box sequence all but fixes where the
joints are.

**Mid-stroke alpha sits on a bin edge.** An alpha servo crosses its full travel (-1 to +1) in
about two control periods, so half-way through a stroke alpha is near 0, which is the middle edge
of ``ALPHA_EDGES``. Servo noise puts it just above or just below, so each mid-stroke phase of the
gait splits into two boxes (about half the visits each) that a learner must value separately.

Signatures (numba ``@njit``)::

    range_index(value: float, edges: float64[3]) -> int          # 0..3
    encode_box(joints: float64[4], trigger_a: bool, trigger_b: bool) -> int   # 0..1023
    decode_box(box: int) -> int64[6]   # [r_alpha_A, r_beta_A, r_alpha_B, r_beta_B, trig_A, trig_B]
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_traces.envs.hexapod.constants import ALPHA_EDGES, BETA_EDGES, N_BOXES, N_RANGES


@numba.njit(cache=True)
def range_index(value, edges):
    """Return the number of edges ``<= value`` (0..len(edges))."""
    index = 0
    for edge in edges:
        if value >= edge:
            index += 1
    return index


@numba.njit(cache=True)
def encode_box(joints, trigger_a, trigger_b):
    """Return the box index 0..1023 of ``joints`` ``[alpha_A, beta_A, alpha_B, beta_B]`` and flags."""
    box = range_index(joints[0], ALPHA_EDGES)
    box = box * N_RANGES + range_index(joints[1], BETA_EDGES)
    box = box * N_RANGES + range_index(joints[2], ALPHA_EDGES)
    box = box * N_RANGES + range_index(joints[3], BETA_EDGES)
    box = box * 2 + (1 if trigger_a else 0)
    return box * 2 + (1 if trigger_b else 0)


@numba.njit(cache=True)
def decode_box(box):
    """Inverse of :func:`encode_box` up to the ranges: ``[rA_alpha, rA_beta, rB_alpha, rB_beta, tA, tB]``."""
    if box < 0 or box >= N_BOXES:
        raise ValueError("hexapod box index must be in 0..1023")
    parts = np.empty(6, dtype=np.int64)
    parts[5] = box % 2
    box //= 2
    parts[4] = box % 2
    box //= 2
    for k in range(3, -1, -1):
        parts[k] = box % N_RANGES
        box //= N_RANGES
    return parts

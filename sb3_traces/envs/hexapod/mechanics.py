"""Body mechanics and the dragged mouse: joint motion over one period -> body motion -> mickeys.

Model (constants and their physical reasoning in ``constants.PARAMETERS``):

- **Ground contact.** A tripod's feet are on the ground while ``beta <= contact_beta``. Joints are
  taken to move linearly during the period, so a tripod that lifts or drops is in contact for the
  fraction ``f`` of the period spent below the contact height (:func:`contact_fraction`).
- **Stance push.** A planted tripod that swings its legs by ``d_alpha`` pushes the body by
  ``p = -stride_mm * f * d_alpha`` (forward positive: legs swinging back push the body forward);
  swing legs in the air push nothing. Each tripod's push loses a slip fraction
  ``s = clip(slip_mean + slip_sd * n, 0, 1)``.
- **Two tripods down.** Both tripods' feet grip the floor, so the body moves to the
  contact-weighted compromise ``sum_g w_g p_g (1 - s_g)``, ``w_g = f_g / (f_A + f_B)``: a planted
  tripod that stands still drags against one that pushes, and the feet slip.
- **Lateral drift.** A tripod has two legs on one side, so its push yaws the body: lateral motion
  ``drift * (w_A p_A (1 - s_A) - w_B p_B (1 - s_B))`` (A to the right, B to the left), which
  cancels in a symmetric alternating gait and accumulates when one tripod walks alone; plus a
  random sway ``sway_sd_mm * n`` whenever a foot is down. No foot down: the body rests on its
  belly and does not move.
- **Mouse.** Counts = motion in mm * ``counts_per_mm`` + ``mouse_sd_counts * n`` per axis, then
  quantised: the mouse keeps its sub-count remainder (``residual`` in [0, 1) per axis) and
  reports whole counts (floor). With probability ``dropout_prob`` (last noise entry, a uniform)
  the ball loses the floor for the step: it reports 0 and the motion is lost.

Signatures (numba ``@njit``; the hardware emulator calls these)::

    contact_fraction(beta_before: float, beta_after: float, contact_beta: float) -> float
    body_displacement(joints_before: float64[4], joints_after: float64[4],
                      noise: float64[6], params) -> (forward_mm: float, lateral_mm: float)
    mouse_counts(forward_mm: float, lateral_mm: float, residual_forward: float,
                 residual_lateral: float, noise: float64[6], params)
        -> (forward_mickeys: int, lateral_mickeys: int, residual_forward, residual_lateral)

``noise`` is the body noise (``constants.BODY_NOISE_SIZE``): ``[slip_A, slip_B, sway,
mouse_forward, mouse_lateral]`` standard normals, then one uniform in [0, 1) for the dropout.
"""

from __future__ import annotations

import math

import numba

from sb3_traces.envs.hexapod.constants import (
    P_CONTACT_BETA,
    P_COUNTS_PER_MM,
    P_DRIFT,
    P_DROPOUT_PROB,
    P_MOUSE_SD_COUNTS,
    P_SLIP_MEAN,
    P_SLIP_SD,
    P_STRIDE_MM,
    P_SWAY_SD_MM,
)


@numba.njit(cache=True)
def contact_fraction(beta_before, beta_after, contact_beta):
    """Fraction of the period with ``beta <= contact_beta`` when beta moves linearly."""
    down_before = beta_before <= contact_beta
    down_after = beta_after <= contact_beta
    if down_before and down_after:
        return 1.0
    if not down_before and not down_after:
        return 0.0
    if down_before:  # lifting off
        return (contact_beta - beta_before) / (beta_after - beta_before)
    return (contact_beta - beta_after) / (beta_before - beta_after)  # touching down


@numba.njit(cache=True)
def body_displacement(joints_before, joints_after, noise, params):
    """Return the body's ``(forward_mm, lateral_mm)`` over one period (module docstring)."""
    contact = params[P_CONTACT_BETA]
    f_a = contact_fraction(joints_before[1], joints_after[1], contact)
    f_b = contact_fraction(joints_before[3], joints_after[3], contact)
    if f_a + f_b == 0.0:
        return 0.0, 0.0
    slip_a = min(max(params[P_SLIP_MEAN] + params[P_SLIP_SD] * noise[0], 0.0), 1.0)
    slip_b = min(max(params[P_SLIP_MEAN] + params[P_SLIP_SD] * noise[1], 0.0), 1.0)
    push_a = -params[P_STRIDE_MM] * f_a * (joints_after[0] - joints_before[0]) * (1.0 - slip_a)
    push_b = -params[P_STRIDE_MM] * f_b * (joints_after[2] - joints_before[2]) * (1.0 - slip_b)
    w_a = f_a / (f_a + f_b)
    w_b = f_b / (f_a + f_b)
    forward = w_a * push_a + w_b * push_b
    lateral = params[P_DRIFT] * (w_a * push_a - w_b * push_b) + params[P_SWAY_SD_MM] * noise[2]
    return forward, lateral


@numba.njit(cache=True)
def mouse_counts(forward_mm, lateral_mm, residual_forward, residual_lateral, noise, params):
    """Return ``(forward_mickeys, lateral_mickeys, residual_forward, residual_lateral)``."""
    if noise[5] < params[P_DROPOUT_PROB]:
        return 0, 0, residual_forward, residual_lateral
    counts_forward = residual_forward + forward_mm * params[P_COUNTS_PER_MM]
    counts_forward += params[P_MOUSE_SD_COUNTS] * noise[3]
    counts_lateral = residual_lateral + lateral_mm * params[P_COUNTS_PER_MM]
    counts_lateral += params[P_MOUSE_SD_COUNTS] * noise[4]
    whole_forward, residual_forward = whole_counts(counts_forward)
    whole_lateral, residual_lateral = whole_counts(counts_lateral)
    return whole_forward, whole_lateral, residual_forward, residual_lateral


@numba.njit(cache=True)
def whole_counts(counts):
    """Split ``counts`` into the whole counts the mouse reports (floor) and the remainder it keeps,
    in [0, 1) for every finite input. ``counts - floor(counts)`` alone rounds to exactly 1.0 for a
    tiny negative input (-1e-17: floor -1, remainder 1 - 1e-17 = 1.0 in float64): that is the next
    whole count, with nothing left over."""
    whole = math.floor(counts)
    remainder = counts - whole
    if remainder >= 1.0:
        return int(whole) + 1, 0.0
    return int(whole), remainder + 0.0  # + 0.0 turns a signed zero into +0.0

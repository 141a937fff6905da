"""Built-in reflex controller (docs/experiments.md, domain 3): (joints, action) -> servo targets.

A *triggered* group lifts if its feet are on the ground and swings forward if already lifted; an
*untriggered* group drops if lifted and swings backward if on the ground. "Lifted" means
``beta > params[P_LIFTED_BETA]`` in the joint positions the controller reads at the start of the
step. While a group lifts or drops, its alpha target is its current alpha (hold).

Signatures (numba ``@njit``, plain arrays; the hardware host calls these too)::

    action_triggers(action: int) -> (trigger_a: bool, trigger_b: bool)
    reflex_targets(joints: float64[4], action: int, params: float64[:]) -> float64[4]

``joints``/targets are ``[alpha_A, beta_A, alpha_B, beta_B]``, normalised (see ``constants``).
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
    P_LIFTED_BETA,
    TRIGGER_A,
    TRIGGER_B,
    TRIGGER_BOTH,
)


@numba.njit(cache=True)
def action_triggers(action):
    """Return ``(trigger_a, trigger_b)``: 0 both, 1 A only, 2 B only, 3 neither."""
    trigger_a = action == TRIGGER_BOTH or action == TRIGGER_A
    trigger_b = action == TRIGGER_BOTH or action == TRIGGER_B
    return trigger_a, trigger_b


@numba.njit(cache=True)
def group_targets(alpha, beta, triggered, lifted_beta):
    """One tripod's reflex: return ``(alpha_target, beta_target)``."""
    lifted = beta > lifted_beta
    if triggered:
        if lifted:
            return ALPHA_MAX, BETA_MAX  # swing forward, keep the feet up
        return alpha, BETA_MAX  # lift
    if lifted:
        return alpha, BETA_MIN  # drop
    return ALPHA_MIN, BETA_MIN  # swing backward on the ground (stance stroke)


@numba.njit(cache=True)
def reflex_targets(joints, action, params):
    """Return the target joint positions ``[alpha_A, beta_A, alpha_B, beta_B]`` for ``action``.

    :param joints: current joint positions (normalised).
    :param action: 0 trigger both, 1 A only, 2 B only, 3 neither.
    :param params: the hexapod parameter array (``constants.hexapod_params()``).
    """
    if action < 0 or action > 3:
        raise ValueError("hexapod action must be 0, 1, 2 or 3")
    trigger_a, trigger_b = action_triggers(action)
    targets = np.empty(N_JOINTS)
    targets[0], targets[1] = group_targets(joints[0], joints[1], trigger_a, params[P_LIFTED_BETA])
    targets[2], targets[3] = group_targets(joints[2], joints[3], trigger_b, params[P_LIFTED_BETA])
    return targets

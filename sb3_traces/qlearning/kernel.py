"""Watkins' 1-step Q-learning as one compiled function (docs/algorithms.md, "1-step Q-learning")."""

from __future__ import annotations

import numba

from sb3_traces.common.action_selection import row_max
from sb3_traces.common.traces import TERMINATED


@numba.njit(cache=True, _nrt=False)
def q_learning_update(q, s, a, r, outcome, s_next, beta, gamma):
    """``Q(s,a) <- (1-beta) Q(s,a) + beta y``, ``y = r + gamma max_b Q(s',b)``, ``y = r`` if ``s'`` is
    terminal; on truncation ``s'`` is the final observation and is bootstrapped from."""
    target = r
    if outcome != TERMINATED:
        target += gamma * row_max(q[s_next])
    q[s, a] = (1.0 - beta) * q[s, a] + beta * target


@numba.njit(cache=True, _nrt=False)
def q_learning_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """One environment step of 1-step Q-learning (no traces: ``tr`` is unused). Returns updates made."""
    q_learning_update(q, s, a, r, outcome, s_next, beta, gamma)
    return 1

"""The adaptive heuristic critic (Barto, Sutton & Anderson 1983) as one compiled step function,
in the order of Sutton's pole.c (docs/algorithms.md, "Baselines")::

    e[s] += (1 - lambda_w) (y - 0.5);  xbar[s] += (1 - lambda_v)     # s: the box acted in
    rhat = r + gamma v[s'] - v[s]       (v[s'] = 0 at failure)      # internal reinforcement
    for every box i: w[i] += alpha rhat e[i];  v[i] += beta rhat xbar[i]
                     e[i] *= lambda_w;  xbar[i] *= lambda_v   (both zeroed at an episode end)

With more than two actions (**generalisation**) the actor keeps a preference w[s, b] per action,
selects by softmax, and its trace is ``e[s, b] += (1 - lambda_w) (1[b = y] - 1/n)``: the action
taken minus the uniform mean, which for n = 2 is pole.c's ``y - 0.5`` on each preference.
**Truncation (interpretation):** a time limit is not a failure, so rhat bootstraps from v of the
final observation; the traces are then zeroed as at any episode end.

Only the boxes visited since the traces were last zeroed carry a trace (pole.c loops over all 162;
the others would add zero), so a step costs O(boxes visited in the episode).
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from sb3_traces.common.eligibility_traces import eligibility_list
from sb3_traces.common.memory import check_allocation
from sb3_traces.common.traces import CONTINUING, TERMINATED

AHCState = namedtuple(
    "AHCState", "actor_trace critic_trace listed active n_active actor_learning_rate actor_decay critic_decay"
)
AHCState.__doc__ = (
    "Per-env AHC memory: actor traces e (n_envs, n_states, n_w), critic traces xbar (n_envs, n_states), "
    "the list of boxes with a trace, and the constants alpha, lambda_w, lambda_v (arrays over envs)."
)


def allocate_ahc_state(
    n_envs: int, n_states: int, n_preferences: int, actor_learning_rate: float, actor_decay: float, critic_decay: float
) -> AHCState:
    """An empty AHC state for ``n_envs`` environments (MemoryError, with the size, if it would not fit)."""
    check_allocation(n_envs * n_states * (8 * n_preferences + 17), f"AHC traces of {n_envs} env(s) x {n_states:,} boxes")
    return AHCState(
        actor_trace=np.zeros((n_envs, n_states, n_preferences)),
        critic_trace=np.zeros((n_envs, n_states)),
        listed=np.zeros((n_envs, n_states), dtype=np.bool_),
        active=np.zeros((n_envs, n_states), dtype=np.int64),
        n_active=np.zeros(n_envs, dtype=np.int64),
        actor_learning_rate=np.full(n_envs, actor_learning_rate),
        actor_decay=np.full(n_envs, actor_decay),
        critic_decay=np.full(n_envs, critic_decay),
    )


@numba.njit(cache=True, _nrt=False)
def ahc_clear(tr, e):
    """Zero env ``e``'s traces (pole.c does so at every failure)."""
    for i in range(tr.n_active[e]):
        box = tr.active[e, i]
        tr.actor_trace[e, box, :] = 0.0
        tr.critic_trace[e, box] = 0.0
        tr.listed[e, box] = False
    tr.n_active[e] = 0


@numba.njit(cache=True, _nrt=False)
def ahc_step(table, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """One environment step of AHC in env ``e``: ``table`` is the policy's ``(w, v)``, ``beta`` the
    critic's learning rate, the actor's alpha and the decays come from the state. Returns the
    number of boxes whose weights were updated."""
    w, v = table.w, table.v
    n_w = w.shape[1]
    lambda_w, lambda_v = tr.actor_decay[e], tr.critic_decay[e]
    eligibility_list(tr, e, s)
    if n_w == 1:
        tr.actor_trace[e, s, 0] += (1.0 - lambda_w) * (a - 0.5)
    else:
        for b in range(n_w):
            tr.actor_trace[e, s, b] += (1.0 - lambda_w) * ((1.0 if b == a else 0.0) - 1.0 / n_w)
    tr.critic_trace[e, s] += 1.0 - lambda_v
    prediction = 0.0 if outcome == TERMINATED else v[s_next]
    rhat = r + gamma * prediction - v[s]
    actor_step = tr.actor_learning_rate[e] * rhat
    critic_step = beta * rhat
    for i in range(tr.n_active[e]):
        box = tr.active[e, i]
        for b in range(n_w):
            w[box, b] += actor_step * tr.actor_trace[e, box, b]
            tr.actor_trace[e, box, b] *= lambda_w
        v[box] += critic_step * tr.critic_trace[e, box]
        tr.critic_trace[e, box] *= lambda_v
    updates = tr.n_active[e]
    if outcome != CONTINUING:
        ahc_clear(tr, e)
    return updates

"""SARSA(lambda) (Rummery & Niranjan 1994; Sutton & Barto 1998, Fig. 7.11) as one compiled step.

The step of time t knows (s_t, a_t, r_{t+1}, s_{t+1}) but not a_{t+1}, which SARSA's target needs.
So each env keeps a *pending* transition (s, a, r): the call of time t+1, which carries a_{t+1},
completes the update of time t, with Sutton & Barto's order of events::

    delta = r + gamma Q(s', a') - Q(s, a)          # Q before this update
    e(s, a) += 1   (accumulating)  or  e(s, a) <- 1 (replacing; "clearing": e(s, b) <- 0, b != a)
    for all (i, j): Q(i, j) += alpha delta e(i, j);  e(i, j) *= gamma lambda

At **termination** the last transition completes at once with ``y = r`` (no next action). At a
**truncation** (interpretation) no next action is drawn at the final observation, so the last
transition bootstraps from its greedy value ``max_b Q(s', b)``, as 1-step Q-learning does here.
Either way the traces are then cleared.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from sb3_traces.common.eligibility_traces import (
    allocate_eligibility,
    eligibility_clear,
    eligibility_decay_apply,
    eligibility_mark,
    eligibility_zero_state,
)
from sb3_traces.common.traces import CONTINUING
from sb3_traces.qlearning.kernel import q_learning_update

SarsaLambdaState = namedtuple(
    "SarsaLambdaState",
    "trace listed active n_active lam replacing clearing pending pending_s pending_a pending_r",
)
SarsaLambdaState.__doc__ = (
    "Per-env SARSA(lambda) memory: the trace set (common/eligibility_traces.py), the constants lambda, replacing, "
    "clearing (arrays over envs), and the pending transition (pending, pending_s/a/r)."
)


def allocate_sarsa_lambda_state(
    n_envs: int, n_states: int, n_actions: int, lam: float, replacing: bool, clearing: bool
) -> SarsaLambdaState:
    """An empty SARSA(lambda) state for ``n_envs`` environments."""
    return SarsaLambdaState(
        **allocate_eligibility(n_envs, n_states * n_actions),
        lam=np.full(n_envs, lam),
        replacing=np.full(n_envs, replacing, dtype=np.bool_),
        clearing=np.full(n_envs, clearing, dtype=np.bool_),
        pending=np.zeros(n_envs, dtype=np.bool_),
        pending_s=np.zeros(n_envs, dtype=np.int64),
        pending_a=np.zeros(n_envs, dtype=np.int64),
        pending_r=np.zeros(n_envs),
    )


@numba.njit(cache=True, _nrt=False)
def sarsa_transition_update(q, tr, e, s, a, r, outcome, s_next, a_next, beta, gamma):
    """Complete the transition (s, a, r, s') of env ``e``: with ``a_next`` when ``outcome`` is
    CONTINUING (SARSA's target), else as 1-step Q-learning treats an episode end (``y = r`` at
    termination, greedy bootstrap at truncation). Returns the number of table entries updated."""
    n_actions = q.shape[1]
    before = q[s, a]
    if outcome == CONTINUING:
        q[s, a] = (1.0 - beta) * q[s, a] + beta * (r + gamma * q[s_next, a_next])
    else:
        q_learning_update(q, s, a, r, outcome, s_next, beta, gamma)
    step = q[s, a] - before  # alpha * delta, with delta from Q before this update
    if tr.replacing[e]:
        if tr.clearing[e]:
            eligibility_zero_state(tr, e, s, n_actions)
        else:
            tr.trace[e, s * n_actions + a] = 0.0
    updates = 1 + eligibility_decay_apply(q, tr, e, gamma * tr.lam[e], step)
    eligibility_mark(tr, e, s * n_actions + a, tr.replacing[e])
    return updates


@numba.njit(cache=True, _nrt=False)
def sarsa_lambda_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """One environment step of SARSA(lambda) in env ``e`` (``is_policy`` is unused: SARSA learns the
    values of the policy it follows). Returns the number of table entries updated."""
    updates = 0
    if tr.pending[e]:
        updates += sarsa_transition_update(
            q, tr, e, tr.pending_s[e], tr.pending_a[e], tr.pending_r[e], CONTINUING, s, a, beta, gamma
        )
    if outcome == CONTINUING:
        tr.pending[e] = True
        tr.pending_s[e] = s
        tr.pending_a[e] = a
        tr.pending_r[e] = r
    else:
        updates += sarsa_transition_update(q, tr, e, s, a, r, outcome, s_next, 0, beta, gamma)
        eligibility_clear(tr, e)
        tr.pending[e] = False
    return updates

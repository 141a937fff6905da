"""Watkins' and Peng's Q(lambda) as one compiled step function (docs/algorithms.md, "Baselines").

**Watkins** (Watkins 1989; Sutton & Barto 1998, Fig. 7.14)::

    delta = r + gamma max_b Q(s', b) - Q(s, a)      (delta = r - Q(s, a) at termination)
    e(s, a) += 1;  for all (i, j): Q(i, j) += alpha delta e(i, j)
    if the next action is greedy: e *= gamma lambda,  else: e <- 0   (the cut)

The next action is only known at the next call, so the decay or the cut is applied at the start of
that call, from its ``is_policy`` flag (judged on Q when the action is chosen: greedy = the first action of largest value).

**Peng** (Peng & Williams 1996, "Incremental multi-step Q-learning", the two-error algorithm;
Sutton & Barto 1998, sec. 7.6), with V(x) = max_b Q(x, b) and Q, V as before this step::

    e'_t = r_t + gamma V(x_{t+1}) - Q(x_t, a_t)     # 1-step Q-learning error
    e_t  = r_t + gamma V(x_{t+1}) - V(x_t)          # TD error of V
    for all (x, a): Tr(x, a) *= gamma lambda;  Q(x, a) += alpha e_t Tr(x, a)
    Q(x_t, a_t) += alpha e'_t;  Tr(x_t, a_t) += 1

Traces are never cut: Peng's Q(lambda) backs up the returns of the actions actually taken, a hybrid
of on- and off-policy learning (experimentation sensitive when lambda > 0).

Both are written as "1-step Q-learning of the current pair (``q_learning_update``) + the trace part
of the earlier pairs" (see ``common/eligibility_traces.py``), so lambda = 0 is 1-step Q-learning.
At an episode end V(x_{t+1}) = 0 (termination) or the final observation's value (truncation, as in
1-step Q-learning), and the traces are cleared.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from sb3_traces.common.action_selection import row_max
from sb3_traces.common.eligibility_traces import (
    allocate_eligibility,
    eligibility_clear,
    eligibility_decay_apply,
    eligibility_mark,
)
from sb3_traces.common.traces import CONTINUING
from sb3_traces.qlearning.kernel import q_learning_update

WATKINS = 0
PENG = 1
Q_LAMBDA_VARIANTS = {"watkins": WATKINS, "peng": PENG}

QLambdaState = namedtuple("QLambdaState", "trace listed active n_active lam variant")
QLambdaState.__doc__ = "Per-env Q(lambda) memory: the trace set (common/eligibility_traces.py), lambda and the variant."


def allocate_q_lambda_state(n_envs: int, n_states: int, n_actions: int, lam: float, variant: int) -> QLambdaState:
    """An empty Q(lambda) state for ``n_envs`` environments (``variant``: WATKINS or PENG)."""
    return QLambdaState(
        **allocate_eligibility(n_envs, n_states * n_actions),
        lam=np.full(n_envs, lam),
        variant=np.full(n_envs, variant, dtype=np.int64),
    )


@numba.njit(cache=True, _nrt=False)
def q_lambda_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """One environment step of Watkins' or Peng's Q(lambda) in env ``e`` (variant from the state).

    Returns the number of table entries updated.
    """
    decay = gamma * tr.lam[e]
    if tr.variant[e] == WATKINS and not is_policy:
        eligibility_clear(tr, e)  # Watkins' cut: a non-greedy action ends every earlier backup
    value_s = row_max(q[s])
    before = q[s, a]
    q_learning_update(q, s, a, r, outcome, s_next, beta, gamma)
    step = q[s, a] - before  # alpha * e'_t (Watkins: alpha * delta)
    if tr.variant[e] == PENG:
        step += beta * (before - value_s)  # alpha * e_t = alpha * (e'_t + Q(x_t, a_t) - V(x_t))
    updates = 1 + eligibility_decay_apply(q, tr, e, decay, step)
    eligibility_mark(tr, e, s * q.shape[1] + a, False)
    if outcome != CONTINUING:
        eligibility_clear(tr, e)
    return updates

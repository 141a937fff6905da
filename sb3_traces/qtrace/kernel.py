"""Q-Trace: the P-Trace mechanism combined with 1-step Q-learning (Pendrith & Ryan 1996, Sec. 5)."""

from __future__ import annotations

import numba

from sb3_traces.common import traces as T
from sb3_traces.qlearning.kernel import q_learning_update


@numba.njit(cache=True, _nrt=False)
def q_trace_rule(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma):
    """One step of Q-Trace. **Interpretation** (the paper names it a TD / actual-return hybrid only):
    every step the 1-step Q-learning update of the pair just taken, plus P-Trace's bookkeeping and
    terminal update, which starts from Q as the TD updates left it. Truncation drops the traces as
    in P-Trace. ``tr`` is the trace arrays. Returns the number of table entries updated.
    """
    if not is_policy:
        T.trace_zero(tr, e)
    T.trace_record_step(tr, e, s * q.shape[1] + a, r, beta, gamma)
    q_learning_update(q, s, a, r, outcome, s_next, beta, gamma)
    if outcome == T.TERMINATED:
        return 1 + T.trace_terminal_update(q, tr, e)
    if outcome == T.TRUNCATED:
        T.trace_end_episode(tr, e)
    return 1


@numba.njit(cache=True, _nrt=False)
def q_trace_step(q, traces, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """``QTrace.step_function``: :func:`q_trace_rule` on the trace set, with room for the visit."""
    return q_trace_rule(q, T.trace_arrays_with_room(traces, e), e, s, a, is_policy, r, outcome, s_next, beta, gamma)

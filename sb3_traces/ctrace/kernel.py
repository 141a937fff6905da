"""C-Trace (Pendrith & Ryan 1996, Sec. 4, eqs. 10-11) as one compiled step function."""

from __future__ import annotations

import numba

from sb3_traces.common import traces as T


@numba.njit(cache=True, _nrt=False)
def c_trace_rule(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma):
    """One step of C-Trace in env ``e``: P-Trace, plus a corrected truncated return (CTR) update
    whenever a non-policy action is chosen, bootstrapped from ``max_b Q(s, b)`` of the state it is
    chosen in, before the traces are zeroed. At a truncation the same CTR update bootstraps from the
    final observation ``s_next``; at termination, P-Trace's terminal update.
    ``tr`` is the trace arrays (``common/traces.py``). Returns the number of table entries updated.
    """
    updates = 0
    if not is_policy:
        updates += T.corrected_truncated_return_update(q, tr, e, s, gamma)
        T.trace_zero(tr, e)
    T.trace_record_step(tr, e, s * q.shape[1] + a, r, beta, gamma)
    if outcome == T.TERMINATED:
        updates += T.trace_terminal_update(q, tr, e)
    elif outcome == T.TRUNCATED:
        updates += T.corrected_truncated_return_update(q, tr, e, s_next, gamma)
        T.trace_end_episode(tr, e)
    return updates


@numba.njit(cache=True, _nrt=False)
def c_trace_step(q, traces, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """``CTrace.step_function``: :func:`c_trace_rule` on the trace set, with room for the visit."""
    return c_trace_rule(q, T.trace_arrays_with_room(traces, e), e, s, a, is_policy, r, outcome, s_next, beta, gamma)

"""P-Trace (Pendrith & Ryan 1996, Fig. 1) as one compiled step function."""

from __future__ import annotations

import numba

from sb3_traces.common import traces as T


@numba.njit(cache=True, _nrt=False)
def p_trace_rule(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma):
    """One step of P-Trace in env ``e``: action ``a`` was chosen in ``s`` (``is_policy`` judged on Q
    at that moment) and gave reward ``r``; ``outcome`` is CONTINUING, TERMINATED or TRUNCATED.

    A non-policy action zeroes the traces (returns stay pure); termination applies the terminal
    update; **interpretation:** a truncated episode's traces are dropped with no update.
    ``tr`` is the trace arrays (``common/traces.py``). Returns the number of table entries updated.
    """
    if not is_policy:
        T.trace_zero(tr, e)
    T.trace_record_step(tr, e, s * q.shape[1] + a, r, beta, gamma)
    if outcome == T.TERMINATED:
        return T.trace_terminal_update(q, tr, e)
    if outcome == T.TRUNCATED:
        T.trace_end_episode(tr, e)
    return 0


@numba.njit(cache=True, _nrt=False)
def p_trace_step(q, traces, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """``PTrace.step_function``: :func:`p_trace_rule` on the trace set, with room for the visit."""
    return p_trace_rule(q, T.trace_arrays_with_room(traces, e), e, s, a, is_policy, r, outcome, s_next, beta, gamma)

"""Eligibility traces e(s, a) with a list of the pairs that carry one (Sutton & Barto 1998, ch. 7):
the traces of SARSA(lambda) and Watkins'/Peng's Q(lambda); AHC and BOXES use the listing alone.

A trace set is any namedtuple with the fields ``trace`` (float, (n_envs, n_pairs)), ``listed``
(bool, (n_envs, n_pairs)), ``active`` (int, (n_envs, n_pairs)) and ``n_active`` (int, (n_envs,)),
pair ``p = s * n_actions + a``. Only the pairs visited since the traces were last cleared are
listed, so a step costs O(pairs visited) instead of O(n_states * n_actions); the arithmetic is the
textbook's ``for all s, a: Q(s,a) += alpha delta e(s,a); e(s,a) *= gamma lambda`` exactly, since an
unlisted pair has ``e = 0``.

Every rule here is written "1-step update of the current pair + trace part of the earlier pairs":
the 1-step rule (``q_learning_update`` or the SARSA update, both reading Q before anything
changes) moves ``Q(s_t, a_t)`` by ``alpha * delta``; ``eligibility_decay_apply`` then decays the
earlier traces (the textbook's ``e *= gamma lambda`` of the previous step, done now) and adds
``alpha * error * e(p)`` to every listed pair; last the current pair's trace is marked. This is the
textbook's ``e(s_t,a_t) += 1; Q += alpha delta e`` regrouped (equal in exact arithmetic, rounding
may differ in the last bit), and with lambda = 0 the trace part adds exactly zero.
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_traces.common.memory import check_allocation


def allocate_eligibility(n_envs: int, n_pairs: int) -> dict[str, np.ndarray]:
    """The four arrays of an empty trace set (fields of the caller's namedtuple); MemoryError, with
    the size, if they would not fit (``common/memory.py``)."""
    check_allocation(n_envs * (n_pairs * 17 + 8), f"eligibility traces of {n_envs} env(s) x {n_pairs:,} pairs")
    return {
        "trace": np.zeros((n_envs, n_pairs)),
        "listed": np.zeros((n_envs, n_pairs), dtype=np.bool_),
        "active": np.zeros((n_envs, n_pairs), dtype=np.int64),
        "n_active": np.zeros(n_envs, dtype=np.int64),
    }


@numba.njit(cache=True, _nrt=False)
def eligibility_clear(tr, e):
    """``e(s, a) <- 0`` for every pair of env ``e`` (episode end, Watkins' cut)."""
    for i in range(tr.n_active[e]):
        pair = tr.active[e, i]
        tr.trace[e, pair] = 0.0
        tr.listed[e, pair] = False
    tr.n_active[e] = 0


@numba.njit(cache=True, _nrt=False)
def eligibility_list(tr, e, index):
    """Put ``index`` on env ``e``'s list of entries with a trace (once); uses only ``listed``,
    ``active`` and ``n_active``, so AHC's per-state traces share it."""
    if not tr.listed[e, index]:
        tr.listed[e, index] = True
        tr.active[e, tr.n_active[e]] = index
        tr.n_active[e] += 1


@numba.njit(cache=True, _nrt=False)
def eligibility_mark(tr, e, pair, replacing):
    """The visit of ``pair``: ``e += 1`` (accumulating) or ``e <- 1`` (replacing)."""
    eligibility_list(tr, e, pair)
    if replacing:
        tr.trace[e, pair] = 1.0
    else:
        tr.trace[e, pair] += 1.0


@numba.njit(cache=True, _nrt=False)
def eligibility_zero_state(tr, e, s, n_actions):
    """``e(s, b) <- 0`` for every action b of state s (replacing traces "with clearing")."""
    for b in range(n_actions):
        tr.trace[e, s * n_actions + b] = 0.0


@numba.njit(cache=True, _nrt=False)
def eligibility_decay_apply(q, tr, e, decay, step):
    """For every listed pair: ``e(p) *= decay`` then ``Q(p) += step * e(p)``. Returns pairs touched.

    ``step`` is ``alpha * error``; ``decay`` is gamma * lambda (1.0 to apply without decaying).
    """
    n_actions = q.shape[1]
    for i in range(tr.n_active[e]):
        pair = tr.active[e, i]
        tr.trace[e, pair] *= decay
        s = pair // n_actions
        q[s, pair - s * n_actions] += step * tr.trace[e, pair]
    return tr.n_active[e]

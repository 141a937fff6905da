"""Action selection from a row of Q, driven by one uniform draw (docs/algorithms.md, "Shared pieces").

Every selector takes its randomness as an argument ``u`` in [0, 1): the SB3 ``learn()`` loop draws
it from the algorithm's ``numpy`` Generator, the compiled runner inside its loop, and the same draws
give the same actions on both paths.

Compiled without reference counting (``_nrt=False``: a row view then costs nothing; nothing here
allocates or returns an array), as the trace rules are (see ``common/traces.py``).
"""

from __future__ import annotations

import numba
import numpy as np

BOLTZMANN = 0
EPSILON_GREEDY = 1
GREEDY = 2

EXPLORATION_MODES = {"boltzmann": BOLTZMANN, "epsilon_greedy": EPSILON_GREEDY, "greedy": GREEDY}


@numba.njit(cache=True, _nrt=False)
def row_max(q_row: np.ndarray) -> float:
    """``max_b Q(s, b)`` by a plain loop (numba's ``ndarray.max()`` costs ~35x more on a short row)."""
    best = q_row[0]
    for b in range(1, q_row.shape[0]):
        if q_row[b] > best:
            best = q_row[b]
    return best


@numba.njit(cache=True, _nrt=False)
def greedy_action(q_row: np.ndarray) -> int:
    """The first action with the largest value."""
    best = 0
    for b in range(1, q_row.shape[0]):
        if q_row[b] > q_row[best]:
            best = b
    return best


@numba.njit(cache=True, _nrt=False)
def boltzmann_weight(q_value: float, q_max: float, temperature: float) -> float:
    """``exp((Q(a) - max Q) / T)``: exactly 1.0 for a maximal action without calling ``exp``."""
    return 1.0 if q_value == q_max else np.exp((q_value - q_max) / temperature)


@numba.njit(cache=True, _nrt=False)
def boltzmann_action(q_row: np.ndarray, temperature: float, u: float) -> int:
    """Sample P(a) = exp(Q(a)/T) / sum_b exp(Q(b)/T) (Lin 1992), max subtracted for stability.

    Inverse-CDF sampling: the first ``a`` whose cumulative weight exceeds ``u * total``. Each weight
    is computed once for two actions (the paper's domains: one ``exp`` a draw, none when tied);
    with more actions the second pass recomputes the weights up to the chosen action.
    """
    n_actions = q_row.shape[0]
    q_max = row_max(q_row)
    if n_actions == 2:
        w0 = boltzmann_weight(q_row[0], q_max, temperature)
        w1 = boltzmann_weight(q_row[1], q_max, temperature)
        threshold = u * (w0 + w1)
        if w0 > threshold:
            return 0
        if w0 + w1 > threshold:
            return 1
        return greedy_action(q_row)
    total = 0.0
    for b in range(n_actions):
        total += boltzmann_weight(q_row[b], q_max, temperature)
    threshold = u * total
    cumulative = 0.0
    for b in range(n_actions):
        cumulative += boltzmann_weight(q_row[b], q_max, temperature)
        if cumulative > threshold:
            return b
    return greedy_action(q_row)  # u * total rounded up to total: the greedy action has weight 1


@numba.njit(cache=True, _nrt=False)
def epsilon_greedy_action(q_row: np.ndarray, epsilon: float, u: float) -> int:
    """With probability epsilon a uniformly random action (``u / epsilon`` reused), else greedy."""
    if u < epsilon:
        return min(int(u / epsilon * q_row.shape[0]), q_row.shape[0] - 1)
    return greedy_action(q_row)


@numba.njit(cache=True, _nrt=False)
def is_policy_action(q_row: np.ndarray, action: int) -> bool:
    """Whether ``action`` is the greedy policy's action: the first action with the largest value, as
    :func:`greedy_action` and ``predict(deterministic=True)`` pick it. Any other action, a tied one
    included, is a non-policy action (it ends P-/C-Trace's segment, cuts Watkins' trace).

    Counting every tied action as a policy action would deadlock C-Trace on a continuing task: all
    Q start equal, so no action would ever be non-policy, no segment would end and the table would
    never change.
    """
    return action == greedy_action(q_row)


@numba.njit(cache=True, _nrt=False)
def select_action(q_row: np.ndarray, mode: int, temperature: float, epsilon: float, u: float) -> int:
    """One action by the exploration ``mode`` (BOLTZMANN, EPSILON_GREEDY or GREEDY)."""
    if mode == BOLTZMANN:
        return boltzmann_action(q_row, temperature, u)
    if mode == EPSILON_GREEDY:
        return epsilon_greedy_action(q_row, epsilon, u)
    return greedy_action(q_row)


@numba.njit(cache=True, _nrt=False)
def q_table_act(table, s, mode, temperature, epsilon, u):
    """The ``act_function`` of Q-table learners: ``(action, is_policy)`` in state ``s``.

    Every tabular algorithm names a compiled ``act(table, s, mode, temperature, epsilon, u)`` with
    this signature, used by its policy and by the compiled runner alike.
    """
    row = table[s]
    a = select_action(row, mode, temperature, epsilon, u)
    return a, is_policy_action(row, a)

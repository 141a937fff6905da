"""Expected SARSA (van Seijen et al. 2009) written against the public step contract only.

Its target needs the behaviour policy, ``r + gamma sum_b pi(b | s') Q(s', b)`` with ``pi`` the policy
that chooses the actions, which the step receives as ``behaviour`` (``sb3_traces.compiled.behaviour``):
no policy subclass carries it in.
"""

from __future__ import annotations

from typing import ClassVar

import numba
import numpy as np

from sb3_traces import QLearning
from sb3_traces.common.action_selection import BOLTZMANN, EPSILON_GREEDY, greedy_action, row_max
from sb3_traces.common.traces import TERMINATED


@numba.njit
def expected_value(row, behaviour):
    """``sum_b pi(b) row[b]`` under the behaviour policy (Boltzmann, epsilon-greedy or greedy)."""
    n = row.shape[0]
    greedy = greedy_action(row)
    if behaviour.mode == BOLTZMANN:
        top = row_max(row)
        total = 0.0
        for b in range(n):
            total += np.exp((row[b] - top) / behaviour.temperature)
        value = 0.0
        for b in range(n):
            value += np.exp((row[b] - top) / behaviour.temperature) / total * row[b]
        return value
    if behaviour.mode == EPSILON_GREEDY:
        value = 0.0
        for b in range(n):
            p = behaviour.epsilon / n + (1.0 - behaviour.epsilon if b == greedy else 0.0)
            value += p * row[b]
        return value
    return row[greedy]


@numba.njit
def expected_sarsa_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """``Q(s,a) <- Q(s,a) + beta (y - Q(s,a))``, ``y = r`` at a termination, else
    ``r + gamma E_pi[Q(s', .)]`` (a truncation bootstraps, as every learner here does)."""
    y = r if outcome == TERMINATED else r + gamma * expected_value(q[s_next], behaviour)
    q[s, a] += beta * (y - q[s, a])
    return 1


class ExpectedSarsa(QLearning):
    """Expected SARSA: QLearning's table and action selection, its own step."""

    step_function: ClassVar = expected_sarsa_step


def reference_expected_value(row, mode, temperature, epsilon):
    """The same expectation in plain Python (``math.exp``, the sums in the same order)."""
    import math

    n = len(row)
    greedy = max(range(n), key=lambda b: (row[b], -b))  # the first largest
    if mode == BOLTZMANN:
        top = max(row)
        weights = [math.exp((x - top) / temperature) for x in row]
        total = 0.0
        for w in weights:
            total += w
        value = 0.0
        for w, x in zip(weights, row):
            value += w / total * x
        return value
    if mode == EPSILON_GREEDY:
        value = 0.0
        for b, x in enumerate(row):
            value += (epsilon / n + (1.0 - epsilon if b == greedy else 0.0)) * x
        return value
    return row[greedy]

"""Textbook implementations of the TD(lambda) control baselines: full tables, no bookkeeping.

Each takes episodes as lists of steps ``(s, a, is_policy, r, outcome, s_next)`` (within an
episode ``s_next`` is the next step's ``s``) and updates ``q`` in place, looping over every pair at
every step exactly as the pseudo-code does.
"""

from __future__ import annotations

import numpy as np

from sb3_traces.common.traces import TERMINATED


def _bootstrap(q, episode, t, gamma, next_value):
    """Q-learning's target for step t: r, or r + gamma * next_value(s')."""
    _, _, _, r, outcome, s_next = episode[t]
    return r if outcome == TERMINATED else r + gamma * next_value(s_next)


def sarsa_lambda(q, episodes, alpha, gamma, lam, replacing=False, clearing=False):
    """Sutton & Barto 1998, Fig. 7.11; a truncated episode's last step bootstraps from max Q(s')."""
    for episode in episodes:
        e = np.zeros_like(q)
        for t, (s, a, _, r, outcome, s_next) in enumerate(episode):
            if t + 1 < len(episode):
                y = r + gamma * q[s_next, episode[t + 1][1]]
            else:
                y = _bootstrap(q, episode, t, gamma, lambda x: q[x].max())
            delta = y - q[s, a]
            if replacing:
                if clearing:
                    e[s, :] = 0.0
                e[s, a] = 1.0
            else:
                e[s, a] += 1.0
            q += alpha * delta * e
            e *= gamma * lam
    return q


def one_step_sarsa(q, episodes, alpha, gamma):
    """Q(s,a) += alpha (r + gamma Q(s',a') - Q(s,a)); y = r at termination."""
    for episode in episodes:
        for t, (s, a, _, r, outcome, s_next) in enumerate(episode):
            if t + 1 < len(episode):
                y = r + gamma * q[s_next, episode[t + 1][1]]
            else:
                y = _bootstrap(q, episode, t, gamma, lambda x: q[x].max())
            q[s, a] += alpha * (y - q[s, a])
    return q


def watkins_q_lambda(q, episodes, alpha, gamma, lam):
    """Sutton & Barto 1998, Fig. 7.14: traces decay after a greedy next action, else are cut."""
    for episode in episodes:
        e = np.zeros_like(q)
        for t, (s, a, _, r, outcome, s_next) in enumerate(episode):
            delta = _bootstrap(q, episode, t, gamma, lambda x: q[x].max()) - q[s, a]
            e[s, a] += 1.0
            q += alpha * delta * e
            next_is_greedy = t + 1 < len(episode) and episode[t + 1][2]
            e = e * gamma * lam if next_is_greedy else np.zeros_like(q)
    return q


def peng_q_lambda(q, episodes, alpha, gamma, lam):
    """Peng & Williams 1996: e' = r + gamma V(x') - Q(x,a), e = r + gamma V(x') - V(x); Tr *= gamma
    lambda; Q += alpha e Tr; Q(x,a) += alpha e'; Tr(x,a) += 1 (V = max Q, both errors from Q_t)."""
    for episode in episodes:
        trace = np.zeros_like(q)
        for t, (s, a, _, r, outcome, s_next) in enumerate(episode):
            v = q.max(axis=1)
            y = _bootstrap(q, episode, t, gamma, lambda x: v[x])
            error_q, error_v = y - q[s, a], y - v[s]
            trace *= gamma * lam
            q += alpha * error_v * trace
            q[s, a] += alpha * error_q
            trace[s, a] += 1.0
    return q


def sammut_law_boxes(life, usage, totals, episodes, dk):
    """Sammut & Law's BOXES as described: per trial, steps and the sum of their times per (box,
    action); at a failure after T steps every box entered (both actions) forgets by dk, then
    L += n T - sum t, U += n; GL <- dk GL + T, GU <- dk GU + 1. A truncated trial changes nothing."""
    for episode in episodes:
        n, times = np.zeros_like(life), np.zeros_like(life)
        for t, (s, a, _, _, _, _) in enumerate(episode):
            n[s, a] += 1.0
            times[s, a] += t
        if episode[-1][4] != TERMINATED:
            continue
        trial_length = len(episode)
        entered = n.sum(axis=1) > 0
        life[entered] *= dk
        usage[entered] *= dk
        life += n * trial_length - times
        usage += n
        totals[:] = dk * totals[0] + trial_length, dk * totals[1] + 1.0
    return life, usage, totals

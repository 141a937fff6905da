"""Textbook implementations of the TD(lambda) control baselines: full tables, no bookkeeping.

Each takes episodes as lists of steps ``(s, a, is_policy, r, outcome, s_next)`` (within an
episode ``s_next`` is the next step's ``s``; ``is_policy`` is not read: where the rule needs it,
the reference judges it on its own Q) and updates ``q`` in place, looping over every pair at every
step exactly as the pseudo-code does. Outcome 0 continuing, 1 terminated, 2 truncated.
"""

from __future__ import annotations

import numpy as np

from tests.core.reference import TERMINATED, first_greedy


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
    """Sutton & Barto 1998, Fig. 7.14: traces decay after a greedy next action, else are cut (a tied
    action other than the first maximal one is not greedy)."""
    for episode in episodes:
        e = np.zeros_like(q)
        for t, (s, a, _, r, outcome, s_next) in enumerate(episode):
            delta = _bootstrap(q, episode, t, gamma, lambda x: q[x].max()) - q[s, a]
            e[s, a] += 1.0
            q += alpha * delta * e
            # a' is greedy if it is the first maximal action of Q(s') as Q is now (before its own update)
            next_is_greedy = t + 1 < len(episode) and episode[t + 1][1] == first_greedy(q[episode[t + 1][0]])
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


def ahc(w, v, episodes, alpha, beta, gamma, lambda_w, lambda_v):
    """Sutton's pole.c (``w`` the actor's weights, ``v`` the critic's value per box):
    e[s] += (1 - lambda_w)(y - 0.5); xbar[s] += 1 - lambda_v; rhat = r + gamma v[s'] - v[s], with
    v[s'] = 0 at a failure (termination) and v of the final observation at a time limit; then every
    box: w += alpha rhat e, v += beta rhat xbar, e *= lambda_w, xbar *= lambda_v. Traces start at
    zero in every episode. Two actions: ``w`` has one weight per box; n > 2 actions: ``w`` has a
    preference per box and action and ``e[s, b] += (1 - lambda_w)(1[b = y] - 1/n)``."""
    for episode in episodes:
        e, xbar = np.zeros_like(w), np.zeros_like(v)
        for s, a, _, r, outcome, s_next in episode:
            if w.ndim == 1:
                e[s] += (1 - lambda_w) * (a - 0.5)
            else:
                e[s] += (1 - lambda_w) * (np.eye(w.shape[1])[a] - 1.0 / w.shape[1])
            xbar[s] += 1 - lambda_v
            rhat = r + gamma * (0.0 if outcome == TERMINATED else v[s_next]) - v[s]
            w += alpha * rhat * e
            v += beta * rhat * xbar
            e *= lambda_w
            xbar *= lambda_v
    return w, v

"""A plain, separate implementation of what the trace rules are defined to compute.

For each pair visited n times in a pure segment, apply ``Q <- (1-beta) Q + beta y_i`` once per
visit, in visit order, with ``y_i`` the discounted actual return from the i-th visit to the end of
the segment; C-Trace adds ``gamma^k max_b Q(s_end, b)`` (Q before the update) when the segment ends
at a non-policy action (``s_end`` its state) or a truncation (``s_end`` the final observation).
A segment's beta is the learning rate when its first visit happened (held to its end, even while a
schedule moves beta); Q-Trace's and Q-learning's 1-step updates use the current step's beta.

The policy action is decided here, from this learner's own Q: the greedy action is the first action
with the largest value, and every other action (a tied one included) is non-policy. It is judged
before the step's update. No incremental bookkeeping: segments are kept as lists and their targets
summed directly. Nothing is imported from the package.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

RULES = ("ptrace", "ctrace", "qtrace", "qlearning")
CONTINUING, TERMINATED, TRUNCATED = 0, 1, 2


def first_greedy(row: np.ndarray) -> int:
    """The first action whose value is the row's largest."""
    best = 0
    for b, value in enumerate(row):
        if value > row[best]:
            best = b
    return best


@dataclass
class Segment:
    beta: float | None = None  # set by the first visit
    visits: list = field(default_factory=list)  # (t, s, a)
    rewards: list = field(default_factory=list)  # (t, r)


class ReferenceLearner:
    """Event-driven reference for ``"ptrace"``, ``"ctrace"``, ``"qtrace"`` and ``"qlearning"``.

    :param q: the initial table (copied)
    """

    def __init__(self, rule: str, q: np.ndarray, n_envs: int, gamma: float):
        if rule not in RULES:
            raise ValueError(f"unknown rule {rule!r}")
        self.rule, self.gamma = rule, gamma
        self.q = np.array(q, dtype=float)
        self.segments = [Segment() for _ in range(n_envs)]
        self.clock = [0] * n_envs

    def greedy_action(self, s: int) -> int:
        return first_greedy(self.q[s])

    def is_policy(self, s: int, a: int) -> bool:
        return a == self.greedy_action(s)

    def _targets(self, seg: Segment, end_t: int, bootstrap_state: int | None) -> list[tuple[int, int, float]]:
        out = []
        for t, s, a in seg.visits:
            y = sum(self.gamma ** (tr - t) * r for tr, r in seg.rewards if tr >= t)
            if bootstrap_state is not None:
                y += self.gamma ** (end_t - t) * self.q[bootstrap_state].max()
            out.append((s, a, y))
        return out

    def _apply(self, targets, beta: float) -> None:
        for s, a, y in targets:  # visit order
            self.q[s, a] = (1 - beta) * self.q[s, a] + beta * y

    def _end_segment(self, e: int, how: str, state: int | None = None) -> None:
        seg, t_end = self.segments[e], self.clock[e]
        if how == "terminated":
            self._apply(self._targets(seg, t_end, None), seg.beta)
        elif self.rule == "ctrace" and seg.visits:  # non-policy action or truncation: corrected truncated return
            self._apply(self._targets(seg, t_end, state), seg.beta)
        self.segments[e] = Segment()

    def _one_step(self, s, a, r, outcome, s_next, beta) -> None:
        y = r if outcome == TERMINATED else r + self.gamma * self.q[s_next].max()
        self.q[s, a] = (1 - beta) * self.q[s, a] + beta * y

    def step(self, e, s, a, r, outcome, s_next, beta) -> bool:
        """Action ``a`` in ``s`` of env ``e`` at learning rate ``beta``; outcome 0 continuing, 1
        terminated, 2 truncated (``s_next`` the final observation). Returns whether ``a`` was the
        policy action (judged on Q before this step's update)."""
        is_policy = self.is_policy(s, a)
        if self.rule == "qlearning":
            self._one_step(s, a, r, outcome, s_next, beta)
            return is_policy
        if not is_policy:
            self._end_segment(e, "non-policy", s)
        seg = self.segments[e]
        if not seg.visits:
            seg.beta = beta  # a new segment takes up the current learning rate
        seg.visits.append((self.clock[e], s, a))
        seg.rewards.append((self.clock[e], r))
        if self.rule == "qtrace":
            self._one_step(s, a, r, outcome, s_next, beta)
        self.clock[e] += 1
        if outcome == TERMINATED:
            self._end_segment(e, "terminated")
        elif outcome == TRUNCATED:
            self._end_segment(e, "truncated", s_next)
        if outcome != CONTINUING:
            self.clock[e] = 0
        return is_policy

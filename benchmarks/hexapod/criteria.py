"""When is a hexapod learner "comparable to the hand-crafted gait"? The threshold, stated.

The paper: the robot "converges to a policy comparable to the hand-crafted gait in about 5,000
steps" without a threshold. Ours (applied to every run alike):

- **greedy**: the learner's greedy policy, run for 1,000 steps (no exploration, no learning) at a
  checkpoint, walks at least ``COMPARABLE_SHARE`` = 90 % of the deterministic gait;
- **on-line**: the learner's own on-line performance (exploration included), averaged over 1,000
  steps, is at least 90 % of the *exploration-matched* gait (the gait under Boltzmann at the same
  T over its own values, ``hexapod_gait_values``), so exploration is not counted against it.

A run is comparable from the later of the two first steps: the first step from which its on-line
performance over the next 1,000 steps holds the on-line level, and the first checkpoint at which
its greedy policy holds the greedy level.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from benchmarks.hexapod.rollouts import WINDOW

COMPARABLE_SHARE = 0.9
HOLD_STEPS = 1_000


def first_held_step(curve: Sequence[float], level: float, hold_steps: int = HOLD_STEPS) -> int | None:
    """First step ``t`` (a multiple of the 100-step window) such that the mean of the windows of
    steps ``t .. t + hold_steps`` is at least ``level``; None if no complete stretch does."""
    data = np.asarray(curve, dtype=float)
    hold = hold_steps // WINDOW
    if hold < 1 or data.size < hold:
        return None
    means = np.convolve(data, np.ones(hold) / hold, mode="valid")
    hits = np.flatnonzero(means >= level)
    return int(hits[0]) * WINDOW if hits.size else None


def first_greedy_step(checkpoints: Sequence[int], greedy: Sequence[float], level: float) -> int | None:
    """First checkpoint whose greedy evaluation is at least ``level`` (None: none)."""
    for step, value in zip(checkpoints, greedy):
        if value >= level:
            return int(step)
    return None


def comparable_step(online_step: int | None, greedy_step: int | None) -> int | None:
    """The step from which a run holds both criteria: the later of the two (None if either is never held)."""
    if online_step is None or greedy_step is None:
        return None
    return max(online_step, greedy_step)


def steps_summary(steps: Sequence[int | None]) -> str:
    """``"k/n, median m"`` over the runs that got there (``"0/n"`` if none)."""
    hits = sorted(s for s in steps if s is not None)
    text = f"{len(hits)}/{len(steps)}"
    return text + (f", median {int(np.median(hits)):,}" if hits else "")

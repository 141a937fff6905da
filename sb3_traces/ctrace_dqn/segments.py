"""Where a sampled step's corrected truncated return ends: the segment rule of C-Trace on a replay buffer.

The buffer keeps steps ``k`` of each environment ``e`` at ring positions ``k % size``. Step ``t``'s
segment is the run of steps ``t, t+1, ..., t+n-1`` that C-Trace's return follows (Pendrith & Ryan
1996, eqs. 10-11): it goes on while the next action is a policy action, and stops

- after a step that ends the episode (terminated: no bootstrap; truncated: bootstrap from the
  final observation),
- before a non-policy action at ``t+n`` (bootstrap from ``max_b Q(s_{t+n}, b)``, the state the
  non-policy action is chosen in, which is the ``next_observation`` of step ``t+n-1``),
- after ``horizon`` steps when a horizon is set (bootstrap the same way),
- at the newest stored step, whose successor is not known yet (bootstrap the same way; SB3's
  ``NStepReplayBuffer`` treats that step as a truncation too).

Step ``t``'s own action may be a non-policy one: it starts the segment, as in the tabular rule
where a non-policy action closes the old segment and opens a new one with itself. Every stop but
termination bootstraps from the ``next_observation`` of the segment's last step.
"""

from __future__ import annotations

import numba
import numpy as np

UNBOUNDED = 0  #: ``horizon`` value of no horizon


@numba.njit(cache=True)
def segment_lengths(episode_ends, policy_actions, starts, envs, newest, horizon, judge_actions):
    """The number of steps ``n >= 1`` of each sampled step's segment (module docstring).

    :param episode_ends: ``(size, n_envs)``, non-zero where a step ended its episode
    :param policy_actions: ``(size, n_envs)`` bool, whether each step's action was a policy action
        (read only if ``judge_actions``)
    :param starts: ring positions of the sampled steps
    :param envs: their environment columns
    :param newest: ring position of the newest stored step
    :param horizon: the longest segment, or ``UNBOUNDED``
    :param judge_actions: False: ignore ``policy_actions`` (the longest segment episode ends, the
        horizon and the newest step allow)
    """
    size = episode_ends.shape[0]
    lengths = np.empty(starts.shape[0], dtype=np.int64)
    for j in range(starts.shape[0]):
        k, e, n, stopped = starts[j], envs[j], 1, False
        for _ in range(size):  # one lap of the ring at most: the newest step stops every segment
            if episode_ends[k, e] != 0 or k == newest or n == horizon:
                stopped = True
                break
            k = (k + 1) % size
            if judge_actions and not policy_actions[k, e]:
                stopped = True
                break
            n += 1
        if not stopped:
            raise ValueError("segment_lengths: no segment end within one lap of the ring; newest must be "
                             "a ring position (0 <= newest < size)")
        lengths[j] = n
    return lengths

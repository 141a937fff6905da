"""A replay buffer whose samples carry C-Trace's corrected truncated returns instead of 1-step targets."""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.vec_env import VecNormalize

from sb3_traces.ctrace_dqn.segments import UNBOUNDED, segment_lengths

#: ``greedy(observations) -> actions``: the greedy action of each stored observation (a torch batch)
GreedyActions = Callable[[th.Tensor], th.Tensor]


class SegmentSamples(NamedTuple):
    """A batch of sampled steps and their regression targets' parts (SB3's ``ReplayBufferSamples``
    fields, read the same way by DQN's update, plus the segment lengths).

    target = ``rewards + (1 - dones) * discounts * max_b Q_target(next_observations, b)``, where
    ``rewards`` is the discounted actual return over the segment, ``discounts`` = gamma^n,
    ``next_observations`` the observation after the segment's last step and ``dones`` 1 where the
    segment ended with a termination (no bootstrap).
    """

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    discounts: th.Tensor
    lengths: th.Tensor


def check_horizon(horizon: int | None) -> int:
    """``horizon`` as the kernels take it (``UNBOUNDED`` for None), or a ValueError naming the fix."""
    if horizon is None:
        return UNBOUNDED
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
        raise ValueError(f"horizon must be a whole number of steps >= 1, or None for unbounded segments; got {horizon!r}")
    return int(horizon)


class SegmentReplayBuffer(ReplayBuffer):
    """SB3's ``ReplayBuffer`` that also stores, per step, whether its action was a policy action, and
    samples each step with its whole segment's return (:mod:`sb3_traces.ctrace_dqn.segments`).

    Same storage and sampling of steps as ``ReplayBuffer`` (the same draws from numpy's global
    generator), so with ``horizon=1`` its samples equal ``ReplayBuffer``'s 1-step ones.

    :param gamma: the discount of the returns
    :param horizon: the longest segment in steps (None: unbounded, as the tabular rule)
    :param judge_chunk: when the policy actions are judged at sampling time (``greedy`` given to
        :meth:`sample`), how many steps ahead of each open segment are judged per network call
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        gamma: float = 0.99,
        horizon: int | None = None,
        judge_chunk: int = 16,
    ):
        if optimize_memory_usage:
            raise ValueError(
                "SegmentReplayBuffer needs every step's own next observation (a segment may end at any "
                "step): use optimize_memory_usage=False"
            )
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(f"SegmentReplayBuffer judges discrete actions against the greedy one; got {action_space}")
        super().__init__(buffer_size, observation_space, action_space, device, n_envs, False, handle_timeout_termination)
        self.gamma = float(gamma)
        self.horizon = horizon
        self._horizon = check_horizon(horizon)
        if isinstance(judge_chunk, bool) or not isinstance(judge_chunk, (int, np.integer)) or judge_chunk < 1:
            raise ValueError(f"judge_chunk must be a whole number of steps >= 1; got {judge_chunk!r}")
        self.judge_chunk = int(judge_chunk)
        self.policy_actions = np.zeros((self.buffer_size, self.n_envs), dtype=bool)

    # ------------------------------------------------------------------ storing
    def add(self, obs, next_obs, action, reward, done, infos: list[dict[str, Any]]) -> None:
        """SB3's ``add``; the step counts as non-policy until :meth:`mark_newest_policy_actions` says
        otherwise (a step with an unknown flag cuts segments, the safe side)."""
        self.policy_actions[self.pos] = False
        super().add(obs, next_obs, action, reward, done, infos)

    def mark_newest_policy_actions(self, policy_actions: np.ndarray) -> None:
        """Record, for the step just added, whether each env's action was the greedy action."""
        self.policy_actions[self.newest_position] = np.asarray(policy_actions, dtype=bool).reshape(self.n_envs)

    @property
    def newest_position(self) -> int:
        """Ring position of the newest stored step."""
        return (self.pos - 1) % self.buffer_size

    # ------------------------------------------------------------------ sampling
    def sample(self, batch_size: int, env: VecNormalize | None = None, greedy: GreedyActions | None = None) -> SegmentSamples:
        """``batch_size`` steps drawn uniformly (as ``ReplayBuffer.sample``) with their segments.

        :param greedy: None: segments cut at the actions flagged non-policy when they were taken.
            Else the greedy action of a batch of stored observations under the current network:
            the cuts are re-judged now, at every action that differs from it (Watkins' Q(lambda)).
        """
        upper_bound = self.buffer_size if self.full else self.pos
        batch_inds = np.random.randint(0, upper_bound, size=batch_size)
        return self._get_samples(batch_inds, env=env, greedy=greedy)

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None, greedy: GreedyActions | None = None) -> SegmentSamples:
        env_indices = np.random.randint(0, high=self.n_envs, size=(len(batch_inds),))
        if greedy is None:
            lengths = self.segment_lengths(batch_inds, env_indices)
        else:
            lengths = self.judged_segment_lengths(batch_inds, env_indices, greedy, env)
        return self.segment_samples(batch_inds, env_indices, lengths, env)

    def segment_lengths(self, starts: np.ndarray, envs: np.ndarray, judge_actions: bool = True) -> np.ndarray:
        """Segment length of each step ``(starts[j], envs[j])`` with the stored policy flags (or,
        ``judge_actions=False``, ignoring them)."""
        return segment_lengths(
            self.dones, self.policy_actions, np.asarray(starts, dtype=np.int64), np.asarray(envs, dtype=np.int64),
            self.newest_position, self._horizon, judge_actions,
        )

    def judged_segment_lengths(self, starts: np.ndarray, envs: np.ndarray, greedy: GreedyActions, env: VecNormalize | None = None) -> np.ndarray:
        """Segment lengths with each later action judged now: a policy action iff it equals
        ``greedy`` of its observation. Judges ``judge_chunk`` steps ahead of every open segment per
        call, so the work follows the segments' real lengths, not the longest they could have."""
        longest = self.segment_lengths(starts, envs, judge_actions=False)
        lengths = np.ones_like(longest)
        still_open = longest > 1
        ahead = np.arange(self.judge_chunk)
        while still_open.any():
            rows = np.flatnonzero(still_open)
            offsets = lengths[rows, None] + ahead
            inside = offsets < longest[rows, None]
            positions = ((starts[rows, None] + offsets) % self.buffer_size)[inside]
            columns = np.broadcast_to(envs[rows, None], offsets.shape)[inside]
            observations = self.to_torch(self._normalize_obs(self.observations[positions, columns], env))
            agrees = np.zeros(offsets.shape, dtype=bool)
            agrees[inside] = greedy(observations).cpu().numpy().reshape(-1) == self.actions[positions, columns, 0]
            leading = np.cumprod(agrees, axis=1).sum(axis=1)
            lengths[rows] += leading
            still_open[rows] = (leading == self.judge_chunk) & (lengths[rows] < longest[rows])
        return lengths

    def segment_samples(self, starts: np.ndarray, envs: np.ndarray, lengths: np.ndarray, env: VecNormalize | None = None) -> SegmentSamples:
        """The samples of steps ``(starts, envs)`` whose segments have ``lengths`` steps."""
        offsets = np.arange(int(lengths.max()))
        window = (starts[:, None] + offsets) % self.buffer_size
        rewards = self._normalize_reward(self.rewards[window, envs[:, None]], env)
        returns = (rewards * self.gamma**offsets * (offsets < lengths[:, None])).sum(axis=1)
        last = (starts + lengths - 1) % self.buffer_size
        terminated = self.dones[last, envs] * (1.0 - self.timeouts[last, envs])
        data = (
            self._normalize_obs(self.observations[starts, envs, :], env),
            self.actions[starts, envs, :],
            self._normalize_obs(self.next_observations[last, envs, :], env),
            terminated.reshape(-1, 1).astype(np.float32),
            returns.reshape(-1, 1).astype(np.float32),
            (self.gamma ** lengths.astype(np.float64)).reshape(-1, 1).astype(np.float32),
            lengths,
        )
        return SegmentSamples(*tuple(map(self.to_torch, data)))

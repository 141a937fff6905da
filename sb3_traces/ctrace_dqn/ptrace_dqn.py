"""P-Trace with a neural network: regression on pure actual returns only (Pendrith & Ryan 1996, Fig. 1)."""

from __future__ import annotations

from typing import ClassVar

import torch as th

from sb3_traces.ctrace_dqn.ctrace_dqn import CTraceDQN
from sb3_traces.ctrace_dqn.segment_buffer import SegmentSamples


class PTraceDQN(CTraceDQN):
    """P-Trace with SB3's DQN Q-network: a sampled step's target is its pure discounted return
    ``r_t + gamma r_{t+1} + ... + gamma^{n-1} r_{t+n-1}`` to the end of its episode, and the step
    counts only if every action after it up to a termination was a policy action.

    As the tabular P-Trace drops a segment's traces without an update when a non-policy action
    ends it or the episode is truncated, a sampled step whose segment ends any other way than by
    a termination (a non-policy action, a truncation, the newest stored step) has weight 0 in the
    loss; no bootstrap is ever used, so there is no ``horizon``. For trial-based tasks: on a
    continuing one nothing is learnt.

    Paper: https://dl.acm.org/doi/10.5555/3091696.3091749 (Fig. 1; with a network: ours,
    ``docs/deep_ctrace.md``)

    :param horizon: must stay None (a horizon would cut a return without a bootstrap)
    """

    name: ClassVar[str] = "ptrace_dqn"
    #: no rl-zoo3 settings for the hexapod: pure returns need episodes that terminate, its only truncate
    zoo_not_on: ClassVar[tuple[str, ...]] = ("HexapodContinuous-v0",)
    bootstraps: ClassVar[bool] = False

    def _loss_weights(self, samples: SegmentSamples) -> th.Tensor:
        """1 for a step whose segment ended with a termination, else 0."""
        return samples.dones

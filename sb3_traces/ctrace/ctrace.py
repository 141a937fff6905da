"""C-Trace (Pendrith & Ryan 1996, Sec. 4): actual returns with corrected truncated returns."""

from __future__ import annotations

from typing import ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.ctrace.kernel import c_trace_step
from sb3_traces.policies.q_table import TabularQPolicy


class CTrace(TabularAlgorithm):
    """C-Trace, the paper's new algorithm: P-Trace plus a corrected truncated return (CTR) update
    whenever a non-policy action is chosen, so it also learns in continuing tasks.

    Paper: https://dl.acm.org/doi/10.5555/3091696.3091749 (Sec. 4)

    Each visit's target is the n-step CTR
    ``y = sum_{i<n} gamma^i r_{t+i} + gamma^n max_b Q(s_{t+n}, b)`` with the horizon n as long as
    possible: up to the next non-policy action (eqs. 10-11, bootstrapped from the state that action
    is chosen in), the end of the episode (no bootstrap) or a truncation (bootstrapped from the final
    observation). Experimentation insensitive, like 1-step Q-learning.

    Usage::

        from sb3_traces import CTrace
        model = CTrace("Hexapod-v0", tensorboard_log="runs", verbose=1).learn(10_000)

    The rule in full: ``docs/algorithms.md``, "C-Trace".
    """

    name: ClassVar[str] = "ctrace"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = c_trace_step
    uses_traces: ClassVar[bool] = True
    default_relative_temperature: ClassVar[float] = 0.1  # docs/algorithms.md, "Defaults"

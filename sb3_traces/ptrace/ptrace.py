"""P-Trace (Pendrith & Ryan 1996, Fig. 1): pure actual-return learning of Q."""

from __future__ import annotations

from typing import ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.policies.q_table import TabularQPolicy
from sb3_traces.ptrace.kernel import p_trace_step


class PTrace(TabularAlgorithm):
    """P-Trace: learns Q from direct (Monte Carlo) returns that stay *pure*: a pair's return counts
    only if no non-policy action was taken after it (Pendrith & Ryan 1996, Fig. 1).

    Paper: https://dl.acm.org/doi/10.5555/3091696.3091749

    Each visit in a pure segment applies ``Q <- (1-beta) Q + beta y`` with ``y`` the discounted
    actual return to the end of the episode, done incrementally at rewards, non-policy actions and
    termination only. Experimentation insensitive: it learns the greedy policy's values while
    exploring. **Interpretation:** a truncated episode's traces are dropped without an update, so
    P-Trace is for trial-based (episodic) tasks; use :class:`~sb3_traces.CTrace` for continuing ones.
    The rule in full: ``docs/algorithms.md``, "P-Trace".
    """

    name: ClassVar[str] = "ptrace"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = p_trace_step
    uses_traces: ClassVar[bool] = True
    default_relative_temperature: ClassVar[float] = 0.02  # docs/algorithms.md, "Defaults"
    default_learning_rate: ClassVar[float] = 0.05  # docs/algorithms.md, "Defaults"

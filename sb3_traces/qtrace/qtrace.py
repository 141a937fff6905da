"""Q-Trace (Pendrith & Ryan 1996): P-Trace's actual returns combined with 1-step Q-learning."""

from __future__ import annotations

from typing import ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.policies.q_table import TabularQPolicy
from sb3_traces.qtrace.kernel import q_trace_step


class QTrace(TabularAlgorithm):
    """Q-Trace, the paper's TD / actual-return hybrid.

    Paper: https://dl.acm.org/doi/10.5555/3091696.3091749

    **Interpretation** (the paper gives no pseudo-code): every step the 1-step Q-learning update of
    the pair just taken, plus the P-Trace bookkeeping and terminal update of Fig. 1, starting from Q
    as the TD updates left it; non-policy actions zero the traces, truncation drops them.
    The rule in full: ``docs/algorithms.md``, "Q-Trace".
    """

    name: ClassVar[str] = "qtrace"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = q_trace_step
    uses_traces: ClassVar[bool] = True
    default_relative_temperature: ClassVar[float] = 0.03  # docs/algorithms.md, "Defaults"

"""1-step Q-learning (Watkins 1989), the paper's TD baseline."""

from __future__ import annotations

from typing import ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.policies.q_table import TabularQPolicy
from sb3_traces.qlearning.kernel import q_learning_step


class QLearning(TabularAlgorithm):
    """Tabular 1-step Q-learning: ``Q(s,a) <- (1-beta) Q(s,a) + beta (r + gamma max_b Q(s',b))``.

    Paper: Watkins & Dayan (1992), "Q-learning", https://doi.org/10.1007/BF00992698

    The TD baseline of Pendrith & Ryan (1996); bootstraps from the final observation on truncation
    and uses ``y = r`` at termination (``docs/algorithms.md``, "1-step Q-learning").
    """

    name: ClassVar[str] = "qlearning"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = q_learning_step
    default_relative_temperature: ClassVar[float] = 0.01  # docs/algorithms.md, "Defaults"

"""Watkins' and Peng's Q(lambda), the off-policy TD(lambda) control baselines."""

from __future__ import annotations

from typing import Any, ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.common.validation import check_lambda
from sb3_traces.policies.q_table import TabularQPolicy
from sb3_traces.q_lambda.kernel import Q_LAMBDA_VARIANTS, QLambdaState, allocate_q_lambda_state, q_lambda_step


class QLambda(TabularAlgorithm):
    """Tabular Q(lambda) with accumulating traces, Watkins' (1989) or Peng's (Peng & Williams 1996).

    Paper: Watkins (1989), "Learning from delayed rewards" (PhD thesis, Cambridge); Peng & Williams
    (1996), "Incremental multi-step Q-learning", https://doi.org/10.1023/A:1018076709321

    - ``variant="watkins"``: ``delta = r + gamma max_b Q(s', b) - Q(s, a)``, ``Q += alpha delta e``;
      traces decay by gamma lambda after a greedy action and are **cut** (zeroed) when the next
      action is non-greedy, so it learns the greedy policy's values (Sutton & Barto 1998, Fig. 7.14).
    - ``variant="peng"``: the two-error form, 1-step Q-learning for the current pair plus the TD
      error of ``V = max Q`` passed back along traces that are never cut (Sutton & Barto 1998,
      sec. 7.6).

    Both equal 1-step Q-learning when lambda = 0; termination uses ``y = r``, a truncation
    bootstraps from the final observation, and the traces are cleared at every episode end. Note:
    some libraries' "Q(lambda)" never cuts its traces: that is naive Q(lambda), neither of these.

    :param env: the environment (an id, an Env or a VecEnv); comes first
    :param policy: the policy class or alias; the tabular Q-table by default
    :param lambda_: the trace decay lambda in [0, 1]
    :param variant: ``"watkins"`` or ``"peng"``
    :param learning_rate: alpha in (0, 1], a float or a schedule (None: ``default_learning_rate``,
        0.1, not the paper's 0.5: an accumulating trace reaches 1 / (1 - gamma lambda), and at 0.5 the
        values diverge; docs/algorithms.md, "Defaults")
    """

    name: ClassVar[str] = "q_lambda"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = q_lambda_step
    default_relative_temperature: ClassVar[float] = 0.1  # docs/algorithms.md, "Defaults"
    default_learning_rate: ClassVar[float] = 0.1  # docs/algorithms.md, "Defaults"

    def __init__(
        self,
        env: Any = None,
        policy: Any = "TabularQPolicy",
        lambda_: float = 0.9,
        variant: str = "watkins",
        learning_rate: Any = None,
        **kwargs: Any,
    ) -> None:
        name = type(self).__name__
        self.lambda_ = check_lambda(lambda_, name)
        if variant not in Q_LAMBDA_VARIANTS:
            raise ValueError(f"{name}: variant must be one of {sorted(Q_LAMBDA_VARIANTS)}, got {variant!r}.")
        self.variant = variant
        super().__init__(env, policy, learning_rate=learning_rate, **kwargs)

    def _allocate_learner_state(self, n_envs: int) -> QLambdaState:
        n_states, n_actions = self.policy.q_table.shape
        return allocate_q_lambda_state(n_envs, n_states, n_actions, self.lambda_, Q_LAMBDA_VARIANTS[self.variant])

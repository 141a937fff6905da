"""SARSA(lambda) (Rummery & Niranjan 1994; Sutton 1996), the on-policy TD(lambda) control baseline."""

from __future__ import annotations

from typing import Any, ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.common.validation import check_lambda
from sb3_traces.policies.q_table import TabularQPolicy
from sb3_traces.sarsa_lambda.kernel import SarsaLambdaState, allocate_sarsa_lambda_state, sarsa_lambda_step

TRACE_KINDS = ("accumulating", "replacing")


class SarsaLambda(TabularAlgorithm):
    """Tabular SARSA(lambda) with accumulating or replacing eligibility traces.

    Paper: Rummery & Niranjan (1994), "On-line Q-learning using connectionist systems", Cambridge
    University CUED/F-INFENG/TR 166; replacing traces: Singh & Sutton (1996), Machine Learning 22;
    the algorithm of Sutton & Barto (1998), "Reinforcement Learning: An Introduction", Fig. 7.11::

        delta = r + gamma Q(s', a') - Q(s, a);  e(s, a) += 1 (or <- 1)
        Q += alpha delta e;  e *= gamma lambda

    ``learning_rate`` is alpha; with lambda = 0 it is 1-step SARSA. The update of a step completes at
    the next step, when a' is drawn; at termination ``y = r``; **interpretation:** at a truncation
    (time limit) the last transition bootstraps from ``max_b Q(s', b)`` of the final observation (no
    next action is drawn there). Traces are cleared at every episode end. The study of the paper's
    conclusion compares it with C-Trace.

    :param env: the environment (an id, an Env or a VecEnv); comes first
    :param policy: the policy class or alias; the tabular Q-table by default
    :param lambda_: the trace decay lambda in [0, 1]
    :param trace: ``"accumulating"`` (``e += 1``) or ``"replacing"`` (``e <- 1``)
    :param clear_other_actions: with replacing traces, also set ``e(s, b) <- 0`` for the other
        actions b of the visited state (Singh & Sutton's variant)
    :param learning_rate: alpha in (0, 1], a float or a schedule (None: ``default_learning_rate``,
        0.1, not the paper's 0.5: an accumulating trace grows to 1 / (1 - gamma lambda), 10 at gamma
        0.99 and lambda 0.9, so 0.5 would step up to five times the error and the values diverge;
        docs/algorithms.md, "Defaults")
    """

    name: ClassVar[str] = "sarsa_lambda"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = sarsa_lambda_step
    default_relative_temperature: ClassVar[float] = 0.05  # docs/algorithms.md, "Defaults"
    default_learning_rate: ClassVar[float] = 0.1  # docs/algorithms.md, "Defaults"

    def __init__(
        self,
        env: Any = None,
        policy: Any = "TabularQPolicy",
        lambda_: float = 0.9,
        trace: str = "accumulating",
        clear_other_actions: bool = False,
        learning_rate: Any = None,
        **kwargs: Any,
    ) -> None:
        name = type(self).__name__
        self.lambda_ = check_lambda(lambda_, name)
        if trace not in TRACE_KINDS:
            raise ValueError(f"{name}: trace must be one of {TRACE_KINDS}, got {trace!r}.")
        if clear_other_actions and trace != "replacing":
            raise ValueError(f"{name}: clear_other_actions=True needs trace='replacing' (it clears the traces "
                             "that a replacing visit leaves behind).")
        self.trace = trace
        self.clear_other_actions = bool(clear_other_actions)
        super().__init__(env, policy, learning_rate=learning_rate, **kwargs)

    def _allocate_learner_state(self, n_envs: int) -> SarsaLambdaState:
        n_states, n_actions = self.policy.q_table.shape
        return allocate_sarsa_lambda_state(
            n_envs, n_states, n_actions, self.lambda_, self.trace == "replacing", self.clear_other_actions
        )

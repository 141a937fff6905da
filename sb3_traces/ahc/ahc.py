"""AHC: the adaptive heuristic critic of Barto, Sutton & Anderson (1983), as in Sutton's pole.c."""

from __future__ import annotations

from typing import Any, ClassVar

from sb3_traces.ahc.kernel import AHCState, ahc_step, allocate_ahc_state
from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.policies.actor_critic_table import ActorCriticTablePolicy, actor_critic_act, n_preferences


def _check_decay(value: float, name: str, algorithm: str) -> float:
    """A trace decay must lie in [0, 1) (1 would never forget, and (1 - lambda) would zero the trace)."""
    if not (0.0 <= float(value) < 1.0):
        raise ValueError(
            f"{algorithm}: {name} must be in [0, 1), got {value} (pole.c uses 0.9 for the actor, 0.8 for the critic)."
        )
    return float(value)


class AHC(TabularAlgorithm):
    """Actor-critic with eligibility traces: the ASE/ACE pair of Barto, Sutton & Anderson (1983),
    "Neuronlike adaptive elements that can solve difficult learning control problems", with the
    constants and order of events of Sutton's ``pole.c`` (see ``sb3_traces/ahc/kernel.py``).

    Paper: https://doi.org/10.1109/TSMC.1983.6313077

    The critic learns v by TD(lambda_v) from the internal reinforcement
    ``rhat = r + gamma v(s') - v(s)``; the actor moves its weights by ``alpha rhat e``. Two actions:
    ``P(action 1) = sigmoid(w[s])``; more: softmax over per-action preferences. The actor explores
    by its own probabilities: the base class's exploration parameters (``temperature``,
    ``exploration``, ``epsilon``, ``q_init``, ``relative_temperature``) are accepted and unused.
    In the paper it is a baseline on the pole-and-cart and on the non-Markov problem.

    :param env: the environment (an id, an Env or a VecEnv); comes first
    :param policy: the policy class or alias; ``"ActorCriticTablePolicy"`` (w and v per box)
    :param learning_rate: the critic's learning rate beta in (0, 1] (pole.c: 0.5), float or schedule
    :param actor_learning_rate: the actor's alpha > 0 (pole.c: 1000)
    :param gamma: discount of the critic in [0, 1) (pole.c: 0.95)
    :param actor_trace_decay: lambda_w in [0, 1) (pole.c: 0.9)
    :param critic_trace_decay: lambda_v in [0, 1) (pole.c: 0.8)
    """

    name: ClassVar[str] = "ahc"
    #: no rl-zoo3 settings for the one-action random walk (a prediction problem): the actor needs two actions
    zoo_not_on: ClassVar[tuple[str, ...]] = ("RandomWalk21-v0",)
    policy_aliases: ClassVar = {"ActorCriticTablePolicy": ActorCriticTablePolicy}
    policy: ActorCriticTablePolicy
    step_function: ClassVar = ahc_step
    act_function: ClassVar = actor_critic_act
    ignored_parameters: ClassVar = ("temperature", "exploration", "epsilon", "q_init", "relative_temperature")

    def __init__(
        self,
        env: Any = None,
        policy: Any = "ActorCriticTablePolicy",
        learning_rate: Any = 0.5,
        actor_learning_rate: float = 1000.0,
        gamma: float = 0.95,
        actor_trace_decay: float = 0.9,
        critic_trace_decay: float = 0.8,
        **kwargs: Any,
    ) -> None:
        name = type(self).__name__
        if not float(actor_learning_rate) > 0.0:
            raise ValueError(f"{name}: actor_learning_rate must be > 0, got {actor_learning_rate} (pole.c uses 1000).")
        self.actor_learning_rate = float(actor_learning_rate)
        self.actor_trace_decay = _check_decay(actor_trace_decay, "actor_trace_decay", name)
        self.critic_trace_decay = _check_decay(critic_trace_decay, "critic_trace_decay", name)
        super().__init__(env, policy, learning_rate=learning_rate, gamma=gamma, **kwargs)

    def _build_policy(self) -> ActorCriticTablePolicy:
        return self.policy_class(
            self.observation_space, self.action_space, self.lr_schedule, seed=self._policy_seed, **self.policy_kwargs
        )

    def _allocate_learner_state(self, n_envs: int) -> AHCState:
        return allocate_ahc_state(
            n_envs,
            self.policy.encoder.n_states,
            n_preferences(self.policy.n_actions),
            self.actor_learning_rate,
            self.actor_trace_decay,
            self.critic_trace_decay,
        )

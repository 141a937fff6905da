"""BOXES (Michie & Chambers 1968), the classic trial-length learner of the pole-and-cart."""

from __future__ import annotations

from typing import Any, ClassVar

from sb3_traces.boxes.kernel import BoxesState, allocate_boxes_state, boxes_step
from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.policies.boxes_table import BoxesTablePolicy, boxes_act


class BOXES(TabularAlgorithm):
    """BOXES: Michie & Chambers (1968), "BOXES: an experiment in adaptive control". Each box keeps,
    per action, a life L (steps survived after deciding it) and a usage U (decisions), both aged
    by ``dk``; the global life GL and usage GU give the target ``C0 + C1 GL / GU``. It acts greedily
    on ``(L + K target) / (U + K)`` and learns once per trial, from the trial's length at failure
    (see ``sb3_traces/boxes/kernel.py`` for decisions, truncation and the reward check).

    It learns from trial length, not from rewards: on an environment whose rewards do not make
    "last longer" the objective (a cost per step, a success at the end, mixed-sign outcomes) it
    raises ValueError at the first such reward instead of learning nothing. This is the classic
    one; the paper ran Sammut & Law's variant, :class:`~sb3_traces.BoxesSammutLaw`. A box decides
    its action once, on entry, and holds it for the visit (``sb3_traces/policies/boxes_table.py``).

    Paper: Michie & Chambers (1968), "BOXES: an experiment in adaptive control", Machine
    Intelligence 2, 137-152

    :param env: the environment (an id, an Env or a VecEnv); comes first
    :param policy: the policy class or alias; ``"BoxesTablePolicy"`` (life and usage per box)
    :param dk: forgetting factor in (0, 1] applied to every statistic at each trial end (0.99)
    :param k: weight K > 0 of the global target in a box's value (20)
    :param c0: offset C0 of the target (0)
    :param c1: weight C1 >= 0 of the mean trial length GL / GU in the target (1)
    :param kwargs: the other parameters of
        :class:`~sb3_traces.common.tabular_algorithm.TabularAlgorithm` (``seed``, ``log_interval``,
        ``policy_kwargs``, ``tensorboard_log``, ``verbose``, ...; learning rate, gamma and the
        exploration ones are unused)
    """

    name: ClassVar[str] = "boxes"
    #: rl-zoo3 settings for the pole-and-cart only: BOXES learns from failure signals alone (it
    #: refuses the non-Markov problem's mixed-sign payoffs)
    zoo_only_on: ClassVar[tuple[str, ...]] = ("NoisyCartPoleBoxes-v0",)
    policy_aliases: ClassVar = {"BoxesTablePolicy": BoxesTablePolicy}
    policy: BoxesTablePolicy
    step_function: ClassVar = boxes_step
    act_function: ClassVar = boxes_act
    ignored_parameters: ClassVar = ("learning_rate", "gamma", "temperature", "exploration", "epsilon", "q_init", "relative_temperature")

    def __init__(
        self,
        env: Any = None,
        policy: Any = "BoxesTablePolicy",
        dk: float = 0.99,
        k: float = 20.0,
        c0: float = 0.0,
        c1: float = 1.0,
        **kwargs: Any,
    ) -> None:
        name = type(self).__name__
        if not (0.0 < float(dk) <= 1.0):
            raise ValueError(f"{name}: dk must be in (0, 1], got {dk} (the classic uses 0.99).")
        if not float(k) > 0.0:
            raise ValueError(f"{name}: k must be > 0, got {k} (the classic uses 20).")
        if not float(c1) >= 0.0:
            raise ValueError(f"{name}: c1 must be >= 0, got {c1} (the classic uses 1).")
        self.dk, self.k, self.c0, self.c1 = float(dk), float(k), float(c0), float(c1)
        super().__init__(env, policy, **kwargs)

    def _build_policy(self) -> BoxesTablePolicy:
        return self.policy_class(
            self.observation_space,
            self.action_space,
            self.lr_schedule,
            dk=self.dk,
            k=self.k,
            c0=self.c0,
            c1=self.c1,
            seed=self._policy_seed,
            **self.policy_kwargs,
        )

    def _allocate_learner_state(self, n_envs: int) -> BoxesState:
        return allocate_boxes_state(n_envs, self.policy.life.numel())

    def _reset_learner_state(self) -> None:
        """A fresh trial record, and no box holding a decision from an earlier run of trials."""
        super()._reset_learner_state()
        self.policy.release_decisions()

"""Sammut & Law's BOXES, the paper's pole-and-cart baseline, as a documented reading."""

from __future__ import annotations

from typing import ClassVar

from sb3_traces.boxes.boxes import BOXES
from sb3_traces.boxes_sl.kernel import SammutLawState, allocate_sammut_law_state, sammut_law_step


class BoxesSammutLaw(BOXES):
    """BOXES as Sammut & Law simplified it (Law 1992; Sammut 1994, "Recent progress with BOXES"),
    the variant Pendrith & Ryan (1996) ran. Beside the classic :class:`~sb3_traces.BOXES` it counts
    every step in a box (not only entries), and at a failure only the boxes entered in the trial
    forget (by ``dk``) and add the trial's statistics; the value ``(L + K target) / (U + K)``, the
    higher wins with random ties, a box deciding once per entry. The texts are not at hand, so
    this is a reading of their public descriptions: ``sb3_traces/boxes_sl/kernel.py`` marks each
    choice. Their trials start from a random position: give the env that (``start_state="random"``
    on the cart-pole).

    Paper: Sammut (1994), "Recent progress with BOXES", Machine Intelligence 13

    :param env: the environment (an id, an Env or a VecEnv); comes first
    :param policy: the policy class or alias; ``"BoxesTablePolicy"`` (life and usage per box)
    :param dk: forgetting factor in (0, 1] applied to the statistics of the boxes entered in a failed
        trial (0.99)
    :param k: weight K > 0 of the global target in a box's value (20)
    :param c0: offset C0 of the target (0)
    :param c1: weight C1 >= 0 of the mean trial length GL / GU in the target (1)
    :param kwargs: the other parameters of
        :class:`~sb3_traces.common.tabular_algorithm.TabularAlgorithm` (``seed``, ``log_interval``,
        ``policy_kwargs``, ``tensorboard_log``, ``verbose``, ...; learning rate, gamma and the
        exploration ones are unused)
    """

    name: ClassVar[str] = "boxes_sl"
    step_function: ClassVar = sammut_law_step

    def _allocate_learner_state(self, n_envs: int) -> SammutLawState:
        return allocate_sammut_law_state(n_envs, self.policy.encoder.n_states, self.policy.n_actions)

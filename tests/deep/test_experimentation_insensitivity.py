"""Experimentation insensitivity with a network, as for the tabular rule: exploring half of the time,
the deep trace learners (one-hot observation, linear network, SGD) learn the greedy policy's values
Q*, while SB3's uncorrected 2-step DQN learns a mixture with the exploring behaviour's."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import DQN

from sb3_traces import CTraceDQN, PTraceDQN
from tests.core.tiny_envs import TwoStepMDP
from tests.deep.helpers import linear_tabular_model, q_table_of

GAMMA = 0.9
SETTINGS = dict(
    gamma=GAMMA, learning_rate=0.3, exploration_initial_eps=0.5, exploration_final_eps=0.5, learning_starts=50,
    target_update_interval=50, train_freq=1, batch_size=32, seed=1,
)


def learnt_table(algorithm, **extra) -> np.ndarray:
    model = linear_tabular_model(TwoStepMDP(), algorithm=algorithm, **SETTINGS, **extra)
    return q_table_of(model.learn(1_500))


@pytest.mark.parametrize(("algorithm", "extra"), [(CTraceDQN, {}), (CTraceDQN, {"cut_rule": "training"}), (PTraceDQN, {})])
def test_trace_learners_learn_q_star_while_exploring(algorithm, extra):
    np.testing.assert_allclose(learnt_table(algorithm, **extra), TwoStepMDP.value_iteration(GAMMA), atol=1e-3)


def test_uncorrected_n_step_returns_learn_the_behaviours_values():
    q = learnt_table(DQN, n_steps=2)
    q_star = TwoStepMDP.value_iteration(GAMMA)
    assert q_star[0, 0] - q[0, 0] > 0.2  # the exploring actions' -2 leak into Q(0, 0)

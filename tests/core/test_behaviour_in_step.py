"""The step contract hands the learner the behaviour policy: Expected SARSA, written outside the
package against that contract alone, equals a brute-force Python reference exactly, on the SB3
``learn()`` path and in the compiled runner."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from sb3_traces.common.action_selection import BOLTZMANN, EPSILON_GREEDY
from sb3_traces.runner import run_nonmarkov
from tests.core.expected_sarsa import ExpectedSarsa, reference_expected_value
from tests.core.tiny_envs import RecordSteps

BETA, GAMMA = 0.3, 0.9


class NoisyRing(gym.Env):
    """4 states on a ring, 3 actions (stay, left, right), noisy rewards; ends with probability 0.15."""

    observation_space = spaces.Discrete(4)
    action_space = spaces.Discrete(3)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state = int(self.np_random.integers(4))
        return self.state, {}

    def step(self, action):
        self.state = (self.state + (0, -1, 1)[int(action)]) % 4
        reward = float(self.np_random.normal(self.state - 1.5, 1.0))
        return self.state, reward, bool(self.np_random.random() < 0.15), False, {}


def reference_table(steps, n_states, n_actions, mode, temperature, epsilon):
    """Expected SARSA replayed over the recorded steps in plain Python."""
    q = [[0.0] * n_actions for _ in range(n_states)]
    for s, a, _, r, outcome, s_next in steps:
        y = r if outcome == 1 else r + GAMMA * reference_expected_value(q[s_next], mode, temperature, epsilon)
        q[s][a] += BETA * (y - q[s][a])
    return np.array(q)


@pytest.mark.parametrize("exploration, mode", [("boltzmann", BOLTZMANN), ("epsilon_greedy", EPSILON_GREEDY)])
def test_expected_sarsa_through_learn_equals_the_reference(exploration, mode):
    env = RecordSteps(gym.wrappers.TimeLimit(NoisyRing(), max_episode_steps=6))
    model = ExpectedSarsa(env, seed=3, learning_rate=BETA, gamma=GAMMA, q_init=0.0, temperature=0.7,
                          exploration=exploration, epsilon=0.25)
    model.learn(600)
    steps = env.steps
    assert {outcome for *_, outcome, _ in steps} == {0, 1, 2}, "continuing steps, terminations and truncations"
    expected = reference_table(steps, 4, 3, mode, 0.7, 0.25)
    assert np.array_equal(model.q_table, expected)
    greedy_target = reference_table(steps, 4, 3, -1, 0.7, 0.25)  # the behaviour does change the result
    assert not np.array_equal(model.q_table, greedy_target)


def test_expected_sarsa_in_the_compiled_runner_equals_learn():
    run = run_nonmarkov(ExpectedSarsa, seed=4, trials=300, learning_rate=BETA, gamma=GAMMA, temperature=0.5)
    model = ExpectedSarsa("NonMarkov-v0", seed=4, learning_rate=BETA, gamma=GAMMA, temperature=0.5, q_init=0.0)
    model.learn(600)
    assert np.array_equal(run.table, model.q_table)

"""The paper's central claim: P-Trace, C-Trace (and 1-step Q-learning) learn the greedy policy's
values while exploring heavily; a naive every-visit Monte Carlo learner learns the behaviour's."""

from __future__ import annotations

from typing import ClassVar

import numba
import numpy as np
import pytest

from sb3_traces import CTrace, PTrace, QLearning, QTrace
from sb3_traces.ptrace.kernel import p_trace_step
from tests.core.tiny_envs import TwoStepMDP

GAMMA = 0.9
HEAVY_EXPLORATION = 20.0  # Boltzmann T >> |Q| differences: nearly uniform random behaviour


@numba.njit
def every_visit_monte_carlo_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """P-Trace with every action treated as a policy action: naive every-visit constant-alpha MC."""
    return p_trace_step(q, tr, e, s, a, True, r, outcome, s_next, beta, gamma, behaviour)


class NaiveMonteCarlo(PTrace):
    step_function: ClassVar = every_visit_monte_carlo_step


@pytest.mark.parametrize("algorithm", [PTrace, CTrace, QLearning, QTrace])
def test_learns_the_greedy_policy_values_under_heavy_exploration(algorithm):
    model = algorithm(TwoStepMDP(), learning_rate=0.2, gamma=GAMMA, temperature=HEAVY_EXPLORATION, seed=3)
    model.learn(6_000)
    np.testing.assert_allclose(model.q_table, TwoStepMDP.value_iteration(GAMMA), atol=1e-6)
    assert (model.predict(0, deterministic=True)[0], model.predict(1, deterministic=True)[0]) == (0, 0)


def test_naive_monte_carlo_learns_the_behaviour_policy_instead():
    model = NaiveMonteCarlo(TwoStepMDP(), learning_rate=0.02, gamma=GAMMA, temperature=HEAVY_EXPLORATION, seed=3)
    model.learn(20_000)
    q_star = TwoStepMDP.value_iteration(GAMMA)
    # Q(0,0) tracks the random policy's -gamma/2 = -0.45, far from Q*(0,0) = 0.9; it then prefers
    # the wrong action in state 0.
    assert abs(model.q_table[0, 0] - q_star[0, 0]) > 0.8
    assert model.predict(0, deterministic=True)[0] == 1

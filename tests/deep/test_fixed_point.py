"""With one-hot observations, a linear network and plain SGD, CTraceDQN trained on a fixed replay
buffer converges to the fixed point of tabular C-Trace on the same data.

The data: 300 trials of the paper's non-Markov problem (rewards scaled by 1/4, so that every
residual at the fixed point lies in Huber's quadratic zone, where its gradient is the squared
error's), uniformly random actions, an action flagged as a policy action when it is the greedy
action of a fixed policy. The fixed point of the expected C-Trace update on these data,
``Q(s, a) = mean over the visits of (s, a) of [R + gamma^n max_b Q(s_cut, b)]``, is computed
here by plain iteration; 1-step Q-learning's fixed point on the same data is 0.25 away from it
(the states C and D alias A's and B's pasts), so a learner with 1-step targets fails the test.
"""

from __future__ import annotations

import numpy as np
import pytest

from sb3_traces.common.traces import CONTINUING, TERMINATED, allocate_traces
from sb3_traces.ctrace.kernel import c_trace_step
from sb3_traces.envs.nonmarkov import nonmarkov_step
from tests.deep.helpers import SpacesEnv, Step, fill, linear_tabular_model, q_table_of
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

GAMMA = 0.9
REWARD_SCALE = 0.25
FLAGGING_POLICY = (0, 1, 0, 0)  # greedy action in A, B, C, D
TOLERANCE = 0.02


@pytest.fixture(scope="module")
def steps() -> list[Step]:
    rng = np.random.default_rng(0)
    steps = []
    for _ in range(300):
        state = previous = int(rng.integers(2))
        while True:
            action = int(rng.integers(2))
            next_state, reward, terminated = nonmarkov_step(previous, state, action)
            end = "terminated" if terminated else None
            steps.append(Step(state, action, REWARD_SCALE * reward, action == FLAGGING_POLICY[state], int(next_state), end))
            if terminated:
                break
            previous, state = state, int(next_state)
    return steps


def reference_fixed_point(steps: list[Step], one_step: bool = False) -> np.ndarray:
    """Fixed point of the expected update, by iteration (``one_step``: 1-step Q-learning's)."""
    segments = []  # (return, n, terminated, bootstrap state) of each step, from the definition
    for t in range(len(steps)):
        total, k = 0.0, t
        while True:
            total += GAMMA ** (k - t) * steps[k].reward
            if steps[k].end is not None:
                segments.append((total, k - t + 1, True, None))
                break
            if one_step or not steps[k + 1].policy:
                segments.append((total, k - t + 1, False, steps[k].next_obs))
                break
            k += 1
    q = np.zeros((4, 2))
    for _ in range(300):
        sums, counts = np.zeros((4, 2)), np.zeros((4, 2))
        for step, (total, n, terminated, bootstrap) in zip(steps, segments):
            sums[step.obs, step.action] += total + (0.0 if terminated else GAMMA**n * q[bootstrap].max())
            counts[step.obs, step.action] += 1
        q = np.where(counts > 0, sums / np.maximum(counts, 1), q)
    return q


def test_the_data_tell_ctrace_from_one_step_learning(steps):
    assert np.abs(reference_fixed_point(steps) - reference_fixed_point(steps, one_step=True)).max() > 10 * TOLERANCE


def test_tabular_ctrace_reaches_the_fixed_point(steps):
    """The tabular rule, replaying the trials with a decreasing beta (a check of the reference)."""
    q, traces = np.zeros((4, 2)), allocate_traces(1, 8)
    for epoch in range(100):
        beta = 0.1 / (1 + epoch / 5)
        for s in steps:
            outcome = TERMINATED if s.end else CONTINUING
            c_trace_step(q, traces, 0, s.obs, s.action, s.policy, s.reward, outcome, s.next_obs, beta, GAMMA, BEHAVIOUR)
    np.testing.assert_allclose(q, reference_fixed_point(steps), atol=TOLERANCE)


def test_ctrace_dqn_with_sgd_reaches_the_tabular_fixed_point(steps):
    """Fitted iterations: SGD on sampled batches, the target network synced after each round."""
    model = linear_tabular_model(SpacesEnv(4), gamma=GAMMA, buffer_size=len(steps), seed=0)
    fill(model.replay_buffer, steps)
    for round_ in range(40):
        rate = 1.0 / (1 + round_ / 4)
        model.lr_schedule = lambda _, rate=rate: rate
        model.train(gradient_steps=20, batch_size=256)
        model.q_net_target.load_state_dict(model.q_net.state_dict())
    np.testing.assert_allclose(q_table_of(model), reference_fixed_point(steps), atol=TOLERANCE)

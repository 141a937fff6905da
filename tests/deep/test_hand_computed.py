"""C-Trace's regression targets on a replay buffer, computed by hand: cuts before non-policy actions,
bootstrap at the cut, truncation from the final observation, no bootstrap after a termination,
the horizon, the newest stored step, the ring's wrap-around and several envs."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_traces import CTraceDQN, PTraceDQN
from sb3_traces.ctrace_dqn import SegmentReplayBuffer
from tests.deep.helpers import SpacesEnv, Step, fill, linear_tabular_model

GAMMA = 0.5
#: Q_target(s, 0) = s, Q_target(s, 1) = s - 1, so max_b Q_target(s, b) = s
Q0 = np.array([[s, s - 1.0] for s in range(10)])

STEPS = [
    Step(0, 0, 1.0, True, 1),
    Step(1, 1, 2.0, True, 2),
    Step(2, 0, 3.0, False, 3),  # non-policy: ends the segment of steps 0-1, starts its own
    Step(3, 1, 4.0, True, 4, "terminated"),
    Step(5, 0, 5.0, True, 6),
    Step(6, 1, 6.0, True, 7),
    Step(7, 0, 7.0, True, 8, "truncated"),  # final observation 8
    Step(9, 1, 8.0, False, 0),  # the newest step: its episode goes on
]

#: y_t by hand, unbounded segments (gamma 1/2)
UNBOUNDED_TARGETS = [
    1 + 0.5 * 2 + 0.25 * 2,  # steps 0, 1; cut before step 2: bootstrap max Q(s2) = 2
    2 + 0.5 * 2,  # step 1; cut before step 2
    3 + 0.5 * 4,  # steps 2, 3; terminated: no bootstrap
    4.0,
    5 + 0.5 * 6 + 0.25 * 7 + 0.125 * 8,  # steps 4-6; truncated: bootstrap the final observation 8
    6 + 0.5 * 7 + 0.25 * 8,
    7 + 0.5 * 8,
    8 + 0.5 * 0,  # newest step: bootstrap its next observation 0
]
UNBOUNDED_LENGTHS = [2, 1, 2, 1, 3, 2, 1, 1]


def filled_model(algorithm=CTraceDQN, **kwargs):
    model = linear_tabular_model(SpacesEnv(10), Q0, algorithm=algorithm, gamma=GAMMA, buffer_size=16, **kwargs)
    fill(model.replay_buffer, STEPS)
    return model


def all_samples(model):
    buffer = model.replay_buffer
    starts, envs = np.arange(len(STEPS)), np.zeros(len(STEPS), dtype=np.int64)
    return buffer.segment_samples(starts, envs, buffer.segment_lengths(starts, envs))


def test_targets_unbounded():
    model = filled_model()
    samples = all_samples(model)
    assert samples.lengths.tolist() == UNBOUNDED_LENGTHS
    np.testing.assert_allclose(model.regression_targets(samples).numpy().ravel(), UNBOUNDED_TARGETS, rtol=1e-6)
    assert samples.dones.numpy().ravel().tolist() == [0, 0, 1, 1, 0, 0, 0, 0]
    assert samples.next_observations.numpy().ravel().tolist() == [2, 2, 4, 4, 8, 8, 8, 0]


def test_horizon_cuts_and_bootstraps():
    model = filled_model(horizon=2)
    targets = model.regression_targets(all_samples(model)).numpy().ravel()
    expected = list(UNBOUNDED_TARGETS)
    expected[4] = 5 + 0.5 * 6 + 0.25 * 7  # steps 4-5, then bootstrap max Q(s7) = 7
    np.testing.assert_allclose(targets, expected, rtol=1e-6)


def test_horizon_one_is_the_one_step_target():
    model = filled_model(horizon=1)
    targets = model.regression_targets(all_samples(model)).numpy().ravel()
    one_step = [s.reward + (0.0 if s.end == "terminated" else GAMMA * s.next_obs) for s in STEPS]
    np.testing.assert_allclose(targets, one_step, rtol=1e-6)


def test_ptrace_uses_only_segments_that_end_with_a_termination():
    model = filled_model(PTraceDQN)
    samples = all_samples(model)
    assert model._loss_weights(samples).numpy().ravel().tolist() == [0, 0, 1, 1, 0, 0, 0, 0]
    np.testing.assert_allclose(model.regression_targets(samples).numpy().ravel()[2:4], [5.0, 4.0])


def test_an_add_without_a_flag_counts_as_non_policy():
    model = filled_model()
    buffer = model.replay_buffer
    buffer.add(np.array([0]), np.array([1]), np.array([0]), np.array([1.0]), np.array([False]), [{}])
    assert not buffer.policy_actions[len(STEPS), 0]
    assert buffer.segment_lengths(np.array([7]), np.array([0])).tolist() == [1]


def test_ring_wrap_and_two_envs():
    """Six steps in a ring of four: the oldest two are overwritten and segments run from position 3
    across the end of the array to the newest step at position 1, never into older data."""
    buffer = SegmentReplayBuffer(8, spaces.Box(-1, 1, (1,)), spaces.Discrete(2), n_envs=2, gamma=GAMMA, device="cpu")
    policy = {0: [True] * 6, 1: [True, True, True, True, False, True]}
    for step in range(6):
        buffer.add(np.zeros((2, 1)), np.full((2, 1), step), np.zeros((2, 1)), np.array([step + 1.0, 10.0 * (step + 1)]),
                   np.zeros(2), [{}, {}])
        buffer.mark_newest_policy_actions(np.array([policy[0][step], policy[1][step]]))
    assert buffer.full and buffer.newest_position == 1
    positions = np.array([2, 3, 0, 1] * 2)  # steps 2, 3, 4, 5 of env 0, then of env 1
    envs = np.repeat([0, 1], 4)
    lengths = buffer.segment_lengths(positions, envs)
    assert lengths.tolist() == [4, 3, 2, 1, 2, 1, 2, 1]
    samples = buffer.segment_samples(positions, envs, lengths)
    np.testing.assert_allclose(
        samples.rewards.numpy().ravel(),
        [3 + 0.5 * 4 + 0.25 * 5 + 0.125 * 6, 4 + 0.5 * 5 + 0.25 * 6, 5 + 0.5 * 6, 6,
         30 + 0.5 * 40, 40, 50 + 0.5 * 60, 60],
    )
    assert samples.next_observations.numpy().ravel().tolist() == [5, 5, 5, 5, 3, 3, 5, 5]
    np.testing.assert_allclose(samples.discounts.numpy().ravel(), GAMMA ** lengths)


@pytest.mark.parametrize("horizon", [0, -1, 2.5, True])
def test_bad_horizon_is_refused(horizon):
    with pytest.raises(ValueError, match="horizon must be a whole number"):
        CTraceDQN("MlpPolicy", SpacesEnv(3), horizon=horizon)


def test_judged_rule_matches_hand_flags():
    """Re-judging against a network whose greedy action is 0 everywhere: actions 1 are non-policy."""
    model = filled_model(cut_rule="training")
    buffer = model.replay_buffer
    starts, envs = np.arange(len(STEPS)), np.zeros(len(STEPS), dtype=np.int64)
    lengths = buffer.judged_segment_lengths(starts, envs, lambda obs: th.zeros(len(obs), dtype=th.long))
    # actions 0,1,0,1 | 0,1,0 | 1: a segment ends before every action 1 and at episode ends
    assert lengths.tolist() == [1, 2, 1, 1, 1, 2, 1, 1]


def test_rewards_are_normalised_step_by_step_under_vec_normalize():
    """With VecNormalize, each reward is scaled before the sum (as DQN's 1-step target scales its one)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    env = VecNormalize(make_vec_env("CartPole-v1", n_envs=1), norm_obs=False)
    env.ret_rms.var[...] = 4.0 - env.epsilon  # rewards divided by 2
    buffer = SegmentReplayBuffer(4, spaces.Box(-1, 1, (1,)), spaces.Discrete(2), gamma=GAMMA, device="cpu")
    for reward in (2.0, 6.0):
        buffer.add(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.array([reward]), np.zeros(1), [{}])
        buffer.mark_newest_policy_actions(np.array([True]))
    starts, envs = np.array([0]), np.array([0])
    samples = buffer.segment_samples(starts, envs, buffer.segment_lengths(starts, envs), env)
    np.testing.assert_allclose(samples.rewards.numpy().ravel(), [1.0 + GAMMA * 3.0], rtol=1e-6)

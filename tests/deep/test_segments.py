"""The segment rule on a ring buffer with several envs, against a reference that walks each env's
steps in time order; re-judging the cuts against a network gives the stored rule's segments when
the stored flags came from the same greedy choice; the flags stored while acting; a segment that
could not end is an error."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st

from sb3_traces import CTraceDQN
from sb3_traces.ctrace_dqn import SegmentReplayBuffer
from sb3_traces.ctrace_dqn.segments import UNBOUNDED, segment_lengths
from tests.core.tiny_envs import TwoStepMDP
from tests.deep.helpers import linear_tabular_model


def greedy_of(observations: th.Tensor) -> th.Tensor:
    """A fixed 'network': action 1 where the observation is positive, else 0."""
    return (observations[:, 0] > 0).long()


@st.composite
def stored_steps(draw):
    """A buffer's worth of steps: size, envs, and per step (episode end, action, observation)."""
    size, n_envs = draw(st.integers(1, 8)), draw(st.integers(1, 3))
    n_steps = draw(st.integers(1, 20))
    ends = draw(st.lists(st.lists(st.booleans(), min_size=n_envs, max_size=n_envs), min_size=n_steps, max_size=n_steps))
    actions = draw(st.lists(st.lists(st.integers(0, 1), min_size=n_envs, max_size=n_envs), min_size=n_steps, max_size=n_steps))
    obs = draw(st.lists(st.lists(st.sampled_from([-1.0, 1.0]), min_size=n_envs, max_size=n_envs), min_size=n_steps, max_size=n_steps))
    return size, n_envs, np.array(ends), np.array(actions), np.array(obs), draw(st.sampled_from([None, 1, 2, 5]))


def build(size, n_envs, ends, actions, obs, horizon, judge_chunk=16):
    buffer = SegmentReplayBuffer(size * n_envs, spaces.Box(-1, 1, (1,)), spaces.Discrete(2), n_envs=n_envs,
                                 horizon=horizon, judge_chunk=judge_chunk, device="cpu")
    for t in range(len(ends)):
        buffer.add(obs[t][:, None], obs[t][:, None], actions[t][:, None], np.zeros(n_envs), ends[t].astype(float),
                   [{} for _ in range(n_envs)])
        buffer.mark_newest_policy_actions(actions[t] == greedy_of(th.as_tensor(obs[t][:, None])).numpy())
    return buffer


def reference_length(t, e, ends, policy, horizon):
    """Segment length of step ``t`` of env ``e``, walking the steps in time order."""
    n = 1
    while not ends[t, e] and t + 1 < len(ends) and n != (horizon or 0):
        t += 1
        if not policy[t, e]:
            break
        n += 1
    return n


@settings(max_examples=200)
@given(stored_steps(), st.integers(1, 5))
def test_segment_lengths_match_time_order_reference(steps, judge_chunk):
    size, n_envs, ends, actions, obs, horizon = steps
    buffer = build(size, n_envs, ends, actions, obs, horizon, judge_chunk)
    n_steps = len(ends)
    kept = range(max(0, n_steps - size), n_steps)  # the steps the ring still holds
    policy = actions == (obs > 0)
    starts = np.array([t % size for t in kept for _ in range(n_envs)])
    envs = np.array([e for _ in kept for e in range(n_envs)])
    expected = [reference_length(t, e, ends, policy, horizon) for t in kept for e in range(n_envs)]
    assert buffer.segment_lengths(starts, envs).tolist() == expected
    assert buffer.judged_segment_lengths(starts, envs, greedy_of).tolist() == expected


def test_flags_stored_while_acting_are_the_greedy_action_of_the_moment():
    """No training (learning_starts beyond the run), so the network of the moment is the final one."""
    model = CTraceDQN("MlpPolicy", "CartPole-v1", learning_starts=10_000, exploration_fraction=0.5, seed=0, device="cpu")
    model.learn(400)
    buffer = model.replay_buffer
    with th.no_grad():
        greedy = model.q_net(th.as_tensor(buffer.observations[:400, 0])).argmax(dim=1).numpy()
    flags = buffer.policy_actions[:400, 0]
    np.testing.assert_array_equal(flags, buffer.actions[:400, 0, 0] == greedy)
    assert 0 < flags.sum() < 400


def test_a_tied_other_action_is_non_policy():
    """All Q equal (a zero network): the policy action is action 0, the lowest index, as the tabular rule."""
    model = linear_tabular_model(TwoStepMDP(), learning_starts=10_000, seed=0)
    model.learn(200)
    buffer = model.replay_buffer
    np.testing.assert_array_equal(buffer.policy_actions[:200, 0], buffer.actions[:200, 0, 0] == 0)


@pytest.mark.parametrize("newest", [4, -1])
def test_a_segment_that_cannot_end_is_an_error_not_a_hang(newest):
    """No episode end, no non-policy action, no horizon: only the newest step stops a segment; a
    newest position off the ring used to loop for ever."""
    ends, policy = np.zeros((4, 1), dtype=np.float32), np.ones((4, 1), dtype=bool)
    starts, envs = np.array([0]), np.array([0])
    with pytest.raises(ValueError, match="no segment end within one lap of the ring"):
        segment_lengths(ends, policy, starts, envs, newest, UNBOUNDED, True)
    assert segment_lengths(ends, policy, starts, envs, 3, UNBOUNDED, True).tolist() == [4]  # the whole ring


@pytest.mark.parametrize("judge_chunk", [0, -2, 1.5])
def test_judge_chunk_below_one_step_is_refused(judge_chunk):
    """A chunk of 0 steps would judge nothing and never close a segment."""
    with pytest.raises(ValueError, match="judge_chunk must be a whole number of steps >= 1"):
        SegmentReplayBuffer(8, spaces.Box(-1, 1, (1,)), spaces.Discrete(2), judge_chunk=judge_chunk, device="cpu")

"""The policy-action rule: the greedy action with ties broken by the lowest index is the only
policy action; any other action, a tied one included, is non-policy."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces import ALGOS, CTrace
from sb3_traces.common.action_selection import greedy_action, is_policy_action, q_table_act

# rows with many ties: values drawn from a handful of levels
tied_rows = st.lists(st.sampled_from([-1.0, 0.0, 0.5]), min_size=1, max_size=6).map(np.array)


def test_only_the_first_of_tied_actions_is_a_policy_action():
    row = np.zeros(3)
    assert [bool(is_policy_action(row, a)) for a in range(3)] == [True, False, False]
    row = np.array([0.0, 2.0, 2.0, 1.0])
    assert [bool(is_policy_action(row, a)) for a in range(4)] == [False, True, False, False]


@given(row=tied_rows)
def test_exactly_one_policy_action_per_state_and_it_is_what_predict_picks(row):
    flags = [bool(is_policy_action(row, a)) for a in range(row.size)]
    assert sum(flags) == 1
    assert flags.index(True) == greedy_action(row) == int(np.argmax(row))


@pytest.mark.parametrize("name", ["ctrace", "ptrace", "qtrace", "qlearning", "q_lambda"])
def test_on_a_tied_table_predict_takes_action_0_and_sampling_another_is_non_policy(name):
    model = ALGOS[name]("NonMarkov-v0", seed=0)
    model.q_table[:] = 0.0  # every action tied in every state
    for state in range(model.q_table.shape[0]):
        assert int(model.predict(state, deterministic=True)[0]) == 0
        action, flag = q_table_act(model.q_table, state, 0, 1.0, 0.0, 0.999)  # Boltzmann, u near 1: the last action
        assert action == model.q_table.shape[1] - 1
        assert not flag


def test_ctrace_learns_on_a_continuing_task_without_a_time_limit():
    """All Q start equal: with ties counted as policy actions no segment would ever end here and
    the table would never change (the hexapod has no terminal state)."""
    env = gym.make("Hexapod-v0").unwrapped
    model = CTrace(env, seed=0, temperature=30.0, gamma=0.9)
    model.learn(2_000)
    assert model._n_updates > 0
    assert np.count_nonzero(model.q_table) > 20

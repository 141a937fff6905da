"""On a one-hot observation with a linear network, the deep learners' targets are the tabular
learners' own: the tabular C-Trace / P-Trace rule (``sb3_traces.common.traces``, driven with the
same policy flags) with beta = 1 writes each pair's target into the table, and CTraceDQN's
``regression_targets`` must give the same number for every stored step.

Each step has its own state (a chain), so no state is revisited: the tabular rule's bootstraps
read rows not yet updated, i.e. the same fixed Q the deep learner's target network holds.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sb3_traces import CTraceDQN, PTraceDQN
from sb3_traces.common.traces import CONTINUING, TERMINATED, TRUNCATED, allocate_traces
from sb3_traces.ctrace.kernel import c_trace_step
from sb3_traces.ptrace.kernel import p_trace_step
from tests.deep.helpers import SpacesEnv, Step, fill, linear_tabular_model
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

N_ACTIONS = 2

episode = st.tuples(
    st.lists(st.tuples(st.integers(0, N_ACTIONS - 1), st.floats(-1, 1), st.booleans()), min_size=1, max_size=6),
    st.sampled_from(["terminated", "truncated"]),
)


def chain_steps(episodes) -> tuple[list[Step], int]:
    """The episodes as stored steps, every observation a fresh state (a truncation's final
    observation too); returns the steps and the number of states."""
    steps, state = [], 0
    for actions, end in episodes:
        for i, (action, reward, policy) in enumerate(actions):
            last = i == len(actions) - 1
            steps.append(Step(state, action, reward, policy, state + 1, end if last else None))
            state += 1
        if end == "truncated":
            state += 1  # the final observation, never acted in
    return steps, state + 1


def tabular_targets(step_function, steps: list[Step], q0: np.ndarray, gamma: float) -> np.ndarray:
    """Run the tabular rule over ``steps`` with beta = 1; the table afterwards."""
    q = q0.copy()
    traces = allocate_traces(1, q.size)
    outcomes = {None: CONTINUING, "terminated": TERMINATED, "truncated": TRUNCATED}
    for s in steps:
        step_function(q, traces, 0, s.obs, s.action, s.policy, s.reward, outcomes[s.end], s.next_obs, 1.0, gamma, BEHAVIOUR)
    return q


def deep_targets(algorithm, steps: list[Step], q0: np.ndarray, gamma: float):
    model = linear_tabular_model(SpacesEnv(q0.shape[0], N_ACTIONS), q0, algorithm=algorithm, gamma=gamma, buffer_size=len(steps))
    fill(model.replay_buffer, steps)
    buffer = model.replay_buffer
    starts, envs = np.arange(len(steps)), np.zeros(len(steps), dtype=np.int64)
    samples = buffer.segment_samples(starts, envs, buffer.segment_lengths(starts, envs))
    return model, samples, model.regression_targets(samples).numpy().ravel()


@given(st.lists(episode, min_size=1, max_size=5), st.floats(0.0, 0.99), st.integers(0, 2**31 - 1))
def test_ctrace_targets_equal_the_tabular_rules(episodes, gamma, seed):
    steps, n_states = chain_steps(episodes)
    q0 = np.random.default_rng(seed).uniform(-1, 1, (n_states, N_ACTIONS))
    q_tab = tabular_targets(c_trace_step, steps, q0, gamma)
    _, _, targets = deep_targets(CTraceDQN, steps, q0, gamma)
    expected = [q_tab[s.obs, s.action] for s in steps]
    np.testing.assert_allclose(targets, expected, rtol=1e-5, atol=1e-5)


@given(st.lists(episode, min_size=1, max_size=5), st.floats(0.0, 0.99), st.integers(0, 2**31 - 1))
def test_ptrace_targets_and_weights_equal_the_tabular_rules(episodes, gamma, seed):
    """P-Trace updates exactly the pairs whose segment ends with a termination, with the pure return."""
    steps, n_states = chain_steps(episodes)
    q0 = np.random.default_rng(seed).uniform(-1, 1, (n_states, N_ACTIONS))
    q_tab = tabular_targets(p_trace_step, steps, q0, gamma)
    model, samples, targets = deep_targets(PTraceDQN, steps, q0, gamma)
    used = model._loss_weights(samples).numpy().ravel().astype(bool)
    for step, target, is_used in zip(steps, targets, used):
        if is_used:
            np.testing.assert_allclose(target, q_tab[step.obs, step.action], rtol=1e-5, atol=1e-5)
        else:
            assert q_tab[step.obs, step.action] == q0[step.obs, step.action]

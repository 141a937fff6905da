"""Each trace rule's incremental Fig.-1 bookkeeping equals its definition (tests/core/reference.py).

Random small tabular trajectories (hypothesis) through the compiled step functions and the
reference side by side: several environments sharing one table, tables that start non-zero and
tied, rewards of both signs and zeros, terminations and truncations, a learning rate that changes
from step to step (a schedule), and actions that are mostly the greedy one. Whether an action is a
policy action is decided by the reference from its own Q (first maximal action, judged before the
update); the package's rule must agree on the kernel's table, and that flag drives the kernel, as
in ``learn()``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, reject, settings
from hypothesis import strategies as st

from sb3_traces.common.action_selection import is_policy_action
from sb3_traces.common.traces import allocate_traces
from sb3_traces.ctrace.kernel import c_trace_step
from sb3_traces.ptrace.kernel import p_trace_step
from sb3_traces.qlearning.kernel import q_learning_step
from sb3_traces.qtrace.kernel import q_trace_step
from tests.core.reference import CONTINUING, TERMINATED, TRUNCATED, ReferenceLearner
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

RULES = {"ptrace": p_trace_step, "ctrace": c_trace_step, "qtrace": q_trace_step, "qlearning": q_learning_step}
#: values that make ties: most rows of a table start (and many stay) tied
TIE_LEVELS = [0.0, 0.0, 1.0, -1.0, 0.5]


@st.composite
def trajectories(draw):
    n_states = draw(st.integers(1, 4))
    n_actions = draw(st.integers(1, 3))
    n_envs = draw(st.integers(1, 3))
    start = draw(st.sampled_from(["zeros", "tie levels", "floats"]))
    level = {"zeros": st.just(0.0), "tie levels": st.sampled_from(TIE_LEVELS), "floats": st.floats(-2, 2)}[start]
    q0 = np.array(draw(st.lists(level, min_size=n_states * n_actions, max_size=n_states * n_actions)))
    betas = draw(st.lists(st.sampled_from([1.0, 0.5, 0.1]) | st.floats(0.01, 1.0), min_size=1, max_size=3))
    step = st.tuples(
        st.integers(0, n_envs - 1),  # which env acts (envs interleave as in a VecEnv)
        st.integers(0, n_states - 1),
        st.none() | st.none() | st.integers(0, n_actions - 1),  # None: the greedy action (the common case)
        st.sampled_from([0.0, 0.0, 1.0, -1.0, 0.5, -2.25]) | st.floats(-3, 3, allow_nan=False),
        st.sampled_from([CONTINUING] * 8 + [TERMINATED, TRUNCATED]),
        st.integers(0, n_states - 1),
        st.sampled_from(betas),  # the learning rate of this step: a schedule that jumps between values
    )
    length = draw(st.integers(1, 120))  # drawn first: a plain list strategy keeps lists a few steps long
    steps = draw(st.lists(step, min_size=length, max_size=length))
    gamma = draw(st.sampled_from([0.0, 0.9, 0.5]) | st.floats(0.0, 0.999))
    return q0.reshape(n_states, n_actions), n_envs, steps, gamma


def run_side_by_side(rule, q0, n_envs, steps, gamma):
    """Step the kernel and the reference together; compare the tables after every step."""
    q = q0.copy()
    traces = allocate_traces(n_envs, q.size)
    reference = ReferenceLearner(rule, q0, n_envs, gamma)
    tolerance = 1e-9 * max(1.0, float(np.abs(q0).max(initial=0.0)))
    for e, s, choice, r, outcome, s_next, beta in steps:
        a = reference.greedy_action(s) if choice is None else choice
        is_policy = bool(is_policy_action(q[s], a))  # the package's rule, on the kernel's table before the update
        if is_policy != reference.is_policy(s, a):
            # Only a near-tie that rounding decided differently may explain a disagreement (the two
            # compute the same values in different orders): on identical rows the rule is wrong.
            rounding = not np.array_equal(q[s], reference.q[s]) and abs(q[s, a] - q[s].max()) <= tolerance
            assert rounding, f"policy flag of action {a} in {q[s]}: {is_policy}, by the definition {not is_policy}"
            reject()
        RULES[rule](q, traces, e, s, a, is_policy, r, outcome, s_next, beta, gamma, BEHAVIOUR)
        reference.step(e, s, a, r, outcome, s_next, beta)
        np.testing.assert_allclose(q, reference.q, rtol=1e-10, atol=tolerance)
    return q


@pytest.mark.parametrize("rule", sorted(RULES))
@settings(max_examples=150)
@given(case=trajectories())
@example(  # tied zeros: action 0 is the policy action, action 1 (tied) a non-policy one that ends the segment
    case=(np.zeros((2, 2)), 1, [(0, 0, None, 1.0, CONTINUING, 1, 0.5), (0, 1, 1, 0.0, CONTINUING, 0, 0.5),
                                (0, 0, None, 2.0, TERMINATED, 0, 0.5)], 0.9),
)
@example(  # the learning rate moves inside a segment: the segment keeps 0.5, Q-Trace's 1-step update takes 0.1
    case=(np.array([[1.0, 0.0], [0.0, 0.0]]), 1,
          [(0, 0, None, 1.0, CONTINUING, 1, 0.5), (0, 1, None, 0.0, CONTINUING, 0, 0.1),
           (0, 0, None, 2.0, TERMINATED, 0, 0.1)], 0.9),
)
def test_incremental_rule_equals_definition(rule, case):
    run_side_by_side(rule, *case)


def test_ctrace_bootstraps_from_the_state_of_the_non_policy_action():
    """Hand-checked case: the CTR target uses max_b Q(s', b) of the non-policy action's state."""
    q = np.array([[0.0, 0.0], [3.0, 7.0]])
    traces = allocate_traces(1, q.size)
    beta, gamma = 0.5, 0.9
    c_trace_step(q, traces, 0, 0, 0, True, 1.0, 0, 1, beta, gamma, BEHAVIOUR)  # (0,0) visited, r = 1
    c_trace_step(q, traces, 0, 1, 0, False, 0.0, 0, 0, beta, gamma, BEHAVIOUR)  # non-policy action in state 1
    # y(0,0) = 1 + 0.9 * max(3, 7) = 7.3;  Q = 0.5 * 0 + 0.5 * 7.3
    assert q[0, 0] == pytest.approx(3.65, abs=1e-12)


def test_ptrace_drops_a_segment_cut_by_a_non_policy_action():
    q = np.zeros((2, 2))
    traces = allocate_traces(1, q.size)
    p_trace_step(q, traces, 0, 0, 0, True, 1.0, 0, 1, 0.5, 0.9, BEHAVIOUR)
    p_trace_step(q, traces, 0, 1, 1, False, 5.0, 1, 0, 0.5, 0.9, BEHAVIOUR)  # non-policy, then terminal
    # (0,0)'s return is impure: no update; (1,1) starts a new segment and gets y = 5.
    assert q[0, 0] == 0.0 and q[1, 1] == pytest.approx(2.5)


def test_a_segment_keeps_its_beta_and_q_trace_steps_at_the_current_one():
    """Steps (0,0) r=1 at beta 0.5, then (1,0) r=0 and (0,0) r=2 (terminal) at beta 0.1, gamma 0.9,
    Q = 0, every action greedy (action 0 of a tied row). One segment, started at beta 0.5.
    Returns: y = 1 + 0.81*2 = 2.62 for the first visit of (0,0), 1.8 for (1,0), 2 for the second.
    P-Trace, visit order, all at 0.5: Q(0,0) = 1.31, Q(1,0) = 0.9, Q(0,0) = 0.655 + 1 = 1.655.
    Q-Trace: 1-step updates at the step's beta: Q(0,0) = 0.5, Q(1,0) = 0.1*0.9*0.5 = 0.045,
    Q(0,0) = 0.9*0.5 + 0.1*2 = 0.65; then the segment at 0.5 from there: Q(0,0) = 0.325 + 1.31 = 1.635,
    Q(1,0) = 0.0225 + 0.9 = 0.9225, Q(0,0) = 0.8175 + 1 = 1.8175."""
    steps = [(0, 0, 1.0, CONTINUING, 1, 0.5), (1, 0, 0.0, CONTINUING, 0, 0.1), (0, 0, 2.0, TERMINATED, 0, 0.1)]
    expected = {"ptrace": [[1.655, 0.0], [0.9, 0.0]], "qtrace": [[1.8175, 0.0], [0.9225, 0.0]]}
    for rule, table in expected.items():
        q = np.zeros((2, 2))
        traces = allocate_traces(1, q.size)
        for s, a, r, outcome, s_next, beta in steps:
            assert is_policy_action(q[s], a)
            RULES[rule](q, traces, 0, s, a, True, r, outcome, s_next, beta, 0.9, BEHAVIOUR)
        np.testing.assert_allclose(q, table, rtol=0, atol=1e-12, err_msg=rule)

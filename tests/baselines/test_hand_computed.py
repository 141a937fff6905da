"""Each baseline rule against a step computed by hand on a tiny MDP (the numbers are in the tests).

The kernels are called directly, exactly as the learn() loop calls them: (s, a, is_policy, r,
outcome, s') per step, one env (e = 0).
"""

from __future__ import annotations

import numpy as np
import pytest

from sb3_traces.ahc.kernel import ahc_step, allocate_ahc_state
from sb3_traces.boxes.kernel import allocate_boxes_state, boxes_step
from sb3_traces.boxes_sl.kernel import allocate_sammut_law_state, sammut_law_step
from sb3_traces.common.action_selection import BOLTZMANN, GREEDY
from sb3_traces.common.traces import CONTINUING, TERMINATED, TRUNCATED
from sb3_traces.policies.actor_critic_table import ActorCriticTable, actor_critic_act
from sb3_traces.policies.boxes_table import BoxesTable, boxes_act, boxes_value
from sb3_traces.q_lambda.kernel import PENG, WATKINS, allocate_q_lambda_state, q_lambda_step
from sb3_traces.sarsa_lambda.kernel import allocate_sarsa_lambda_state, sarsa_lambda_step
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

ALPHA, GAMMA, LAMBDA = 0.5, 0.9, 0.8  # gamma * lambda = 0.72


def start_q():
    return np.array([[1.0, 0.0], [0.5, 2.0]])


# ---------------------------------------------------------------- SARSA(lambda)
@pytest.mark.parametrize(
    "replacing, clearing, q00",
    [(False, False, 1.6984), (True, False, 1.6984), (True, True, 1.18)],
)
def test_sarsa_lambda_by_hand(replacing, clearing, q00):
    """Episode (0,0) r=1 -> (1,1) r=0 -> (0,1) r=2 -> end.

    Step 2 completes (0,0): delta = 1 + 0.9*2 - 1 = 1.8, Q(0,0) = 1.9.
    Step 3 completes (1,1) with a' = (0,1): delta = 0 + 0.9*0 - 2 = -2: Q(1,1) = 1, Q(0,0) -= 0.5*2*0.72
    = 1.18; then the terminal (0,1): delta = 2 - 0 = 2: Q(0,1) = 1, Q(1,1) += 0.72 -> 1.72, and
    Q(0,0) += 0.5184 -> 1.6984, unless "clearing" zeroed e(0,0) when state 0 was visited again.
    """
    q = start_q()
    tr = allocate_sarsa_lambda_state(1, 2, 2, LAMBDA, replacing, clearing)
    sarsa_lambda_step(q, tr, 0, 0, 0, True, 1.0, CONTINUING, 1, ALPHA, GAMMA, BEHAVIOUR)
    np.testing.assert_array_equal(q, start_q())  # the update waits for a'
    sarsa_lambda_step(q, tr, 0, 1, 1, True, 0.0, CONTINUING, 0, ALPHA, GAMMA, BEHAVIOUR)
    assert q[0, 0] == pytest.approx(1.9, abs=1e-12)
    sarsa_lambda_step(q, tr, 0, 0, 1, True, 2.0, TERMINATED, 1, ALPHA, GAMMA, BEHAVIOUR)
    np.testing.assert_allclose(q, [[q00, 1.0], [0.5, 1.72]], atol=1e-12)
    assert tr.n_active[0] == 0 and not tr.pending[0] and not tr.trace.any()


def test_sarsa_truncation_bootstraps_from_the_greedy_value():
    """Truncated after (1,0) r=0 at s' = 1: y = 0 + 0.9 * max(0.5, 2) = 1.8, Q(1,0) = 0.5*0.5 + 0.9."""
    q = start_q()
    tr = allocate_sarsa_lambda_state(1, 2, 2, LAMBDA, False, False)
    sarsa_lambda_step(q, tr, 0, 1, 0, True, 0.0, TRUNCATED, 1, ALPHA, GAMMA, BEHAVIOUR)
    assert q[1, 0] == pytest.approx(1.15, abs=1e-12)
    assert not tr.pending[0]


# ---------------------------------------------------------------- Watkins' and Peng's Q(lambda)
TRAJECTORY = [  # (s, a, is_policy, r, outcome, s'): the middle action is non-greedy (Q(1,0) < Q(1,1))
    (0, 0, True, 1.0, CONTINUING, 1),
    (1, 0, False, 0.0, CONTINUING, 0),
    (0, 0, True, -1.0, TERMINATED, 0),
]


def run_q_lambda(variant):
    q = start_q()
    tr = allocate_q_lambda_state(1, 2, 2, LAMBDA, variant)
    for step in TRAJECTORY:
        q_lambda_step(q, tr, 0, *step, ALPHA, GAMMA, BEHAVIOUR)
    return q, tr


def test_watkins_by_hand():
    """Step 1: delta = 1 + 1.8 - 1 = 1.8, Q(0,0) = 1.9. Step 2 is non-greedy: the trace of (0,0) is cut;
    delta = 0.9 * 1.9 - 0.5 = 1.21, Q(1,0) = 1.105. Step 3 (terminal): delta = -1 - 1.9 = -2.9:
    Q(0,0) = 1.9 - 1.45 = 0.45, Q(1,0) = 1.105 - 1.45 * 0.72 = 0.061."""
    q, tr = run_q_lambda(WATKINS)
    np.testing.assert_allclose(q, [[0.45, 0.0], [0.061, 2.0]], atol=1e-12)
    assert tr.n_active[0] == 0 and not tr.trace.any()


def test_peng_by_hand():
    """Step 1: e' = e = 1.8: Q(0,0) = 1.9. Step 2: e' = 0.9*1.9 - 0.5 = 1.21, e = 1.71 - 2 = -0.29:
    Q(0,0) += 0.5 * -0.29 * 0.72 -> 1.7956 (no cut), Q(1,0) = 1.105. Step 3: e' = e = -1 - 1.7956:
    Q(0,0) += 0.5 * -2.7956 * (0.5184 + 1) -> -0.32681952, Q(1,0) += 0.5 * -2.7956 * 0.72 -> 0.098584."""
    q, _ = run_q_lambda(PENG)
    np.testing.assert_allclose(q, [[-0.32681952, 0.0], [0.098584, 2.0]], atol=1e-12)


# ---------------------------------------------------------------- AHC
def test_ahc_by_hand():
    """alpha 10, beta 0.5, gamma 0.95, lambda_w 0.9, lambda_v 0.8, all weights 0.

    Step 1, box 0, push right (y=1): e[0] = 0.1*0.5 = 0.05, xbar[0] = 0.2; rhat = 0; decay: 0.045, 0.16.
    Step 2, box 1, push left, failure r = -1: e[1] = -0.05, xbar[1] = 0.2, rhat = -1 (v[s'] = 0):
    w = [-0.45, 0.5], v = [-0.08, -0.1]; traces zeroed.
    Step 3, box 0, push left: e[0] = -0.05, xbar[0] = 0.2, rhat = 0.95*(-0.1) + 0.08 = -0.015:
    w[0] += 10 * -0.015 * -0.05 = 0.0075, v[0] += 0.5 * -0.015 * 0.2 = -0.0015.
    """
    table = ActorCriticTable(np.zeros((2, 1)), np.zeros(2))
    tr = allocate_ahc_state(1, 2, 1, actor_learning_rate=10.0, actor_decay=0.9, critic_decay=0.8)
    ahc_step(table, tr, 0, 0, 1, True, 0.0, CONTINUING, 1, 0.5, 0.95, BEHAVIOUR)
    assert tr.actor_trace[0, 0, 0] == pytest.approx(0.045) and tr.critic_trace[0, 0] == pytest.approx(0.16)
    ahc_step(table, tr, 0, 1, 0, True, -1.0, TERMINATED, 1, 0.5, 0.95, BEHAVIOUR)
    np.testing.assert_allclose(table.w[:, 0], [-0.45, 0.5], atol=1e-12)
    np.testing.assert_allclose(table.v, [-0.08, -0.1], atol=1e-12)
    assert tr.n_active[0] == 0 and not tr.actor_trace.any() and not tr.critic_trace.any()
    ahc_step(table, tr, 0, 0, 0, True, 0.0, CONTINUING, 1, 0.5, 0.95, BEHAVIOUR)
    np.testing.assert_allclose(table.w[:, 0], [-0.4425, 0.5], atol=1e-12)
    np.testing.assert_allclose(table.v, [-0.0815, -0.1], atol=1e-12)


def test_ahc_acts_as_pole_c_with_two_actions_and_softmax_beyond():
    """pole.c: push right iff u < sigmoid(w[s]) (w clamped to +-50); more actions: softmax of w[s]."""
    table = ActorCriticTable(np.array([[np.log(3.0)], [-80.0]]), np.zeros(2))  # P(right) = 0.75 in box 0
    assert actor_critic_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.7499) == (1, True)
    assert actor_critic_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.7501) == (0, False)
    assert actor_critic_act(table, 0, GREEDY, 1.0, 0.0, 0.99) == (1, True)
    assert actor_critic_act(table, 1, BOLTZMANN, 1.0, 0.0, 1.0 / (1.0 + np.exp(50.0)) * 0.99)[0] == 1
    three = ActorCriticTable(np.log(np.array([[1.0, 2.0, 1.0]])), np.zeros(1))  # P = 1/4, 1/2, 1/4
    assert [actor_critic_act(three, 0, BOLTZMANN, 1.0, 0.0, u)[0] for u in (0.24, 0.26, 0.74, 0.76)] == [0, 1, 1, 2]


def test_ahc_softmax_traces_with_three_actions():
    """e[s, b] += (1 - lambda_w)(1[b = y] - 1/3); at failure rhat = -1 moves w by -alpha e."""
    table = ActorCriticTable(np.zeros((1, 3)), np.zeros(1))
    tr = allocate_ahc_state(1, 1, 3, actor_learning_rate=3.0, actor_decay=0.5, critic_decay=0.5)
    ahc_step(table, tr, 0, 0, 2, True, -1.0, TERMINATED, 0, 0.5, 0.95, BEHAVIOUR)
    np.testing.assert_allclose(table.w[0], [0.5, 0.5, -1.0], atol=1e-12)  # -3 * 0.5 * (-1/3, -1/3, 2/3)



def test_ahc_truncation_bootstraps_from_the_final_observation():
    """A time limit is not a failure. v = [0.4, 1.0], w = 0; alpha 10, beta 0.5, gamma 0.95, lambda_w
    0.9, lambda_v 0.8. Box 0, push right (y = 1), r = 0, truncated with final observation box 1:
    e[0] = 0.1 * 0.5 = 0.05, xbar[0] = 0.2, rhat = 0.95 * 1.0 - 0.4 = 0.55 (a failure would give
    -0.4): w[0] = 10 * 0.55 * 0.05 = 0.275, v[0] = 0.4 + 0.5 * 0.55 * 0.2 = 0.455; traces zeroed."""
    table = ActorCriticTable(np.zeros((2, 1)), np.array([0.4, 1.0]))
    tr = allocate_ahc_state(1, 2, 1, actor_learning_rate=10.0, actor_decay=0.9, critic_decay=0.8)
    ahc_step(table, tr, 0, 0, 1, True, 0.0, TRUNCATED, 1, 0.5, 0.95, BEHAVIOUR)
    np.testing.assert_allclose(table.w[:, 0], [0.275, 0.0], atol=1e-12)
    np.testing.assert_allclose(table.v, [0.455, 1.0], atol=1e-12)
    assert tr.n_active[0] == 0 and not tr.actor_trace.any() and not tr.critic_trace.any()

# ---------------------------------------------------------------- BOXES
def boxes_table(dk=0.5, k=2.0, n_boxes=2):
    return BoxesTable(np.zeros((n_boxes, 2)), np.zeros((n_boxes, 2)), np.zeros(2), np.array([dk, k, 0.0, 1.0]),
                      np.full(n_boxes, -1, dtype=np.int64))


def test_boxes_by_hand():
    """dk 0.5, K 2, C0 0, C1 1. Trial 1: box 0 left at t = 0 and 1 (one entry), box 1 right at t = 2,
    box 0 left again at t = 3, failure: T_f = 4. L(0,left) = (4-0) + (4-3) = 5, U = 2; L(1,right) = 2,
    U = 1; GL = 4, GU = 1: target 4. Values box 0: left 13/4, right 8/2 = 4; box 1: left 4, right 10/3.
    Trial 2: box 1 left at t = 0, 1, failure: T_f = 2. Everything ages by 0.5, then L(1,left) = 2, U = 1;
    GL = 2 + 2 = 4, GU = 1.5: target 8/3; box 1: left (2 + 16/3)/3 = 22/9, right (1 + 16/3)/2.5 = 38/15.
    """
    table = boxes_table()
    tr = allocate_boxes_state(1, 4)
    trial = [(0, 0, 0.0, CONTINUING, 0), (0, 0, 0.0, CONTINUING, 1), (1, 1, 0.0, CONTINUING, 0), (0, 0, -1.0, TERMINATED, 0)]
    for s, a, r, outcome, s_next in trial:
        boxes_step(table, tr, 0, s, a, True, r, outcome, s_next, 0.5, 0.9, BEHAVIOUR)
    np.testing.assert_array_equal(table.life, [[5.0, 0.0], [0.0, 2.0]])
    np.testing.assert_array_equal(table.usage, [[2.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(table.totals, [4.0, 1.0])
    assert [boxes_value(table, 0, b) for b in (0, 1)] == [3.25, 4.0]
    assert boxes_value(table, 1, 0) == 4.0 and boxes_value(table, 1, 1) == pytest.approx(10 / 3)
    assert boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.3) == (1, True)
    assert boxes_act(table, 1, BOLTZMANN, 1.0, 0.0, 0.3) == (0, True)
    for s, a, r, outcome, s_next in [(1, 0, 0.0, CONTINUING, 1), (1, 0, -1.0, TERMINATED, 0)]:
        boxes_step(table, tr, 0, s, a, True, r, outcome, s_next, 0.5, 0.9, BEHAVIOUR)
    np.testing.assert_array_equal(table.life, [[2.5, 0.0], [2.0, 1.0]])
    np.testing.assert_array_equal(table.usage, [[1.0, 0.0], [1.0, 0.5]])
    np.testing.assert_array_equal(table.totals, [4.0, 1.5])
    assert boxes_value(table, 1, 0) == pytest.approx(22 / 9) and boxes_value(table, 1, 1) == pytest.approx(38 / 15)


def test_boxes_truncated_trial_is_not_a_failure():
    """A trial cut by a time limit changes no statistic; the next trial starts a fresh record."""
    table = boxes_table()
    tr = allocate_boxes_state(1, 4)
    boxes_step(table, tr, 0, 0, 1, True, 0.0, CONTINUING, 1, 0.5, 0.9, BEHAVIOUR)
    boxes_step(table, tr, 0, 1, 1, True, 0.0, TRUNCATED, 0, 0.5, 0.9, BEHAVIOUR)
    assert not table.life.any() and not table.usage.any() and not table.totals.any()
    assert tr.n_active[0] == 0 and tr.clock[0] == 0 and not tr.n_decisions.any()
    boxes_step(table, tr, 0, 1, 0, True, -1.0, TERMINATED, 0, 0.5, 0.9, BEHAVIOUR)
    np.testing.assert_array_equal(table.life, [[0.0, 0.0], [1.0, 0.0]])


def test_boxes_breaks_ties_by_the_uniform_draw():
    """Untried box: both values equal the target; u < 1/2 picks action 0, else 1; GREEDY the first."""
    assert boxes_act(boxes_table(), 0, BOLTZMANN, 1.0, 0.0, 0.49)[0] == 0
    assert boxes_act(boxes_table(), 0, BOLTZMANN, 1.0, 0.0, 0.51)[0] == 1
    assert boxes_act(boxes_table(), 0, GREEDY, 1.0, 0.0, 0.99)[0] == 0


@pytest.mark.parametrize("step_function, allocate", [
    (boxes_step, lambda: allocate_boxes_state(1, 4)),
    (sammut_law_step, lambda: allocate_sammut_law_state(1, 2, 2)),
])
def test_a_box_decides_once_per_entry(step_function, allocate):
    """An untried box (a tie) keeps the action drawn on entry for the whole visit, whatever the
    later draws; leaving it (or the trial's end) lets the next entry draw afresh. (The tie-break
    was once redrawn every step: 20 flips in 36 steps in one cart-pole trial.)"""
    table, tr = boxes_table(), allocate()
    first = boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.9)[0]
    assert first == 1
    for u in (0.1, 0.4, 0.0):  # still in box 0: the same action, not the draw's
        step_function(table, tr, 0, 0, first, True, 0.0, CONTINUING, 0, 0.5, 0.9, BEHAVIOUR)
        assert boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, u)[0] == first
    step_function(table, tr, 0, 0, first, True, 0.0, CONTINUING, 1, 0.5, 0.9, BEHAVIOUR)  # leaves box 0
    assert boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.1)[0] == 0  # a new entry: a new draw
    assert boxes_act(table, 1, BOLTZMANN, 1.0, 0.0, 0.2)[0] == 0
    step_function(table, tr, 0, 1, 0, True, 0.0, TRUNCATED, 1, 0.5, 0.9, BEHAVIOUR)  # the trial ends in box 1
    assert boxes_act(table, 1, BOLTZMANN, 1.0, 0.0, 0.7)[0] == 1
    assert boxes_act(table, 0, GREEDY, 1.0, 0.0, 0.9)[0] == 0  # GREEDY ignores the held tie-break


def test_a_held_decision_gives_way_to_values_that_changed():
    """A decision held from before the values changed (a run of trials cut off) is not replayed:
    outside a tie the larger value decides."""
    table = boxes_table()
    assert boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.9)[0] == 1
    table.life[0, 0] = 10.0  # action 0 now better
    assert boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.9)[0] == 0


def test_predict_leaves_the_held_decisions_alone():
    from sb3_traces import BOXES

    model = BOXES("NoisyCartPoleBoxes-v0", seed=0)
    held = model.policy.learning_table.held
    held[3] = 1
    model.predict(np.array([5, 5, 3]), deterministic=False)  # untried boxes: ties
    assert held[3] == 1 and (np.delete(held, 3) == -1).all()
    model.learn(1)  # a new run of trials (from box 85) holds nothing from before
    assert held[3] == -1 and (np.delete(held, 85) == -1).all()


def test_boxes_sammut_law_by_hand():
    """dk 0.5, K 2, C0 0, C1 1, three boxes; box 0 starts with L = [2, 6], U = [1, 3], box 2 with
    L = [4, 2], U = [2, 1]. Trial 1 (per-step counts): box 0 left at t = 0, 1, box 1 right at t = 2,
    box 0 left at t = 3, failure: T_f = 4. Pair (0, left): n = 3, times 0 + 1 + 3 = 4: L += 3 * 4 - 4
    = 8, U += 3; (1, right): n = 1: L += 4 - 2 = 2, U += 1. Only the boxes entered (0, 1) forget:
    box 0 L = [2/2 + 8, 6/2] = [9, 3], U = [1/2 + 3, 3/2]; box 2 keeps [4, 2], [2, 1]. GL = 4, GU = 1:
    target 4. Values box 0: left (9 + 8)/(3.5 + 2) = 17/5.5, right 11/3.5; box 2: left 12/4 = 3,
    right 10/3. Trial 2: box 1 left at t = 0, then right at t = 1, failure at T_f = 2: box 1 forgets
    once (both its actions used): L = [0 + 2, 2/2 + 1] = [2, 2], U = [1, 1/2 + 1]; GL = 4/2 + 2,
    GU = 1/2 + 1."""
    table = boxes_table(n_boxes=3)
    table.life[0], table.usage[0] = [2.0, 6.0], [1.0, 3.0]
    table.life[2], table.usage[2] = [4.0, 2.0], [2.0, 1.0]
    tr = allocate_sammut_law_state(1, 3, 2)
    trial = [(0, 0, 0.0, CONTINUING, 0), (0, 0, 0.0, CONTINUING, 1), (1, 1, 0.0, CONTINUING, 0), (0, 0, -1.0, TERMINATED, 0)]
    updates = [sammut_law_step(table, tr, 0, s, a, True, r, outcome, s_next, 0.5, 0.9, BEHAVIOUR) for s, a, r, outcome, s_next in trial]
    assert updates == [0, 0, 0, 2]
    np.testing.assert_array_equal(table.life, [[9.0, 3.0], [0.0, 2.0], [4.0, 2.0]])
    np.testing.assert_array_equal(table.usage, [[3.5, 1.5], [0.0, 1.0], [2.0, 1.0]])
    np.testing.assert_array_equal(table.totals, [4.0, 1.0])
    assert boxes_value(table, 0, 0) == pytest.approx(17 / 5.5) and boxes_value(table, 0, 1) == pytest.approx(11 / 3.5)
    assert boxes_value(table, 2, 0) == 3.0 and boxes_value(table, 2, 1) == pytest.approx(10 / 3)
    assert boxes_act(table, 0, BOLTZMANN, 1.0, 0.0, 0.0) == (1, True)
    assert tr.n_active[0] == 0 and tr.clock[0] == 0 and not tr.n_decisions.any() and not tr.box_forgot.any()
    for s, a, r, outcome, s_next in [(1, 0, 0.0, CONTINUING, 1), (1, 1, -1.0, TERMINATED, 0)]:
        sammut_law_step(table, tr, 0, s, a, True, r, outcome, s_next, 0.5, 0.9, BEHAVIOUR)
    np.testing.assert_array_equal(table.life, [[9.0, 3.0], [2.0, 2.0], [4.0, 2.0]])
    np.testing.assert_array_equal(table.usage, [[3.5, 1.5], [1.0, 1.5], [2.0, 1.0]])
    np.testing.assert_array_equal(table.totals, [4.0, 1.5])


def test_boxes_sammut_law_truncated_trial_is_not_a_failure():
    table = boxes_table()
    tr = allocate_sammut_law_state(1, 2, 2)
    sammut_law_step(table, tr, 0, 0, 1, True, 0.0, CONTINUING, 1, 0.5, 0.9, BEHAVIOUR)
    sammut_law_step(table, tr, 0, 1, 1, True, 0.0, TRUNCATED, 0, 0.5, 0.9, BEHAVIOUR)
    assert not table.life.any() and not table.usage.any() and not table.totals.any()
    assert tr.n_active[0] == 0 and tr.clock[0] == 0 and not tr.n_decisions.any()
    sammut_law_step(table, tr, 0, 1, 0, True, -1.0, TERMINATED, 0, 0.5, 0.9, BEHAVIOUR)
    np.testing.assert_array_equal(table.life, [[0.0, 0.0], [1.0, 0.0]])

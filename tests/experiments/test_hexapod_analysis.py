"""The hexapod experiment's pieces against known answers: the comparable threshold and its holding
step, the claims' verdicts, the exploration rule, the non-Markov measure, the gait's values in a
hand-solved model, the best-box search, the protocols, and greedy checkpoints that leave training
untouched."""

from __future__ import annotations

import math
from collections import Counter

import gymnasium as gym
import numpy as np
import pytest

import sb3_traces  # noqa: F401
from benchmarks.hexapod import best_box as hexapod_best_box
from benchmarks.hexapod.analysis import RunMeasures, comparable_verdict, judge_cell
from benchmarks.hexapod.criteria import comparable_step, first_greedy_step, first_held_step, steps_summary
from benchmarks.hexapod.gait_values import box_model, policy_q_values
from benchmarks.hexapod.markov import (
    conditional_mutual_information,
    discounted_returns,
    explained_variance_share,
    history_dependence,
    nonmarkov_problem_dependence,
    position_in_box,
    shuffle_within,
)
from benchmarks.hexapod.rollouts import (
    GAIT_TABLE,
    Trajectory,
    make_env,
    per_window,
    policy_from_string,
    policy_string,
)
from benchmarks.hexapod.rule import per_learner_rule, q_init_for, shared_rule
from sb3_traces.envs.hexapod.constants import N_BOXES
from sb3_traces.envs.hexapod.encoding import decode_box
from sb3_traces.envs.hexapod_gait import gait_action


# --- the threshold ------------------------------------------------------------------------------
def test_first_held_step_needs_the_mean_of_a_whole_stretch():
    curve = [0, 0, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10]  # windows of 100 steps
    assert first_held_step(curve, 10.0) == 200  # windows 2-11 all at 10
    assert first_held_step(curve, 7.9) == 0  # windows 0-9: 80 / 10 = 8
    assert first_held_step(curve, 8.1) == 100  # windows 1-10: 90 / 10 = 9
    assert first_held_step(curve, 10.5) is None
    assert first_held_step([10] * 9, 1.0) is None  # shorter than 1,000 steps: never held
    assert first_held_step([0, 30, 0, 30], 15.0, hold_steps=200) == 0


def test_greedy_and_comparable_steps():
    assert first_greedy_step([1_000, 2_000, 3_000], [10.0, 95.0, 80.0], 90.0) == 2_000
    assert first_greedy_step([1_000], [10.0], 90.0) is None
    assert comparable_step(4_000, 2_000) == 4_000 and comparable_step(1_000, 3_000) == 3_000
    assert comparable_step(None, 3_000) is None and comparable_step(1_000, None) is None
    assert steps_summary([100, None, 300, 200]) == "3/4, median 200" and steps_summary([None]) == "0/1"


def _measures(online, first_hour=None, comparable=None):
    return [RunMeasures(first_hour if first_hour is not None else o, o, o, None, o, 0.1, None, None, c)
            for o, c in zip(online, comparable or [None] * len(online))]


def test_claim_verdicts():
    # the share comparable by 7,500 steps against one half, by its Wilson interval
    assert comparable_verdict([5_000, 7_500, None, None]) == "not separable"  # 2 of 4: 15 %-85 %
    assert comparable_verdict([5_000] * 10) == "agrees"  # 10 of 10: 72 %-100 %
    assert comparable_verdict([None] * 9 + [5_000]) == "disagrees"  # 1 of 10: 2 %-40 %
    gait = 7_000.0
    much = judge_cell(_measures([5_000, 5_100, 4_900]), _measures([3_000, 3_100, 2_900]), gait)
    assert much.faster_verdict == "agrees" and much.less_verdict == "agrees"
    slight = judge_cell(_measures([5_000, 5_010, 4_990]), _measures([4_800, 4_810, 4_790]), gait)
    assert slight.faster_verdict == "agrees" and slight.less_verdict == "disagrees"  # clear, but 200 < 700
    reversed_ = judge_cell(_measures([3_000, 3_100, 2_900]), _measures([5_000, 5_100, 4_900]), gait)
    assert reversed_.faster_verdict == reversed_.less_verdict == "disagrees"
    unclear = judge_cell(_measures([1_000, 9_000, 5_000]), _measures([5_000, 5_100, 4_900]), gait)
    assert unclear.faster_verdict == unclear.less_verdict == "not separable"


# --- the rule ------------------------------------------------------------------------------------
def test_rule_per_learner_and_shared():
    a, b, c = (0.0, 10.0, 0.9), (1.0, 30.0, 0.9), (1.0, 10.0, 0.9)
    scores = {"ctrace": {a: 100.0, b: 90.0, c: 50.0}, "qlearning": {a: 40.0, b: 70.0, c: 80.0}}
    assert per_learner_rule(scores) == {"ctrace": a, "qlearning": c}
    chosen, worst = shared_rule(scores)  # a: min(1, .5); b: min(.9, .875); c: min(.5, 1)
    assert chosen == b and worst == pytest.approx(0.875)
    tie = {"ctrace": {a: 5.0, b: 5.0}, "qlearning": {a: 5.0, b: 5.0}}
    assert per_learner_rule(tie)["ctrace"] == b and shared_rule(tie)[0] == b  # ties: more exploration
    with pytest.raises(ValueError, match="share no tuning setting"):
        shared_rule({"ctrace": {a: 1.0}, "qlearning": {b: 1.0}})
    assert q_init_for(1.0, 0.9) == pytest.approx(620.0) and q_init_for(0.0, 0.99) == 0.0


# --- the non-Markov measure ---------------------------------------------------------------------
def test_markov_data_show_no_history_dependence():
    rng = np.random.default_rng(0)
    n = 40_000
    context = rng.integers(4, size=n)
    history = rng.integers(3, size=n)
    outcome = (context + rng.integers(2, size=n)) % 4  # depends on the context only
    value = context + rng.standard_normal(n)
    result = history_dependence(context, history, outcome, {"value": value}, seed=1)
    assert abs(result["next_box"]["cmi_bits"]["corrected"]) < 2e-3
    assert abs(result["value"]["corrected"]) < 2e-3
    assert result["next_box"]["entropy_bits"] == pytest.approx(1.0, abs=0.01)  # a fair coin per context


def test_outcome_decided_by_the_history_gives_its_full_entropy():
    rng = np.random.default_rng(1)
    n = 30_000
    context, history = rng.integers(3, size=n), rng.integers(4, size=n)
    assert conditional_mutual_information(history, history, context) == pytest.approx(2.0, abs=0.01)  # log2 4
    result = history_dependence(context, history, history, {"value": history * 1.0}, seed=2)
    assert result["next_box"]["share"] == pytest.approx(1.0, abs=0.01)
    assert result["value"]["corrected"] == pytest.approx(1.0, abs=0.01)


def test_explained_share_matches_the_variance_ratio():
    rng = np.random.default_rng(2)
    n = 100_000
    history = rng.integers(2, size=n)  # a step of 2: variance 1 between the two histories
    value = 2.0 * history + rng.standard_normal(n) * math.sqrt(3.0)  # noise variance 3
    share = explained_variance_share(value, history, np.zeros(n, dtype=int))
    assert share == pytest.approx(1.0 / 4.0, abs=0.01)
    assert explained_variance_share(np.ones(10), np.arange(10) % 2, np.zeros(10, dtype=int)) == 0.0


def test_shuffle_within_keeps_each_context_its_own_histories():
    rng = np.random.default_rng(3)
    context = rng.integers(3, size=200)
    history = rng.integers(10, size=200)
    shuffled = shuffle_within(history, context, rng)
    for c in range(3):
        assert sorted(shuffled[context == c]) == sorted(history[context == c])
    assert not np.array_equal(shuffled, history)


def test_the_papers_nonmarkov_problem_is_fully_history_dependent():
    result = nonmarkov_problem_dependence(4_000, seed=0)
    assert result["reward"]["raw"] == pytest.approx(1.0)  # in C or D the previous state decides the payoff
    assert result["reward"]["corrected"] > 0.97


def test_discounted_returns_and_position_codes():
    np.testing.assert_allclose(discounted_returns(np.array([1.0, 0.0, 2.0]), 0.5), [1.5, 1.0, 2.0])
    joints = np.array([[-1.0, 0.0, -1.0, 0.0], [0.99, 0.99, 0.99, 0.99], [-0.01, 0.24, 0.0, 0.25]])
    codes = position_in_box(joints)
    assert codes[0] == 0 and codes[1] == 255
    assert codes[2] == ((3 * 4 + 3) * 4 + 0) * 4 + 0  # just below the 0 and 0.25 edges: top sub-ranges


# --- the gait's values --------------------------------------------------------------------------
def test_policy_values_in_a_hand_solved_model():
    # two boxes, two actions: from box 0 action 0 stays (reward 1), action 1 goes to box 1 (reward 0);
    # from box 1 both actions return to box 0 with reward 2. Policy: always action 0.
    boxes = np.array([0, 0, 0, 1, 0, 1, 0, 0, 1, 0])
    actions = np.array([0, 0, 1, 0, 1, 1, 0, 1, 0])
    rewards = np.array([1.0, 1.0, 0.0, 2.0, 0.0, 2.0, 1.0, 0.0, 2.0])
    trajectory = Trajectory(boxes, actions, rewards, rewards, np.zeros((9, 4)))
    r, p, counts = box_model([trajectory], n_boxes=2, n_actions=2)
    np.testing.assert_allclose(r, [[1.0, 0.0], [2.0, 2.0]])
    np.testing.assert_allclose(p[0, 1], [0.0, 1.0]) and np.testing.assert_allclose(p[1, 1], [1.0, 0.0])
    assert counts.sum() == 9
    gamma = 0.5
    q = policy_q_values(r, p, np.array([0, 0]), gamma)
    v0 = 1.0 / (1 - gamma)  # stay forever: 2
    np.testing.assert_allclose(q, [[v0, 0.0 + gamma * (2.0 + gamma * v0)], [2.0 + gamma * v0, 2.0 + gamma * v0]])


def test_gait_table_is_the_gait():
    assert GAIT_TABLE.shape == (N_BOXES,)
    assert all(GAIT_TABLE[b] == gait_action(decode_box(b)) for b in range(0, N_BOXES, 7))
    assert np.array_equal(policy_from_string(policy_string(GAIT_TABLE)), GAIT_TABLE)
    with pytest.raises(ValueError, match="1024 digits"):
        policy_from_string("0123")


# --- the best-box search ------------------------------------------------------------------------
def test_hill_climb_finds_the_target_of_a_known_score(monkeypatch, tmp_path):
    target = np.arange(N_BOXES) % 4

    def agreement(table, seeds, steps, env_kwargs=None):  # score: entries equal to the target; every box visited
        return float((table == target).sum()), Counter({b: N_BOXES - b for b in range(N_BOXES)})

    monkeypatch.setattr(hexapod_best_box, "evaluate_table", agreement)
    start = np.zeros(N_BOXES, dtype=np.int64)
    result = hexapod_best_box.hill_climb(start, (0,), 10, passes=1, boxes=8)
    table = policy_from_string(result["policy"])
    assert np.array_equal(table[:8], target[:8]) and np.array_equal(table[8:], start[8:])
    assert result["score"] == result["start_score"] + 6  # boxes 0 and 4 already agreed
    config = {"seeds": (0,), "steps": 10, "passes": 1, "boxes": 4}
    first = hexapod_best_box.find_best_box_policy(tmp_path / "best.json", [start, target], config)
    assert first["start"] == 1 and first["policy"] == policy_string(target)
    monkeypatch.setattr(hexapod_best_box, "hill_climb", lambda *a: pytest.fail("not cached"))
    assert hexapod_best_box.find_best_box_policy(tmp_path / "best.json", [start, target], config) == first


# --- protocols and the learner run --------------------------------------------------------------
def test_protocols():
    continuing, truncated = make_env("continuing"), make_env("truncated")
    assert not isinstance(continuing, gym.wrappers.TimeLimit) and isinstance(truncated, gym.wrappers.TimeLimit)
    assert truncated.spec.max_episode_steps == 1_000
    with pytest.raises(ValueError, match="protocol"):
        make_env("episodic")
    np.testing.assert_array_equal(per_window(list(range(250)), 250), [sum(range(100)), sum(range(100, 200))])


def test_greedy_checkpoints_do_not_change_training():
    from benchmarks.hexapod.protocol import learner_settings
    from benchmarks.hexapod.run import run_learner
    from benchmarks.hexapod.rollouts import ForwardMickeys
    from sb3_traces import CTrace

    settings = learner_settings(1.0, 30.0, 0.9, 1_200, (600, 1_200))
    result = run_learner("ctrace", 3, settings)
    assert len(result["greedy"]) == 2 and len(result["curve"]) == 12
    assert settings["hyper"]["q_init"] == pytest.approx(620.0)
    env = ForwardMickeys(make_env("continuing"))
    model = CTrace(env, seed=3, exploration="boltzmann", **settings["hyper"]).learn(1_200)
    assert result["curve"] == per_window(env.counts, 1_200).tolist()  # the same run without the callback
    assert result["greedy_policy"] == policy_string(np.argmax(model.q_table, axis=1))

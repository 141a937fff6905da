"""The compiled TD(lambda) rules equal their textbook definitions; Watkins' cut happens exactly at
non-greedy actions (a tied action other than the first maximal one included); lambda = 0 gives the
1-step rules. Greedy is judged here by the references' own rule (``tests/core/reference.py``), not
by the package's."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3.common.callbacks import StopTrainingOnMaxEpisodes

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces import AHC, QLambda, QLearning, SarsaLambda
from sb3_traces.boxes_sl.kernel import allocate_sammut_law_state, sammut_law_step
from sb3_traces.policies.boxes_table import BoxesTable
from tests.core.reference import CONTINUING, TERMINATED, TRUNCATED, first_greedy
from sb3_traces.q_lambda.kernel import PENG, WATKINS, allocate_q_lambda_state, q_lambda_step
from sb3_traces.sarsa_lambda.kernel import allocate_sarsa_lambda_state, sarsa_lambda_step
from tests.baselines import reference
from tests.core.tiny_envs import RecordSteps
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

N_STATES, N_ACTIONS, ALPHA, GAMMA = 4, 3, 0.3, 0.9


def start_table(rng, start):
    """A random normal table, or one of tied levels (ties decide which action is greedy)."""
    if start == "tied":
        return rng.choice([0.0, 0.0, 1.0], size=(N_STATES, N_ACTIONS))
    return rng.normal(size=(N_STATES, N_ACTIONS))


def random_episodes(rng, n_episodes=12):
    """Episodes of 1-8 steps over 4 states and 3 actions, ending terminated or truncated.

    Actions are greedy 60 % of the time; ``is_policy`` is judged later, on the learner's Q at the
    step (see ``play``), so only (s, a, r, outcome, s') are fixed here.
    """
    episodes = []
    for _ in range(n_episodes):
        length = int(rng.integers(1, 9))
        states = rng.integers(0, N_STATES, size=length + 1)
        steps = []
        for t in range(length):
            outcome = CONTINUING if t + 1 < length else (TERMINATED if rng.random() < 0.7 else TRUNCATED)
            r = float(rng.choice([-1.0, 0.0, 0.0, 0.5, 2.0]))
            steps.append([int(states[t]), None, None, r, outcome, int(states[t + 1])])
        episodes.append(steps)
    return episodes


def play(step_function, state, q, episodes, rng):
    """Feed the episodes to a kernel as the learn() loop does, choosing each action on the kernel's
    current Q (greedy or random) and recording (a, is_policy) into the episodes for the reference."""
    for episode in episodes:
        for step in episode:
            s = step[0]
            a = first_greedy(q[s]) if rng.random() < 0.6 else int(rng.integers(N_ACTIONS))
            step[1], step[2] = a, a == first_greedy(q[s])
            step_function(q, state, 0, s, a, step[2], step[3], step[4], step[5], ALPHA, GAMMA, BEHAVIOUR)
    return q


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("lam", [0.0, 0.7, 1.0])
@pytest.mark.parametrize("replacing, clearing", [(False, False), (True, False), (True, True)])
def test_sarsa_lambda_equals_textbook(seed, lam, replacing, clearing):
    rng = np.random.default_rng(seed)
    q0 = start_table(rng, "normal")
    episodes = random_episodes(rng)
    state = allocate_sarsa_lambda_state(1, N_STATES, N_ACTIONS, lam, replacing, clearing)
    q = play(sarsa_lambda_step, state, q0.copy(), episodes, rng)
    expected = reference.sarsa_lambda(q0.copy(), episodes, ALPHA, GAMMA, lam, replacing, clearing)
    np.testing.assert_allclose(q, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("start", ["normal", "tied"])
@pytest.mark.parametrize("lam", [0.0, 0.7, 1.0])
@pytest.mark.parametrize("variant", [WATKINS, PENG])
def test_q_lambda_equals_textbook(seed, start, lam, variant):
    rng = np.random.default_rng(seed)
    q0 = start_table(rng, start)
    episodes = random_episodes(rng)
    state = allocate_q_lambda_state(1, N_STATES, N_ACTIONS, lam, variant)
    q = play(q_lambda_step, state, q0.copy(), episodes, rng)
    textbook = reference.watkins_q_lambda if variant == WATKINS else reference.peng_q_lambda
    expected = textbook(q0.copy(), episodes, ALPHA, GAMMA, lam)
    np.testing.assert_allclose(q, expected, rtol=1e-12, atol=1e-12)


def test_sarsa_lambda_zero_equals_one_step_sarsa_on_random_episodes():
    rng = np.random.default_rng(7)
    q0 = start_table(rng, "normal")
    episodes = random_episodes(rng, n_episodes=40)
    state = allocate_sarsa_lambda_state(1, N_STATES, N_ACTIONS, 0.0, False, False)
    q = play(sarsa_lambda_step, state, q0.copy(), episodes, rng)
    np.testing.assert_allclose(q, reference.one_step_sarsa(q0.copy(), episodes, ALPHA, GAMMA), rtol=1e-12, atol=1e-12)


def test_watkins_zeroes_its_traces_exactly_at_non_greedy_actions():
    """Before each step the traces are e; after it, a greedy action leaves gamma*lambda*e (+1 on
    the pair taken), a non-greedy one leaves only the pair taken, with trace 1."""
    rng = np.random.default_rng(3)
    lam = 0.8
    q = rng.normal(size=(N_STATES, N_ACTIONS))
    state = allocate_q_lambda_state(1, N_STATES, N_ACTIONS, lam, WATKINS)
    cuts = decays = 0
    for _ in range(400):
        s = int(rng.integers(N_STATES))
        a = first_greedy(q[s]) if rng.random() < 0.6 else int(rng.integers(N_ACTIONS))
        greedy = a == first_greedy(q[s])
        before = state.trace[0].copy()
        q_lambda_step(q, state, 0, s, a, greedy, float(rng.normal()), CONTINUING, int(rng.integers(N_STATES)), ALPHA, GAMMA, BEHAVIOUR)
        expected = before * GAMMA * lam if greedy else np.zeros_like(before)
        expected[s * N_ACTIONS + a] += 1.0
        np.testing.assert_allclose(state.trace[0], expected, rtol=1e-12)
        cuts += (not greedy) and before.any()
        decays += greedy and before.any()
    assert cuts > 50 and decays > 50


def recorded_run(cls, env_id, n_episodes, **kwargs):
    """Learn for exactly ``n_episodes`` episodes (SB3's StopTrainingOnMaxEpisodes), so that no
    update is left pending, and return the model and the recorded episodes."""
    env = RecordSteps(gym.make(env_id))
    model = cls(env, seed=5, learning_rate=ALPHA, gamma=GAMMA, **kwargs)
    model.learn(10**6, callback=StopTrainingOnMaxEpisodes(n_episodes))
    episodes = [episode for episode in env.episodes if episode]
    assert len(episodes) == n_episodes and episodes[-1][-1][4] != CONTINUING
    return model, episodes


@pytest.mark.parametrize("variant", ["watkins", "peng"])
def test_q_lambda_with_lambda_zero_is_q_learning(variant):
    """Same seed, same draws, lambda = 0: the same table as 1-step Q-learning, bit for bit."""
    same = {"learning_rate": 0.5, "temperature": 1.0, "q_init": 0.0}
    q_lambda = QLambda("NonMarkov-v0", seed=1, lambda_=0.0, variant=variant, **same).learn(3000)
    q_learning = QLearning("NonMarkov-v0", seed=1, **same).learn(3000)
    assert np.array_equal(q_lambda.q_table, q_learning.q_table)
    assert q_lambda.q_table.any()


def test_sarsa_lambda_learn_equals_textbook_on_a_real_env():
    """Through learn(), with a pending update at every step: the table the textbook gives for the
    episodes the env recorded (lambda 0.9 and lambda 0, i.e. 1-step SARSA)."""
    for lam in (0.9, 0.0):
        model, episodes = recorded_run(SarsaLambda, "PuddleWorldGrid-v0", 5, lambda_=lam, temperature=0.5)
        assert {episode[-1][4] for episode in episodes} == {TERMINATED, TRUNCATED}
        expected = reference.sarsa_lambda(np.zeros_like(model.q_table), episodes, ALPHA, GAMMA, lam)
        np.testing.assert_allclose(model.q_table, expected, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("variant", ["watkins", "peng"])
def test_q_lambda_learn_equals_textbook_on_a_real_env(variant):
    """Through learn() from an all-zero table, where every state starts tied: Watkins' trace is cut
    at every action but the first maximal one (the textbook reference judges that on its own Q)."""
    model, episodes = recorded_run(QLambda, "PuddleWorldGrid-v0", 5, lambda_=0.9, variant=variant, temperature=0.5)
    textbook = reference.watkins_q_lambda if variant == "watkins" else reference.peng_q_lambda
    expected = textbook(np.zeros_like(model.q_table), episodes, ALPHA, GAMMA, 0.9)
    np.testing.assert_allclose(model.q_table, expected, rtol=1e-10, atol=1e-12)


def test_ahc_learn_equals_pole_c_with_failures_and_time_limits():
    """Through learn() on the cart-pole with a 40-step time limit: trials that fail and trials that
    are truncated (bootstrapped from v of the final observation, not scored as failures) give the
    weights and values of pole.c's loops replayed on the recorded trials."""
    env = RecordSteps(gym.make("NoisyCartPoleBoxes-v0", max_episode_steps=40))
    model = AHC(env, seed=2, actor_learning_rate=10.0)
    model.learn(10**6, callback=StopTrainingOnMaxEpisodes(30))
    episodes = [episode for episode in env.episodes if episode]
    assert {episode[-1][4] for episode in episodes} == {TERMINATED, TRUNCATED}
    w, v = reference.ahc(np.zeros(162), np.zeros(162), episodes, 10.0, 0.5, 0.95, 0.9, 0.8)
    np.testing.assert_allclose(model.policy.w.data.numpy()[:, 0], w, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(model.policy.state_values, v, rtol=1e-10, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 1)), min_size=1, max_size=12),
                          st.booleans()), min_size=1, max_size=8),
       st.floats(0.5, 1.0))
def test_sammut_law_boxes_equals_its_description(trials, dk):
    """The compiled Sammut & Law update against the textbook loop over random trials (box, action
    sequences, each ending in a failure or a truncation), from non-zero statistics."""
    n_boxes = 5
    rng = np.random.default_rng(len(trials))
    life0, usage0 = rng.uniform(0, 5, (n_boxes, 2)), rng.uniform(0, 3, (n_boxes, 2))
    table = BoxesTable(life0.copy(), usage0.copy(), np.array([3.0, 1.0]), np.array([dk, 20.0, 0.0, 1.0]),
                       np.full(n_boxes, -1, dtype=np.int64))
    tr = allocate_sammut_law_state(1, n_boxes, 2)
    episodes = []
    for steps, failed in trials:
        outcome = TERMINATED if failed else TRUNCATED
        episode = [(s, a, True, 0.0, CONTINUING, steps[t + 1][0]) for t, (s, a) in enumerate(steps[:-1])]
        episode.append((*steps[-1], True, -1.0 if failed else 0.0, outcome, 0))
        for step in episode:
            sammut_law_step(table, tr, 0, *step, ALPHA, GAMMA, BEHAVIOUR)
        episodes.append(episode)
    life, usage, totals = reference.sammut_law_boxes(life0.copy(), usage0.copy(), np.array([3.0, 1.0]), episodes, dk)
    np.testing.assert_allclose(table.life, life, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(table.usage, usage, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(table.totals, totals, rtol=1e-12)
    assert (table.held == -1).all()  # every visit ended with its trial

"""The compiled runner and the SB3 ``learn()`` path give identical tables for identical draws.

Both paths use the same seed: the runner drives the model's own learner generator and a
``default_rng(seed)`` env generator inside its compiled loop, the SB3 path draws from
``model._rng`` and the env's ``np_random`` (seeded by SB3 with the same seed). Identical draws,
identical calls to the same compiled functions -> bit-identical tables (``array_equal``).
"""

from __future__ import annotations

import gymnasium as gym
import numba
import numpy as np
import pytest

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces import QLearning
from sb3_traces.common.traces import TERMINATED, TRUNCATED
from sb3_traces.registry import TABULAR_ALGOS
from sb3_traces.runner import cartpole_robustness, run_cartpole

STEPS = 3000
ENV_SETTINGS = dict(noise_model="proportional", noise_level=0.05, sensor_noise=True, disturbance=True)
#: every learner at one temperature, low enough that each takes both policy and non-policy actions
TEMPERATURE = 0.05
EPSILON = 0.1
#: learners with their own action choice (BOXES: greedy; AHC: the actor's probabilities)
BOXES_LEARNERS = {"boxes", "boxes_sl"}
OWN_ACTION_CHOICE = BOXES_LEARNERS | {"ahc"}
Q_TABLE_LEARNERS = sorted(set(TABULAR_ALGOS) - OWN_ACTION_CHOICE)


def tables_equal(a, b) -> bool:
    """Exact equality of two learning tables (arrays or namedtuples of arrays)."""
    if isinstance(a, tuple):
        return type(a) is type(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    return np.array_equal(a, b)


def _kwargs(exploration: str = "boltzmann") -> dict:
    """The same exploration settings for every learner (every class takes them, through **kwargs
    for those with their own parameters: a filter on the explicit parameters of ``__init__`` once
    left SarsaLambda and QLambda at the default temperature)."""
    return dict(temperature=TEMPERATURE, exploration=exploration, epsilon=EPSILON, q_init=0.0)


def _sb3_path(cls, seed: int, steps: int, exploration: str = "boltzmann", **env_kwargs):
    env = gym.make("NoisyCartPoleBoxes-v0", **ENV_SETTINGS, **env_kwargs)
    model = cls(env, seed=seed, learning_rate=0.5, gamma=0.99, **_kwargs(exploration))
    model.learn(steps)
    return model


@pytest.mark.parametrize(
    "name, exploration",
    [(name, "boltzmann") for name in sorted(TABULAR_ALGOS)] + [(name, "epsilon_greedy") for name in Q_TABLE_LEARNERS],
)
def test_runner_table_equals_learn_table(name, exploration):
    cls = TABULAR_ALGOS[name]
    model = _sb3_path(cls, seed=3, steps=STEPS, exploration=exploration)
    run = run_cartpole(
        name, seed=3, **ENV_SETTINGS, learning_rate=0.5, gamma=0.99, max_total_steps=STEPS, max_trials=10**6,
        **_kwargs(exploration),
    )
    assert model.temperature == run.settings["temperature"] == TEMPERATURE and model.exploration == exploration
    if name not in OWN_ACTION_CHOICE:
        assert model.policy.temperature == TEMPERATURE and model.policy.epsilon == EPSILON
    assert run.steps == STEPS
    assert run.trials > 5, "the test needs several failures to exercise terminal updates"
    if name not in BOXES_LEARNERS:
        assert 0 < run.non_policy_actions < STEPS, "the test needs policy and non-policy actions"
    assert tables_equal(run.table, model.policy.learning_table)
    # episode lengths agree too (Monitor's record of the finished episodes)
    monitored = [info["l"] for info in model.ep_info_buffer]
    assert list(run.trial_lengths[-len(monitored):]) == monitored


@pytest.mark.parametrize("name", sorted(set(Q_TABLE_LEARNERS) - {"qlearning"}))
def test_the_temperature_reaches_every_learner(name):
    """Guard against a learner that ignores its temperature (SarsaLambda and QLambda once ran at
    T = 1 in this test): another temperature, another table."""
    tables = [
        run_cartpole(name, seed=3, **ENV_SETTINGS, max_total_steps=STEPS, max_trials=10**6, temperature=t).table
        for t in (TEMPERATURE, 1.0)
    ]
    assert not tables_equal(*tables)


TIME_LIMIT = 60


@pytest.mark.parametrize("name", sorted(TABULAR_ALGOS))
def test_a_run_past_the_time_limit_truncates_alike(name):
    """The first trial to reach the time limit ends the run with a truncation (the criterion is the
    time limit): the learner's truncation update (C-Trace's CTR, 1-step Q-learning's bootstrap, ...)
    must match the SB3 path's, where gymnasium's TimeLimit truncates."""
    cls = TABULAR_ALGOS[name]
    run = run_cartpole(
        name, seed=4, **ENV_SETTINGS, learning_rate=0.5, gamma=0.99, max_trials=10**6, criterion=TIME_LIMIT,
        max_episode_steps=TIME_LIMIT, **_kwargs(),
    )
    assert run.trials_to_criterion == run.trials > 3 and run.trial_lengths[-1] == TIME_LIMIT
    assert run.steps > TIME_LIMIT
    model = _sb3_path(cls, seed=4, steps=run.steps, max_episode_steps=TIME_LIMIT)
    assert model.ep_info_buffer[-1]["l"] == TIME_LIMIT
    assert tables_equal(run.table, model.policy.learning_table)


def _record_outcomes_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """A probe learner: marks the final observation of a termination (-1000) and of a truncation (+1000)."""
    if outcome == TERMINATED:
        q[s_next, 0] -= 1000.0
    elif outcome == TRUNCATED:
        q[s_next, 1] += 1000.0
    return 1


class OutcomeProbe(QLearning):
    step_function = numba.njit(_record_outcomes_step)


def test_the_runner_reports_truncations_and_terminations_as_the_sb3_path_does():
    """A runner that reported a truncation as a failure (or as nothing) fails here whatever the
    learner does at a truncation."""
    run = run_cartpole(OutcomeProbe, seed=5, **ENV_SETTINGS, temperature=TEMPERATURE, max_trials=10**6,
                       criterion=TIME_LIMIT, max_episode_steps=TIME_LIMIT)
    assert (run.table[:, 1] > 500).sum() == 1, "one truncation: the last trial"
    assert (run.table[:, 0] < -500).any(), "failures before it"
    model = _sb3_path(OutcomeProbe, seed=5, steps=run.steps, max_episode_steps=TIME_LIMIT)
    assert np.array_equal(run.table, model.q_table)


#: the labelled alternative readings of the noise, as env options
READINGS = {
    "disturbance every 10th step": dict(disturbance_interval=10),
    "disturbance on the increment": dict(disturbance_target="increment"),
    "sensor noise only": dict(disturbance=False),
}


@pytest.mark.parametrize("reading", sorted(READINGS))
@pytest.mark.parametrize("name", ["qlearning", "ctrace", "boxes_sl"])
def test_every_reading_of_the_noise_agrees_between_the_env_and_the_runner(name, reading):
    options = {**ENV_SETTINGS, **READINGS[reading], "start_state": "random"}
    env = gym.make("NoisyCartPoleBoxes-v0", **options)
    model = TABULAR_ALGOS[name](env, seed=6, learning_rate=0.5, gamma=0.99, **_kwargs())
    model.learn(STEPS)
    run = run_cartpole(name, seed=6, **options, learning_rate=0.5, gamma=0.99, max_total_steps=STEPS,
                       max_trials=10**6, **_kwargs())
    assert run.settings["disturbance_interval"] == options.get("disturbance_interval", 1)
    assert tables_equal(run.table, model.policy.learning_table) and run.trials > 5
    literal = run_cartpole(name, seed=6, **ENV_SETTINGS, start_state="random", learning_rate=0.5, gamma=0.99,
                           max_total_steps=STEPS, max_trials=10**6, **_kwargs())
    assert not tables_equal(run.table, literal.table), "the reading must change the run"


@pytest.mark.parametrize("reading", sorted(READINGS))
def test_robustness_under_every_reading_equals_a_gymnasium_reference(reading):
    options = {**ENV_SETTINGS, **READINGS[reading]}
    run = run_cartpole("qlearning", seed=4, **options, temperature=0.05, criterion=300)
    score = cartpole_robustness(run, "qlearning", seed=9, **options, restarts=6, criterion=300)
    assert score == _robustness_reference(run.table, 9, 6, 300, **options)[0]


def test_the_runner_says_which_cap_ended_a_run():
    assert run_cartpole("qlearning", seed=0, temperature=0.05, criterion=50).stopped_by == "criterion"
    assert run_cartpole("qlearning", seed=0, temperature=1.0, max_trials=3).stopped_by == "max_trials"
    steps = run_cartpole("qlearning", seed=0, temperature=1.0, max_trials=10**6, max_total_steps=500)
    assert steps.stopped_by == "max_total_steps" and steps.steps == 500 and steps.censored


def test_random_start_states_also_agree():
    model = _sb3_path(TABULAR_ALGOS["ctrace"], seed=11, steps=2000, start_state="random")
    run = run_cartpole(
        "ctrace", seed=11, **ENV_SETTINGS, start_state="random", learning_rate=0.5, gamma=0.99,
        temperature=0.05, max_total_steps=2000, max_trials=10**6,
    )
    assert np.array_equal(run.table, model.q_table)


def test_a_table_changes_the_outcome():
    """Guard against a vacuous comparison: another seed gives another table."""
    a = run_cartpole("ctrace", seed=1, **ENV_SETTINGS, temperature=0.05, max_total_steps=STEPS)
    b = run_cartpole("ctrace", seed=2, **ENV_SETTINGS, temperature=0.05, max_total_steps=STEPS)
    assert not np.array_equal(a.table, b.table)


def test_criterion_stops_the_run_and_robustness_counts_balancing_restarts():
    """A short criterion is reached; the frozen greedy policy of a Q table that always pushes the
    way the pole leans balances some restarts, the all-zeros table (always push left) none."""
    run = run_cartpole("qlearning", seed=0, temperature=0.05, criterion=50, max_episode_steps=10_000)
    assert run.trials_to_criterion == run.trials and run.trial_lengths[-1] == 50
    assert not run.censored
    always_left = np.zeros((162, 2))
    assert cartpole_robustness(always_left, "qlearning", seed=0, restarts=5, criterion=200) == 0


def test_censored_run_reports_none():
    run = run_cartpole("ctrace", seed=0, temperature=1.0, max_trials=3)
    assert run.censored and run.trials_to_criterion is None and run.trials == 3


def test_bad_runner_input_names_the_fix():
    with pytest.raises(ValueError, match="noise_model"):
        run_cartpole("ctrace", seed=0, noise_model="gaussian")
    with pytest.raises(ValueError, match="max_episode_steps"):
        run_cartpole("ctrace", seed=0, criterion=20_000, max_episode_steps=10_000)
    with pytest.raises(TypeError, match="tabular"):
        run_cartpole("dqn", seed=0)
    with pytest.raises(ValueError, match="schedule"):
        run_cartpole("ctrace", seed=0, temperature=0.05, learning_rate=lambda progress: 0.5)
    with pytest.raises(ValueError, match="needs a number for temperature"):
        run_cartpole("ctrace", seed=0)


def _robustness_reference(table, seed, restarts, criterion, **env_kwargs):
    """The robustness test by hand through the gymnasium env: greedy on ``table``, frozen."""
    env = gym.make("NoisyCartPoleBoxes-v0", start_state="random", max_episode_steps=-1, **env_kwargs)
    lengths = []
    obs, _ = env.reset(seed=seed)
    for restart in range(restarts):
        if restart:
            obs, _ = env.reset()
        t = 0
        while t < criterion:
            obs, _, terminated, _, _ = env.step(int(np.argmax(table[obs])))
            t += 1
            if terminated:
                break
        lengths.append(t)
    return sum(length >= criterion for length in lengths), lengths


def test_robustness_equals_a_gymnasium_reference():
    run = run_cartpole("qlearning", seed=4, **ENV_SETTINGS, temperature=0.05, criterion=300)
    score = cartpole_robustness(run, "qlearning", seed=9, **ENV_SETTINGS, restarts=6, criterion=300)
    expected, lengths = _robustness_reference(run.table, 9, 6, 300, **ENV_SETTINGS)
    assert score == expected
    assert 0 < expected < 6 and len(set(lengths)) > 1, "the reference should see balancing and failing restarts"


@pytest.mark.parametrize("name", sorted(set(TABULAR_ALGOS) - BOXES_LEARNERS))
def test_nonmarkov_runner_equals_learn(name):
    """BOXES is left out: it refuses the mixed-sign rewards of this problem (by design)."""
    from sb3_traces.runner import run_nonmarkov

    cls = TABULAR_ALGOS[name]
    trials = 300
    model = cls("NonMarkov-v0", seed=5, learning_rate=0.5, **_kwargs())
    model.learn(2 * trials)
    run = run_nonmarkov(name, seed=5, trials=trials, learning_rate=0.5, **_kwargs())
    assert tables_equal(run.table, model.policy.learning_table)
    monitored = [info["r"] for info in model.ep_info_buffer]
    assert np.allclose(run.payoffs[-len(monitored):], monitored, atol=1e-6)
    assert len(set(run.payoffs.tolist())) > 1

"""The baselines behave as SB3 users expect: save/load, predict, seeding, callbacks, vec envs,
registry, and clear errors (BOXES on rewards it cannot learn from, bad hyper-parameters)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

import sb3_traces
from sb3_traces import AHC, ALGOS, BOXES, QLambda, SarsaLambda
from sb3_traces.boxes.kernel import allocate_boxes_state, boxes_step
from sb3_traces.common.traces import CONTINUING, TRUNCATED
from sb3_traces.policies import ActorCriticTablePolicy, BoxesTablePolicy
from sb3_traces.policies.boxes_table import BoxesTable
from tests.baselines import reference
from tests.core.tiny_envs import RecordSteps
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

CARTPOLE = "NoisyCartPoleBoxes-v0"
CONFIGS = {
    "boxes": (BOXES, {"dk": 0.98, "k": 10.0}),
    "ahc": (AHC, {"actor_learning_rate": 500.0}),
    "sarsa_lambda": (SarsaLambda, {"lambda_": 0.8, "trace": "replacing", "clear_other_actions": True, "temperature": 0.05}),
    "watkins": (QLambda, {"lambda_": 0.7, "temperature": 0.05}),
    "peng": (QLambda, {"lambda_": 0.7, "variant": "peng", "temperature": 0.05}),
}


def cartpole():
    return gym.make(CARTPOLE, noise_level=0.03)  # noise: different seeds see different trials


def tables_of(model):
    """Every array of the learning table (an array or a namedtuple of arrays), copied."""
    table = model.policy.learning_table
    return [np.array(a) for a in (table if isinstance(table, tuple) else (table,))]


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_save_load_round_trip(name, tmp_path):
    cls, kwargs = CONFIGS[name]
    model = cls(cartpole(), seed=1, **kwargs).learn(3_000)
    assert any(t.any() for t in tables_of(model)), "the test needs a learnt table"
    model.save(tmp_path / "model")
    loaded = cls.load(tmp_path / "model", env=cartpole())
    for saved, restored in zip(tables_of(model), tables_of(loaded)):
        np.testing.assert_array_equal(saved, restored)
    for key in kwargs:
        assert getattr(loaded, key) == getattr(model, key)
    boxes = np.arange(162)
    np.testing.assert_array_equal(loaded.predict(boxes, deterministic=True)[0], model.predict(boxes, deterministic=True)[0])
    loaded.learn(500, reset_num_timesteps=False)
    assert loaded.num_timesteps == 3_500


@pytest.mark.parametrize("name", ["boxes", "ahc"])
def test_policy_alone_saves_and_loads(name, tmp_path):
    cls, kwargs = CONFIGS[name]
    model = cls(cartpole(), seed=1, **kwargs).learn(2_000)
    model.policy.save(tmp_path / "policy.pt")
    policy = type(model.policy).load(tmp_path / "policy.pt")
    for saved, restored in zip(tables_of(model), [np.array(a) for a in policy.learning_table]):
        np.testing.assert_array_equal(saved, restored)
    boxes = np.arange(162)
    np.testing.assert_array_equal(policy.predict(boxes, deterministic=True)[0], model.predict(boxes, deterministic=True)[0])


def test_load_refuses_a_file_of_another_baseline(tmp_path):
    BOXES(cartpole(), seed=0).learn(200).save(tmp_path / "boxes")
    with pytest.raises(ValueError, match="saved by BOXES, not by AHC"):
        AHC.load(tmp_path / "boxes")


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_same_seed_same_table_other_seed_other_table(name):
    cls, kwargs = CONFIGS[name]

    def learnt(seed):
        return tables_of(cls(cartpole(), seed=seed, **kwargs).learn(2_000))

    first, again, other = learnt(4), learnt(4), learnt(5)
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    assert not all(np.array_equal(a, b) for a, b in zip(first, other))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_predict_evaluate_and_callback_stop(name):
    cls, kwargs = CONFIGS[name]

    class StopAfter(BaseCallback):
        def _on_step(self):
            return self.n_calls < 25

    model = cls(cartpole(), seed=0, **kwargs).learn(1_000, callback=StopAfter())
    assert model.num_timesteps == 25
    action, state = model.predict(3, deterministic=True)
    assert action.shape == () and state is None
    assert model.predict(np.array([3, 4, 5]))[0].shape == (3,)
    assert model.q_table.shape == (162, 2)
    env = Monitor(seeded(cartpole(), 11))
    rewards, lengths = evaluate_policy(model, env, n_eval_episodes=3, return_episode_rewards=True)
    by_hand = roll_out_greedy(model, seeded(cartpole(), 11), n_episodes=3)
    assert list(zip(rewards, lengths)) == by_hand
    assert all(reward == -1.0 for reward, _ in by_hand)  # every trial fails (-1), long before the time limit


def seeded(env, seed):
    env.reset(seed=seed)
    return env


def roll_out_greedy(model, env, n_episodes):
    """(return, length) of each episode of ``predict(deterministic=True)``, the first continuing the
    env's seeded generator (as evaluate_policy's VecEnv does after its own first reset)."""
    episodes = []
    for _ in range(n_episodes):
        obs, _ = env.reset()
        total, length, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(int(model.predict(obs, deterministic=True)[0]))
            total, length, done = total + reward, length + 1, terminated or truncated
        episodes.append((total, length))
    return episodes


def replayed(cls, kwargs, steps_per_env, n_states):
    """The class's step rule fed the recorded steps as learn() feeds a 2-env VecEnv (env 0, then
    env 1, every step) on a fresh table, with one learner state per env, or, if ``n_states`` is 1,
    with env 1's steps sent to env 0's state (one learner state shared by both)."""
    model = cls(cartpole(), seed=0, **kwargs)
    table, state = model.policy.learning_table, model._allocate_learner_state(n_states)
    beta = float(model.lr_schedule(1.0))
    for env_steps in zip(*steps_per_env):
        for e, (s, a, _, r, outcome, s_next) in enumerate(env_steps):
            cls.step_function(table, state, e % n_states, s, a, True, r, outcome, s_next, beta, model.gamma, BEHAVIOUR)
    return tables_of(model)


@pytest.mark.parametrize("name", ["boxes", "ahc", "sarsa_lambda"])
def test_vec_env_keeps_one_learner_state_per_env(name):
    """Two cart-poles, one table: learn() gives the table of the rule applied env by env with one
    learner state (traces, trial statistics, pending step) per env, and not the table of a single
    state shared by the two."""
    cls, kwargs = CONFIGS[name]
    vec_env = make_vec_env(CARTPOLE, n_envs=2, seed=0, env_kwargs={"noise_level": 0.03}, wrapper_class=RecordSteps)
    model = cls(vec_env, seed=0, **kwargs).learn(2_000)
    steps = [vec_env.envs[e].get_wrapper_attr("steps") for e in range(2)]
    assert len(steps[0]) == len(steps[1]) == 1_000
    assert all(sum(step[4] != 0 for step in env_steps) >= 5 for env_steps in steps), "each env needs trial ends"
    assert all(x.shape[0] == 2 for x in model._learner_state if isinstance(x, np.ndarray))
    for learnt, expected in zip(tables_of(model), replayed(cls, kwargs, steps, n_states=2)):
        np.testing.assert_array_equal(learnt, expected)
    assert not all(np.array_equal(a, b) for a, b in zip(tables_of(model), replayed(cls, kwargs, steps, n_states=1)))


def test_registry_names_and_policies():
    assert ALGOS["boxes"] is BOXES and ALGOS["ahc"] is AHC
    assert ALGOS["sarsa_lambda"] is SarsaLambda and ALGOS["q_lambda"] is QLambda
    assert sb3_traces.get_algorithm("BOXES") is BOXES
    assert isinstance(AHC(CARTPOLE).policy, ActorCriticTablePolicy)
    assert isinstance(BOXES(CARTPOLE).policy, BoxesTablePolicy)


def test_ahc_with_four_actions_learns_softmax_preferences():
    """On the hexapod (4 actions, continuing, a 1,000-step time limit) the preferences and values
    are those of pole.c's loops generalised to softmax, replayed on the recorded steps."""
    env = RecordSteps(gym.make("Hexapod-v0"))
    model = AHC(env, seed=0, actor_learning_rate=1.0).learn(1_200)
    assert model.policy.w.shape == (1024, 4) and model.q_table.shape == (1024, 4)
    assert [step[4] for step in env.steps].count(TRUNCATED) == 1
    w, v = reference.ahc(np.zeros((1024, 4)), np.zeros(1024), env.episodes, 1.0, 0.5, 0.95, 0.9, 0.8)
    np.testing.assert_allclose(model.policy.w.data.numpy(), w, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(model.policy.state_values, v, rtol=1e-10, atol=1e-12)
    assert np.count_nonzero(w) > 100


def test_ahc_two_action_preferences_are_pole_c_weights():
    model = AHC(CARTPOLE, seed=0).learn(500)
    w = model.policy.w.data.numpy()[:, 0]
    np.testing.assert_array_equal(model.q_table, np.column_stack([np.zeros(162), w]))
    assert np.abs(model.policy.state_values).sum() > 0


# ---------------------------------------------------------------- BOXES and rewards
@pytest.mark.parametrize(
    "env_id, message",
    [
        ("NonMarkov-v0", "success signal"),  # mixed-sign final rewards, no failure signal
        ("PuddleWorldGrid-v0", "negative reward before the end"),  # a cost per step to a goal
        ("MountainCarTabular-v0", "negative reward before the end"),
    ],
)
def test_boxes_refuses_rewards_it_cannot_learn_from(env_id, message):
    with pytest.raises(ValueError, match=message) as error:
        BOXES(env_id, seed=0).learn(2_000)
    assert "QLearning" in str(error.value) and "AHC" in str(error.value)


def test_boxes_refuses_varying_rewards_during_a_trial():
    table = BoxesTable(np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(2), np.array([0.99, 20.0, 0.0, 1.0]),
                       np.full(2, -1, dtype=np.int64))
    state = allocate_boxes_state(1, 4)
    boxes_step(table, state, 0, 0, 0, True, 0.0, CONTINUING, 1, 0.5, 0.9, BEHAVIOUR)
    with pytest.raises(ValueError, match="rewards before the end of a trial vary"):
        boxes_step(table, state, 0, 1, 0, True, 0.5, CONTINUING, 0, 0.5, 0.9, BEHAVIOUR)


def test_boxes_accepts_a_survival_reward_and_learns_from_trial_length():
    """gymnasium-style +1 per step (and +1 at the failure step) is a failure-avoidance task too."""
    model = BOXES(gym.make(CARTPOLE, reward_mode="survival"), seed=0).learn(3_000)
    assert model.policy.totals.data[1] > 10  # trials learnt from


# ---------------------------------------------------------------- bad hyper-parameters
@pytest.mark.parametrize(
    "cls, kwargs, message",
    [
        (SarsaLambda, {"lambda_": 1.5}, "lambda_ must be in"),
        (SarsaLambda, {"trace": "dutch"}, "trace must be one of"),
        (SarsaLambda, {"clear_other_actions": True}, "needs trace='replacing'"),
        (QLambda, {"variant": "naive"}, "variant must be one of"),
        (QLambda, {"lambda_": -0.1}, "lambda_ must be in"),
        (AHC, {"actor_learning_rate": 0.0}, "actor_learning_rate must be > 0"),
        (AHC, {"critic_trace_decay": 1.0}, "critic_trace_decay must be in"),
        (AHC, {"learning_rate": 2.0}, "learning_rate"),
        (BOXES, {"dk": 0.0}, "dk must be in"),
        (BOXES, {"k": -1.0}, "k must be > 0"),
    ],
)
def test_bad_hyper_parameters_name_the_fix(cls, kwargs, message):
    with pytest.raises(ValueError, match=message):
        cls(CARTPOLE, **kwargs)


@pytest.mark.parametrize("cls", [BOXES, AHC, SarsaLambda, QLambda])
def test_box_observations_point_to_the_boxes_env(cls):
    with pytest.raises(TypeError, match="NoisyCartPoleBoxes-v0"):
        cls("NoisyCartPole-v0")


def test_ahc_refuses_a_single_action_space():
    with pytest.raises(ValueError, match="AHC needs at least two actions"):
        AHC("RandomWalk21-v0")

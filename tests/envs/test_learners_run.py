"""The usage lines run as written, and learn what the rules define: tabular learners and SB3's deep
RL on the same envs.

A tabular run on an env id equals the same run on the env made by hand and recorded, and its table
equals the definition (``tests/core/reference.py``) replayed on the recorded steps: the env's own
episode ends (the hexapod's time limit, the cart-pole's failures, the non-Markov trials) reach the
learner as they should.
"""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.env_checker import check_env

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces import CTrace
from tests.core.reference import ReferenceLearner
from tests.core.tiny_envs import RecordSteps


@pytest.mark.parametrize("env_id, steps", [("Hexapod-v0", 2000), ("NonMarkov-v0", 500), ("NoisyCartPoleBoxes-v0", 500)])
def test_ctrace_as_written_learns_what_the_definition_gives(env_id, steps):
    as_written = CTrace(env_id, seed=0).learn(steps)
    env = RecordSteps(gym.make(env_id))
    recorded = CTrace(env, seed=0).learn(steps)
    np.testing.assert_array_equal(recorded.q_table, as_written.q_table)
    reference = ReferenceLearner("ctrace", np.zeros_like(recorded.q_table), 1, recorded.gamma)
    # q_init="optimistic": entries never updated hold the largest discounted run of rewards seen
    non_policy, run, best = 0, 0.0, 0.0
    for s, a, _, r, outcome, s_next in env.steps:
        run = r + recorded.gamma * run
        if run > best:
            reference.q[reference.q == best] = run
            best = run
        non_policy += not reference.step(0, s, a, r, outcome, s_next, 0.5)
        if outcome:  # the episode ended (terminated or truncated): the next reward starts a new run
            run = 0.0
    np.testing.assert_allclose(recorded.q_table, reference.q, rtol=1e-10, atol=1e-12)
    assert len(env.steps) == steps and non_policy > 0 and np.count_nonzero(reference.q) > 0
    assert recorded.initial_value == best


@pytest.mark.parametrize("env_id", ["HexapodContinuous-v0", "NoisyCartPole-v0"])
def test_the_continuous_envs_pass_sb3s_env_checker(env_id):
    check_env(gym.make(env_id).unwrapped, warn=True)


def test_dqn_runs_on_the_continuous_hexapod():
    model = DQN("MlpPolicy", "HexapodContinuous-v0", seed=0).learn(300)
    assert model.num_timesteps == 300 and model.replay_buffer.size() == 300


def test_ppo_runs_on_the_noisy_cartpole():
    model = PPO("MlpPolicy", "NoisyCartPole-v0", n_steps=64, batch_size=32, n_epochs=1, seed=0).learn(128)
    assert model.num_timesteps == 128 and model._n_updates == 2

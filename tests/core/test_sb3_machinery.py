"""The tabular learners behave as SB3 users expect: callbacks, logging, save/load, vec envs, seeds."""

from __future__ import annotations

import glob

import numpy as np
import pytest
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CheckpointCallback,
    EvalCallback,
    StopTrainingOnRewardThreshold,
)
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import IdentityEnv
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_traces import ALGOS, CTrace, PTrace, QLearning, QTrace, TabularQPolicy
from tests.core.tiny_envs import MultiDiscreteCorridor, TwoStepMDP

ALL = [QLearning, PTrace, QTrace, CTrace]


@pytest.mark.parametrize("algorithm", ALL)
def test_save_load_predict_gives_identical_actions_and_table(algorithm, tmp_path):
    model = algorithm(IdentityEnv(5, ep_length=20), temperature=0.5, seed=1).learn(2_000)
    model.save(tmp_path / "model")
    loaded = algorithm.load(tmp_path / "model", env=IdentityEnv(5, ep_length=20))
    np.testing.assert_array_equal(loaded.q_table, model.q_table)
    observations = np.arange(5)
    assert np.array_equal(loaded.predict(observations, deterministic=True)[0], model.predict(observations, deterministic=True)[0])
    assert loaded.gamma == model.gamma and loaded.temperature == model.temperature
    loaded.learn(500, reset_num_timesteps=False)  # continue training after load
    assert loaded.num_timesteps == 2_500


def test_same_seed_gives_identical_tables_and_different_seeds_differ():
    def table(seed):
        return CTrace(IdentityEnv(4, ep_length=10), temperature=0.7, seed=seed).learn(1_500).q_table.copy()

    np.testing.assert_array_equal(table(7), table(7))
    assert not np.array_equal(table(7), table(8))


def test_reset_num_timesteps_false_continues_counting_and_episodes():
    model = QLearning(TwoStepMDP(), seed=0).learn(100)
    episodes = model._episode_num
    model.learn(100, reset_num_timesteps=False)
    assert model.num_timesteps == 200 and model._episode_num > episodes


@pytest.mark.parametrize("algorithm", [CTrace, PTrace])
def test_vec_env_with_four_envs_trains_one_shared_table(algorithm):
    vec_env = make_vec_env(lambda: TwoStepMDP(), n_envs=4, seed=0)
    model = algorithm(vec_env, learning_rate=0.2, gamma=0.9, temperature=20.0, seed=0).learn(8_000)
    assert model._learner_state.clock.shape == (4,)  # one trace set per env
    np.testing.assert_allclose(model.q_table, TwoStepMDP.value_iteration(0.9), atol=1e-6)


def test_multidiscrete_observations_index_the_table():
    model = CTrace(MultiDiscreteCorridor(), gamma=0.9, temperature=0.5, q_init=0.0, seed=0).learn(3_000)
    assert model.q_table.shape == (9, 2)
    assert model.q_table[np.ravel_multi_index((2, 1), (3, 3)), 1] == pytest.approx(1.0)
    assert model.q_table[np.ravel_multi_index((0, 0), (3, 3))].max() == pytest.approx(0.9**3, abs=1e-6)


def test_callback_returning_false_stops_training():
    class StopAt(BaseCallback):
        def _on_step(self) -> bool:
            return self.num_timesteps < 37

    model = CTrace(TwoStepMDP(), seed=0).learn(10_000, callback=StopAt())
    assert model.num_timesteps == 37


def test_eval_checkpoint_and_reward_threshold_callbacks(tmp_path):
    eval_env = Monitor(IdentityEnv(3, ep_length=10))
    stop = StopTrainingOnRewardThreshold(reward_threshold=9.5, verbose=0)
    eval_callback = EvalCallback(
        eval_env, callback_on_new_best=stop, eval_freq=500, n_eval_episodes=3, best_model_save_path=str(tmp_path), verbose=0
    )
    checkpoint = CheckpointCallback(save_freq=200, save_path=str(tmp_path / "ckpt"), name_prefix="ctrace")
    model = CTrace(IdentityEnv(3, ep_length=10), gamma=0.0, temperature=0.3, seed=0)  # a bandit: gamma 0
    model.learn(50_000, callback=[eval_callback, checkpoint])
    assert model.num_timesteps == 500, "the reward threshold should have stopped training at the first evaluation"
    assert eval_callback.best_mean_reward >= 9.5
    assert glob.glob(str(tmp_path / "ckpt" / "ctrace_*_steps.zip"))
    assert CTrace.load(tmp_path / "best_model").q_table.shape == (3, 3)


def test_evaluate_policy_and_greedy_predict():
    model = QLearning(IdentityEnv(3, ep_length=10), gamma=0.0, temperature=0.3, seed=0).learn(3_000)
    mean_reward, _ = evaluate_policy(model, Monitor(IdentityEnv(3, ep_length=10)), n_eval_episodes=5)
    assert mean_reward == 10.0
    action, state = model.predict(np.int64(2), deterministic=True)
    assert action.shape == () and int(action) == 2 and state is None


def test_tensorboard_log_has_the_trace_scalars(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    CTrace(TwoStepMDP(), temperature=2.0, tensorboard_log=str(tmp_path), log_interval=50, seed=0).learn(2_000, tb_log_name="run")
    (event_dir,) = glob.glob(str(tmp_path / "run_*"))
    tags = set(EventAccumulator(event_dir).Reload().Tags()["scalars"])
    for tag in ("rollout/ep_rew_mean", "trace/non_policy_share", "trace/mean_active_pairs", "train/mean_abs_q", "time/fps"):
        assert tag in tags


def test_progress_bar_and_verbose_logging_run(capsys):
    CTrace(TwoStepMDP(), verbose=1, log_interval=100, seed=0).learn(600, progress_bar=True)
    out = capsys.readouterr().out
    assert "non_policy_share" in out and "mean_active_pairs" in out


def test_registry_and_policy_alias():
    assert ALGOS["ctrace"] is CTrace and ALGOS["qlearning"] is QLearning and "dqn" in ALGOS and "ppo" in ALGOS
    # SB3's positional habit (policy first) works too
    model = CTrace("TabularQPolicy", TwoStepMDP())
    assert isinstance(model.policy, TabularQPolicy) and model.get_env() is not None


def test_policy_saves_and_loads_on_its_own(tmp_path):
    model = CTrace(TwoStepMDP(), temperature=0.5, exploration="epsilon_greedy", epsilon=0.2, seed=0).learn(300)
    model.policy.save(tmp_path / "policy.pth")
    policy = TabularQPolicy.load(tmp_path / "policy.pth")
    np.testing.assert_array_equal(policy.q_table, model.q_table)
    assert (policy.exploration, policy.epsilon) == ("epsilon_greedy", 0.2)


def test_load_takes_an_env_id_like_the_constructor(tmp_path):
    import sb3_traces  # noqa: F401  (registers NonMarkov-v0)

    CTrace("NonMarkov-v0", seed=0).learn(200).save(tmp_path / "m")
    model = CTrace.load(tmp_path / "m", env="NonMarkov-v0")
    assert model.get_env() is not None and model.learn(100, reset_num_timesteps=False).num_timesteps == 300

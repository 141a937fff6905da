"""What SB3 users expect of CTraceDQN / PTraceDQN: DQN at horizon 1, save/load, predict, callbacks,
TensorBoard, several envs, image observations, learning on, bad input with a message naming the fix."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import FakeImageEnv
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_traces import ALGOS, CTraceDQN, PTraceDQN
from tests.ecosystem.events import load_run, scalars

FAST = dict(learning_starts=100, target_update_interval=100, buffer_size=5_000, device="cpu")


def parameters(model):
    return {name: value.clone() for name, value in model.policy.state_dict().items()}


def test_registered_by_name():
    assert ALGOS["ctrace_dqn"] is CTraceDQN and ALGOS["ptrace_dqn"] is PTraceDQN


def test_horizon_one_trains_exactly_as_dqn():
    """1-step segments are DQN's targets, and the same draws make the same samples: bit for bit."""
    dqn = DQN("MlpPolicy", "CartPole-v1", seed=3, **FAST).learn(1_500)
    ctrace = CTraceDQN("MlpPolicy", "CartPole-v1", seed=3, horizon=1, **FAST).learn(1_500)
    for (name, expected), actual in zip(parameters(dqn).items(), parameters(ctrace).values()):
        assert th.equal(expected, actual), name


def test_longer_segments_train_differently_from_dqn():
    dqn = DQN("MlpPolicy", "CartPole-v1", seed=3, **FAST).learn(1_500)
    ctrace = CTraceDQN("MlpPolicy", "CartPole-v1", seed=3, **FAST).learn(1_500)
    assert not all(th.equal(a, b) for a, b in zip(parameters(dqn).values(), parameters(ctrace).values()))


@pytest.mark.parametrize("algorithm", [CTraceDQN, PTraceDQN])
def test_save_load_round_trip(tmp_path, algorithm):
    model = algorithm("MlpPolicy", "CartPole-v1", seed=0, cut_rule="training", **FAST).learn(600)
    model.save(tmp_path / "model")
    model.save_replay_buffer(tmp_path / "buffer")
    loaded = algorithm.load(tmp_path / "model", env=model.get_env())
    assert (loaded.horizon, loaded.cut_rule, loaded.gamma) == (model.horizon, model.cut_rule, model.gamma)
    for name, value in parameters(model).items():
        assert th.equal(value, parameters(loaded)[name]), name
    observations = np.random.default_rng(0).normal(size=(20, 4)).astype(np.float32)
    np.testing.assert_array_equal(model.predict(observations, deterministic=True)[0], loaded.predict(observations, deterministic=True)[0])
    loaded.load_replay_buffer(tmp_path / "buffer")
    np.testing.assert_array_equal(loaded.replay_buffer.policy_actions, model.replay_buffer.policy_actions)
    loaded.learn(300, reset_num_timesteps=False)
    assert loaded.num_timesteps == 900
    by_id = algorithm.load(tmp_path / "model", env="CartPole-v1")  # an env id, as the constructor takes
    assert by_id.get_env().observation_space == model.observation_space


def test_load_refuses_another_algorithms_file(tmp_path):
    DQN("MlpPolicy", "CartPole-v1", device="cpu").save(tmp_path / "dqn")
    with pytest.raises(ValueError, match="not from sb3_traces.*not by CTraceDQN"):
        CTraceDQN.load(tmp_path / "dqn")
    CTraceDQN("MlpPolicy", "CartPole-v1", device="cpu").save(tmp_path / "ctrace")
    with pytest.raises(ValueError, match="saved by CTraceDQN, not by PTraceDQN: load it with CTraceDQN.load"):
        PTraceDQN.load(tmp_path / "ctrace")


def test_callbacks_and_tensorboard(tmp_path):
    eval_env = make_vec_env("CartPole-v1", n_envs=1, seed=5)
    evaluation = EvalCallback(eval_env, eval_freq=250, n_eval_episodes=2, log_path=str(tmp_path / "eval"))
    checkpoints = CheckpointCallback(save_freq=400, save_path=str(tmp_path / "checkpoints"), name_prefix="ctrace")
    model = CTraceDQN("MlpPolicy", "CartPole-v1", seed=0, tensorboard_log=str(tmp_path / "tb"), **FAST)
    model.learn(800, callback=[evaluation, checkpoints], log_interval=1)
    assert len(np.load(tmp_path / "eval" / "evaluations.npz")["timesteps"]) == 3
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["ctrace_400_steps.zip", "ctrace_800_steps.zip"]
    CTraceDQN.load(tmp_path / "checkpoints" / "ctrace_800_steps.zip")
    run = load_run(tmp_path / "tb")
    lengths = [value for _, value in scalars(run, "train/segment_length")]
    assert lengths and all(value >= 1.0 for value in lengths)
    assert scalars(run, "rollout/ep_len_mean")


def test_several_envs_keep_their_own_segments():
    env = make_vec_env("CartPole-v1", n_envs=3, seed=0)
    model = CTraceDQN("MlpPolicy", env, seed=0, **FAST).learn(900)
    buffer = model.replay_buffer
    assert buffer.policy_actions.shape == (buffer.buffer_size, 3)
    assert buffer.pos == 300 and buffer.dones[:300].sum(axis=0).min() >= 1  # every env ended episodes
    mean_reward, _ = evaluate_policy(model, env, n_eval_episodes=3)
    assert mean_reward > 0


def test_image_observations_with_cnn_policy():
    env = FakeImageEnv(screen_height=40, screen_width=40, n_channels=1, discrete=True)
    model = CTraceDQN("CnnPolicy", env, seed=0, learning_starts=20, buffer_size=200, batch_size=8, cut_rule="training",
                      device="cpu", policy_kwargs={"features_extractor_kwargs": {"features_dim": 16}})
    model.learn(60)
    assert model.replay_buffer.observations.shape[2:] == (1, 40, 40)  # SB3 transposed them for the CNN
    assert model.logger.name_to_value["train/segment_length"] >= 1.0


def test_ptrace_logs_the_share_of_usable_samples():
    model = PTraceDQN("MlpPolicy", "CartPole-v1", seed=0, **FAST).learn(600)
    used = model.logger.name_to_value["train/used_fraction"]
    assert 0.0 < used < 1.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"cut_rule": "sometimes"}, "cut_rule must be one of"),
        ({"replay_buffer_class": ReplayBuffer}, "needs a SegmentReplayBuffer"),
        ({"horizon": 0}, "horizon must be a whole number"),
    ],
)
def test_bad_input_names_the_fix(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CTraceDQN("MlpPolicy", "CartPole-v1", **kwargs)


def test_ptrace_refuses_a_horizon():
    with pytest.raises(ValueError, match="pure returns.*use horizon=None"):
        PTraceDQN("MlpPolicy", "CartPole-v1", horizon=5)


def test_dict_observations_are_refused():
    from stable_baselines3.common.envs import SimpleMultiObsEnv

    from stable_baselines3.dqn.policies import MultiInputPolicy

    with pytest.raises(ValueError, match="does not support Dict observations.*FlattenObservation"):
        CTraceDQN(MultiInputPolicy, SimpleMultiObsEnv())


def test_segment_buffer_refuses_memory_optimisation():
    from sb3_traces.ctrace_dqn import SegmentReplayBuffer

    with pytest.raises(ValueError, match="optimize_memory_usage=False"):
        SegmentReplayBuffer(10, spaces.Box(-1, 1, (1,)), spaces.Discrete(2), optimize_memory_usage=True,
                            handle_timeout_termination=False)


@pytest.mark.parametrize("algorithm", [CTraceDQN, PTraceDQN])
def test_docstring_names_every_constructor_parameter_once(algorithm):
    """As the tabular learners': ``help(CTraceDQN)`` lists every parameter, DQN's shared ones with
    SB3's own text (written once), and names the paper."""
    import inspect
    import re

    documented = re.findall(r"^:param (\w+):", inspect.getdoc(algorithm), flags=re.MULTILINE)
    taken = list(inspect.signature(algorithm.__init__).parameters)[1:]
    assert [name for name in taken if name not in documented] == []
    assert len(documented) == len(set(documented))
    assert "Paper:" in algorithm.__doc__
    assert ":param buffer_size: size of the replay buffer" in algorithm.__doc__  # DQN's text
    assert "cut_rule: where the policy actions are judged" in algorithm.__doc__  # CTraceDQN's own


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Acrobot-v1", "LunarLander-v3", "MountainCar-v0"])
@pytest.mark.parametrize("algorithm", [CTraceDQN, PTraceDQN])
def test_save_load_on_each_suite_env_with_its_shipped_settings(tmp_path, env_id, algorithm):
    """The shipped rl-zoo3 entry of each suite env (a short run of it), saved, loaded by env id,
    acting and going on learning as before."""
    from sb3_traces.ctrace_dqn.zoo_settings import ENTRIES

    entry = {k: v for k, v in ENTRIES[env_id].items() if k not in ("n_timesteps", "callback")}
    entry.update(learning_starts=50, buffer_size=1_000, train_freq=4, gradient_steps=1)
    model = algorithm("MlpPolicy", env_id, seed=0, device="cpu", **entry).learn(200)
    model.save(tmp_path / "model")
    loaded = algorithm.load(tmp_path / "model", env=env_id)
    assert (loaded.gamma, loaded.batch_size, loaded.policy.net_arch) == (entry["gamma"], entry["batch_size"], [256, 256])
    for name, value in parameters(model).items():
        assert th.equal(value, parameters(loaded)[name]), name
    observations = np.stack([model.observation_space.sample() for _ in range(20)])
    np.testing.assert_array_equal(model.predict(observations, deterministic=True)[0], loaded.predict(observations, deterministic=True)[0])
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded.num_timesteps == 300

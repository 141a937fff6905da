"""Every registered id passes gymnasium's and SB3's env checkers, bare and namespaced."""

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces.envs import ENV_IDS

ALL_IDS = [*ENV_IDS, *(f"sb3_traces/{env_id}" for env_id in ENV_IDS)]
EXPECTED_LIMITS = {
    "NoisyCartPole-v0": 10_000,
    "NoisyCartPoleBoxes-v0": 10_000,
    "NonMarkov-v0": None,
    "Hexapod-v0": 1000,
    "HexapodContinuous-v0": 1000,
    "HexapodPhysics-v0": 1000,
    "HexapodPhysicsContinuous-v0": 1000,
}


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_checkers_pass(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        # gymnasium's own CartPole has the same infinite velocity bounds
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value")
        gym_check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_noisy_settings_pass_the_checker(env_id):
    kwargs = {}
    if "CartPole" in env_id:
        kwargs = dict(noise_model="normalised", noise_level=0.08, start_state="random")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value")
        gym_check_env(gym.make(env_id, **kwargs).unwrapped)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_time_limits(env_id):
    assert gym.spec(env_id).max_episode_steps == EXPECTED_LIMITS[env_id]
    assert gym.spec(f"sb3_traces/{env_id}").max_episode_steps == EXPECTED_LIMITS[env_id]


def wrapper_types(env):
    types = []
    while isinstance(env, gym.Wrapper):
        types.append(type(env))
        env = env.env
    return types


def test_time_limit_can_be_removed():
    assert gym.wrappers.TimeLimit in wrapper_types(gym.make("NoisyCartPole-v0"))
    assert gym.wrappers.TimeLimit not in wrapper_types(gym.make("NoisyCartPole-v0", max_episode_steps=-1))
    assert gym.wrappers.TimeLimit not in wrapper_types(gym.make("Hexapod-v0", max_episode_steps=-1))


def test_hexapod_continuous_variant_has_box_observations():
    env = gym.make("HexapodContinuous-v0")
    assert isinstance(env.observation_space, gym.spaces.Box)
    assert env.observation_space.shape == (6,)
    assert env.observation_space.dtype.name == "float32"
    assert gym.make("Hexapod-v0").observation_space == gym.spaces.Discrete(1024)


def test_reregistering_is_silent():
    from sb3_traces.envs.registration import register_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        register_env("Hexapod-v0", "sb3_traces.envs.hexapod.env:HexapodEnv")

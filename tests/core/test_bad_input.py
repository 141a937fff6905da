"""Bad input gets a clear error that names the fix (DESIGN.md, "Errors and safety")."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import DQN

from sb3_traces import CTrace, PTrace, QLearning
from sb3_traces.common.observation import TABULAR_FORMS
from tests.core.tiny_envs import RewardEnv, TwoStepMDP


def test_box_observations_point_to_the_discretising_wrapper():
    with pytest.raises(TypeError, match="DiscretizeObservation"):
        CTrace(gym.make("CartPole-v1"))


@pytest.mark.parametrize("box_env, table_env", sorted(TABULAR_FORMS.items()))
def test_a_box_observation_env_of_ours_names_its_tabular_form(box_env, table_env):
    assert isinstance(gym.spec(box_env).make().observation_space, gym.spaces.Box)
    assert isinstance(gym.spec(table_env).make().observation_space, (gym.spaces.Discrete, gym.spaces.MultiDiscrete))
    with pytest.raises(TypeError, match=f"'{table_env}' for '{box_env}'"):
        CTrace(box_env)


def test_non_discrete_actions_are_refused():
    with pytest.raises(TypeError, match="Discrete action space"):
        CTrace(gym.make("Pendulum-v1"))


@pytest.mark.parametrize("beta", [0.0, -0.1, 1.5, float("nan")])
def test_learning_rate_outside_0_1(beta):
    with pytest.raises(ValueError, match=r"learning_rate \(beta\) must be in \(0, 1\]"):
        CTrace(TwoStepMDP(), learning_rate=beta)


def test_learning_rate_schedule_leaving_0_1():
    with pytest.raises(ValueError, match="beta"):
        CTrace(TwoStepMDP(), learning_rate=lambda progress: 2.0 * progress)


@pytest.mark.parametrize("gamma", [1.0, -0.5, 2.0])
def test_gamma_outside_0_1(gamma):
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\)"):
        PTrace(TwoStepMDP(), gamma=gamma)


@pytest.mark.parametrize("temperature", [0.0, -1.0])
def test_temperature_not_positive(temperature):
    with pytest.raises(ValueError, match="temperature must be > 0"):
        QLearning(TwoStepMDP(), temperature=temperature)


@pytest.mark.parametrize("reward", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_reward_names_the_step_and_leaves_the_table_intact(reward):
    model = CTrace(RewardEnv(reward, bad_after=5), seed=0)
    with pytest.raises(ValueError, match=r"env 0 returned the reward .* at timestep 5"):
        model.learn(100)
    assert np.isfinite(model.q_table).all() and model.num_timesteps == 5


def test_loading_a_file_saved_by_another_algorithm(tmp_path):
    PTrace(TwoStepMDP()).save(tmp_path / "ptrace")
    with pytest.raises(ValueError, match=r"saved by PTrace, not by CTrace: load it with PTrace.load"):
        CTrace.load(tmp_path / "ptrace")
    DQN("MlpPolicy", gym.make("CartPole-v1"), learning_starts=0).save(tmp_path / "dqn")
    with pytest.raises(ValueError, match="not from sb3_traces"):
        CTrace.load(tmp_path / "dqn")


def test_deep_policy_name_gets_a_tabular_hint():
    with pytest.raises(TypeError, match="environment first"):
        CTrace("MlpPolicy", TwoStepMDP())


def test_unknown_exploration_mode():
    with pytest.raises(ValueError, match="exploration must be"):
        CTrace(TwoStepMDP(), exploration="softmax")


def test_out_of_range_observation_is_caught_before_the_table():
    model = CTrace(TwoStepMDP())
    with pytest.raises(ValueError, match="outside the observation space"):
        model.predict(np.int64(5))


# ---------------------------------------------------------------- schedules over their whole range
@pytest.mark.parametrize(
    "kwargs, message",
    [
        # fine at both ends (0.5), out of range only for progress in (0.4, 0.6)
        ({"learning_rate": lambda p: 1.5 if 0.4 < p < 0.6 else 0.5},
         r"learning_rate \(beta\) must be in \(0, 1\], got 1.5 at progress remaining 0.599"),
        # T = 1 at both ends, 1 - 6 p (1 - p) <= 0 for p <= 0.7887
        ({"temperature": lambda p: 1.0 - 6.0 * p * (1.0 - p)},
         "temperature must be > 0 and finite, got .* at progress remaining 0.788 "),
        ({"epsilon": lambda p: float("nan") if 0.2 < p < 0.3 else 0.1},
         r"epsilon must be in \[0, 1\], got nan at progress remaining 0.299"),
    ],
)
def test_a_schedule_is_checked_between_its_ends(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CTrace(TwoStepMDP(), **kwargs)


def test_a_schedule_set_after_construction_is_checked_by_learn():
    model = CTrace(TwoStepMDP(), seed=0)
    model.temperature = lambda p: 0.5 if p > 0.1 else 0.0
    with pytest.raises(ValueError, match="temperature must be > 0 and finite, got 0.0 at progress remaining 0.1"):
        model.learn(10)


def test_a_schedule_that_raises_names_the_progress():
    message = "the learning_rate schedule raised ZeroDivisionError: .* at progress remaining 0.5"
    with pytest.raises(ValueError, match=message):
        CTrace(TwoStepMDP(), learning_rate=lambda p: min(1.0, abs(1.0 / (p - 0.5))))


@pytest.mark.parametrize("temperature", [float("inf"), float("nan")])
def test_temperature_must_be_finite(temperature):
    with pytest.raises(ValueError, match="temperature must be > 0 and finite"):
        QLearning(TwoStepMDP(), temperature=temperature)


@pytest.mark.parametrize("q_init", [float("nan"), float("inf"), -float("inf")])
def test_q_init_must_be_finite(q_init):
    with pytest.raises(ValueError, match="q_init must be finite, got .*Use e.g. q_init=0.0"):
        CTrace(TwoStepMDP(), q_init=q_init)


# ---------------------------------------------------------------- strings from configs
@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"learning_rate": "0.5"},
         r"learning_rate must be a number or a schedule .*got the string '0.5'.*float\('0.5'\)"),
        ({"temperature": "2.0"}, r"temperature must be a number or a schedule .*got the string '2.0'"),
        ({"gamma": "0.99"}, r"gamma must be a number, got the string '0.99'"),
        ({"q_init": "1"}, r"q_init must be a number, got the string '1'"),
        ({"epsilon": lambda p: "0.1"},
         r"the epsilon schedule's value at progress remaining 1 must be a number, got the string '0.1'"),
    ],
)
def test_strings_get_a_hint_to_convert(kwargs, message):
    with pytest.raises(TypeError, match=message):
        CTrace(TwoStepMDP(), **kwargs)


def test_learn_with_a_string_step_count_says_to_convert_it():
    model = CTrace(TwoStepMDP(), seed=0)
    with pytest.raises(TypeError, match=r"CTrace.learn: total_timesteps .* got the string '100'.*int\('100'\)"):
        model.learn("100")
    assert model.num_timesteps == 0


@pytest.mark.parametrize(
    "steps, message", [(100.5, "must be a whole number"), (-5, "must be >= 0"), (float("nan"), "whole number")]
)
def test_learn_refuses_a_step_count_that_is_no_count(steps, message):
    with pytest.raises(ValueError, match=message):
        CTrace(TwoStepMDP(), seed=0).learn(steps)


def test_learn_takes_a_float_step_count_as_sb3_does():
    assert CTrace(TwoStepMDP(), seed=0).learn(1e3).num_timesteps == 1_000


class _FloatStates(gym.Env):
    """A Discrete(4) env whose observations come out as floats: 2.7 after the first step."""

    observation_space = gym.spaces.Discrete(4)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 1.0, {}

    def step(self, action):
        return 2.7, 0.0, False, False, {}


def test_a_float_observation_is_refused_naming_the_discretising_wrapper_not_truncated():
    model = CTrace(_FloatStates(), seed=0)
    with pytest.raises(ValueError, match=r"observation 2.7 is not a whole number.*DiscretizeObservation"):
        model.learn(10)
    with pytest.raises(ValueError, match=r"not a whole number.*DiscretizeObservation"):
        model.predict(np.array(2.7))
    assert model.predict(np.array(2.0))[0] in (0, 1)  # a whole float is a state

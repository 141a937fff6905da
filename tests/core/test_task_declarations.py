"""``gamma=None`` and ``relative_temperature=None`` take what an env declares for its task
(``metadata["discount"]``, ``metadata["relative_temperature"]``), else 0.99 and the learner's own."""

from __future__ import annotations

import gymnasium as gym
import pytest

from sb3_traces import CTrace, PTrace, QLearning, SarsaLambda
from sb3_traces.envs.hexapod.env import HexapodEnv
from sb3_traces.hardware.serial_env import HexapodSerialEnv


@pytest.mark.parametrize(("env_id", "gamma"), [("Hexapod-v0", 0.9), ("HexapodContinuous-v0", 0.9),
                                               ("NonMarkov-v0", 0.99), ("NoisyCartPoleBoxes-v0", 0.99)])
def test_the_default_discount_is_the_declared_one(env_id, gamma):
    env = gym.make(env_id)
    assert env.metadata.get("discount", 0.99) == gamma
    if env_id != "HexapodContinuous-v0":  # a Box observation: no table
        assert CTrace(env_id).gamma == gamma
        assert QLearning(env_id, gamma=0.5).gamma == 0.5  # a given discount wins


@pytest.mark.parametrize("algorithm", [CTrace, QLearning, SarsaLambda, PTrace])
def test_the_default_relative_temperature_is_the_declared_one_else_the_learners_own(algorithm):
    declared = HexapodEnv.metadata["relative_temperature"]
    assert algorithm("Hexapod-v0").relative_temperature == declared
    assert algorithm(gym.make("Hexapod-v0")).relative_temperature == declared  # an Env instance too
    assert algorithm("Hexapod-v0", relative_temperature=0.01).relative_temperature == 0.01  # a given ratio wins
    assert "relative_temperature" not in gym.make("NoisyCartPoleBoxes-v0").metadata
    assert algorithm("NoisyCartPoleBoxes-v0").relative_temperature == algorithm.default_relative_temperature


def test_a_bad_declared_relative_temperature_is_refused_naming_the_setting():
    env = gym.make("NoisyCartPoleBoxes-v0")
    env.unwrapped.metadata = {**env.unwrapped.metadata, "relative_temperature": -1.0}
    with pytest.raises(ValueError, match="relative_temperature must be a finite number > 0"):
        CTrace(env)


def test_the_real_robot_declares_the_simulator_s_task():
    """HexapodSerial-v0 is the simulated task on hardware: the same default horizon and exploration."""
    assert HexapodSerialEnv.metadata["discount"] == HexapodEnv.metadata["discount"] == 0.9
    assert HexapodSerialEnv.metadata["relative_temperature"] == HexapodEnv.metadata["relative_temperature"]

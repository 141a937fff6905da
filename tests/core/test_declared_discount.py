"""``gamma=None`` takes the discount an env declares (``metadata["discount"]``), else 0.99."""

from __future__ import annotations

import gymnasium as gym
import pytest

from sb3_traces import CTrace, QLearning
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


def test_the_real_robot_declares_the_simulator_s_discount():
    """HexapodSerial-v0 is the simulated task on hardware: the same default horizon."""
    assert HexapodSerialEnv.metadata["discount"] == HexapodEnv.metadata["discount"] == 0.9

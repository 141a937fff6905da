"""``HexapodSerial-v0`` end to end against the MuJoCo robot behind the emulated board (``--physics``)."""

import ast
import sys

import gymnasium as gym
import numpy as np
import pytest

from sb3_traces.envs import alternating_tripod_gait
from sb3_traces.hardware.physics_emulator import PhysicsEmulator
from sb3_traces.hardware.urlhandler.protocol_hexapod import plug, unplug
from tests.hardware.emulated import FAST
from tests.hardware.test_training import _start_server

TIME_SCALE = 10.0  # emulated seconds per real second: a 0.36 s robot step takes 36 ms


def test_the_gait_walks_over_the_wire_on_the_physics_robot():
    emulator = plug("physics0", PhysicsEmulator(seed=0, time_scale=TIME_SCALE))
    env = gym.make("HexapodSerial-v0", port="hexapod://physics0",
                   **{**FAST, "control_period": 0.36 / TIME_SCALE})
    answers = []

    def recording(read_pulses):
        def read():
            answers.append(read_pulses())
            return answers[-1]
        return read

    try:
        obs, _ = env.reset(seed=0)  # connects to the board
        env.unwrapped.board.read_pulses = recording(env.unwrapped.board.read_pulses)
        forward = 0
        for _ in range(15):
            obs, reward, terminated, truncated, info = env.step(alternating_tripod_gait(obs))
            assert env.observation_space.contains(obs) and not terminated and not truncated
            forward += info["forward_mickeys"]
        assert forward > 500  # the gait walks ~150 mickeys a step on the physics robot
        assert emulator.body_mm[0] > 50.0
        # the joints are the board's read-back positions (the emulator's ramp moves on in real time
        # after the read, so its state now is not the answer the env got)
        np.testing.assert_array_equal(env.unwrapped.joints, env.unwrapped.calibration.joints(answers[-1]))
        assert len(answers) >= 15
    finally:
        env.close()
        unplug("physics0")


@pytest.mark.slow  # a separate process simulating physics in real time: slow on a loaded machine
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pseudo-terminals as used here are Linux's")
def test_the_emulator_command_serves_the_physics_robot_over_a_real_pty(tmp_path):
    server = _start_server(tmp_path, extra_arguments=("--physics", "--time-scale", "4"))
    try:
        (line,) = [line for line in server.printed if line.startswith("env_kwargs ")]
        env = gym.make("HexapodSerial-v0", **ast.literal_eval(line[len("env_kwargs "):]))
        try:
            obs, _ = env.reset(seed=0)
            forward = 0
            for _ in range(12):
                obs, _, _, truncated, info = env.step(alternating_tripod_gait(obs))
                assert not truncated
                forward += info["forward_mickeys"]
            assert forward > 300  # it walks: the PS/2 stream over the tty carries the physics robot's motion
        finally:
            env.close()
    finally:
        server.terminate()
        server.wait(10)
        server.stdout.close()

"""Settings shared by the env tests: a fast emulated robot, and a walk with the reference gait."""

from sb3_traces.envs import alternating_tripod_gait
from sb3_traces.hardware.calibration import Calibration

CAL = Calibration.default()
#: Short periods and timeouts; the emulators of these tests have no serial-timeout watchdog.
FAST = dict(control_period=0.005, reset_duration=0.0, reset_steps=2, reconnect_timeout=5.0,
            reconnect_interval=0.02, reply_timeout=0.05, read_timeout=0.01,
            board_serial_timeout=0.0, mouse="board")


def walk(env, steps):
    """Reset, then ``steps`` steps of the alternating-tripod gait; the rewards and the infos."""
    obs, _ = env.reset(seed=0)
    rewards, infos = [], []
    for _ in range(steps):
        obs, reward, _, _, info = env.step(alternating_tripod_gait(obs))
        rewards.append(reward)
        infos.append(info)
    return rewards, infos

"""HexapodSerial-v0 against the in-process emulator: spaces, faults, reconnect, e-stop, logging."""

import signal
import threading

import gymnasium as gym
import pytest

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces.envs.hexapod.env import HexapodEnv
from sb3_traces.hardware.errors import LinkLostError
from sb3_traces.hardware.maestro import MaestroError
from sb3_traces.hardware.urlhandler.protocol_hexapod import plug, unplug

from tests.hardware.emulated import CAL, FAST


def test_registered_nondeterministic_with_the_simulators_spaces():
    for env_id in ("HexapodSerial-v0", "sb3_traces/HexapodSerial-v0"):
        spec = gym.spec(env_id)
        assert spec.nondeterministic and spec.max_episode_steps == gym.spec("Hexapod-v0").max_episode_steps


@pytest.mark.parametrize("continuous", [False, True])
def test_spaces_equal_the_simulators(make_env, continuous):
    env, _, _ = make_env(continuous_observation=continuous)
    sim = HexapodEnv(continuous_observation=continuous)
    assert env.observation_space == sim.observation_space and env.action_space == sim.action_space
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(1)
    assert env.observation_space.contains(obs) and not terminated and not truncated
    assert {"forward_mickeys", "lateral_mickeys", "board_errors", "overrun", "link_lost"} <= set(info)


def test_reset_reaches_the_neutral_stance(make_env):
    env, emu, _ = make_env()
    env.reset(seed=0)
    for _ in range(4):
        env.step(0)
    env.reset()
    assert env.unwrapped.joints == pytest.approx([0.0, 0.0, 0.0, 0.0], abs=0.1)
    assert emu.targets[CAL.channels].tolist() == CAL.pulses([0.0, 0.0, 0.0, 0.0]).tolist()


def test_reward_counts_every_mouse_count_of_the_ps2_stream(make_env, bench):
    env, emu, name = make_env(mouse=None)
    env.close()
    env = gym.make("HexapodSerial-v0", port=f"hexapod://{name}", **{**FAST, "mouse": f"hexapod://{name}/mouse"})
    try:
        env.reset(seed=0)
        start = list(emu.counters)
        forward = lateral = 0
        for action in [1, 2] * 15:
            info = env.step(action)[-1]
            forward, lateral = forward + info["forward_mickeys"], lateral + info["lateral_mickeys"]
        rest = env.unwrapped.odometry.read()  # motion still in flight
        decoder = env.unwrapped.odometry.source.decoder
        assert (forward + rest[0], lateral + rest[1]) == (emu.counters[0] - start[0], emu.counters[1] - start[1]), (
            forward, lateral, rest, start, emu.counters, decoder.resyncs, decoder.overflows)
        assert emu.counters != start
    finally:
        env.close()


def test_unplug_mid_episode_truncates_and_reset_reconnects(make_env):
    env, emu, name = make_env()
    env.reset(seed=0)
    env.step(0)
    unplug(name)
    obs, reward, terminated, truncated, info = env.step(1)
    assert truncated and not terminated and info["link_lost"] and reward == 0.0
    assert env.observation_space.contains(obs)
    timer = threading.Timer(0.1, plug, (name, emu))
    timer.start()
    obs, info = env.reset()
    timer.join()
    assert info["reconnects"] == 2
    assert not env.step(2)[3]


def test_reset_gives_up_after_reconnect_timeout_naming_the_port(make_env):
    env, emu, name = make_env(reconnect_timeout=0.1)
    unplug(name)
    with pytest.raises(LinkLostError, match=f"no board on hexapod://{name} after 0.1 s"):
        env.reset(seed=0)


def test_command_lost_flag_makes_the_step_resend_its_targets(make_env):
    env, emu, _ = make_env()
    env.reset(seed=0)
    before = emu.commands_seen
    env.step(3)
    normal = emu.commands_seen - before
    emu.errors |= MaestroError.SERIAL_CRC
    before = emu.commands_seen
    obs, reward, terminated, truncated, info = env.step(3)
    assert info["board_errors"] == int(MaestroError.SERIAL_CRC) and not truncated
    assert emu.commands_seen - before == normal + 12
    assert env.unwrapped.board_faults == 1


def test_board_watchdog_timeout_truncates_the_episode(make_env):
    env, emu, _ = make_env()
    env.reset(seed=0)
    emu.errors |= MaestroError.SERIAL_TIMEOUT
    obs, reward, terminated, truncated, info = env.step(0)
    assert truncated and not info["link_lost"]


def test_garbage_reply_is_retried_without_losing_the_episode(make_env):
    env, emu, _ = make_env()
    env.reset(seed=0)
    emu.pending_output += b"\xff\xff\x7f"
    obs, reward, terminated, truncated, info = env.step(0)
    assert not truncated and not info["link_lost"]
    assert env.unwrapped.board.stale_bytes > 0


def test_a_silent_board_truncates_then_recovers(make_env):
    env, emu, _ = make_env()
    env.reset(seed=0)
    emu.silent = True
    assert env.step(0)[-1]["link_lost"]
    emu.silent = False
    env.reset()
    assert not env.step(0)[3]


@pytest.mark.parametrize("estop, home, expected", [("off", "neutral", "off"), ("home", "neutral", "neutral"),
                                                   ("home", "off", "off")])
def test_close_is_an_e_stop(make_env, estop, home, expected):
    env, emu, _ = make_env({"home": home}, estop=estop)
    env.reset(seed=0)
    env.step(1)
    env.close()
    servo_targets = emu.targets[CAL.channels]
    if expected == "off":
        assert not servo_targets.any()
    else:
        assert servo_targets.tolist() == CAL.neutral_q.tolist()


def test_exception_inside_step_sends_the_robot_home(make_env, monkeypatch):
    env, emu, _ = make_env()
    env.reset(seed=0)

    def broken():
        raise RuntimeError("odometry bug")

    monkeypatch.setattr(env.unwrapped.odometry, "read", broken)
    with pytest.raises(RuntimeError, match="odometry bug"):
        env.step(1)
    assert not emu.targets.any()


@pytest.mark.usefixtures("interactive_ctrl_c")
def test_ctrl_c_sends_the_robot_home_then_interrupts(make_env):
    env, emu, _ = make_env()
    env.reset(seed=0)
    env.step(1)
    assert emu.targets.any()
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)
    assert not emu.targets.any()


def test_exit_hook_stops_every_open_robot(make_env):
    from sb3_traces.hardware import estop

    first, emu_a, _ = make_env()
    second, emu_b, _ = make_env()
    first.reset(seed=0)
    second.reset(seed=0)
    assert emu_a.targets.any() and emu_b.targets.any()
    estop.stop_all()  # what atexit runs, e.g. after an unhandled exception in the learner
    assert not emu_a.targets.any() and not emu_b.targets.any()


def test_traffic_log_records_both_directions(make_env, tmp_path):
    log = tmp_path / "traffic.log"
    env, _, _ = make_env(traffic_log=str(log))
    env.reset(seed=0)
    env.step(0)
    env.close()
    lines = log.read_text().splitlines()
    assert any(" board TX 84 " in line for line in lines)  # Set Target
    assert any(line.endswith("board TX a1") for line in lines)  # Get Errors
    assert any(" board RX " in line for line in lines)
    assert lines[-1].endswith("board TX a2")  # Go Home on close


def test_observations_are_sampled_on_a_fixed_schedule(make_env):
    env, _, _ = make_env(control_period=0.01)
    env.reset(seed=0)
    for _ in range(3):
        info = env.step(0)[-1]
        if not info["overrun"]:  # on schedule, the tick advances by exactly one period
            assert info["step_interval"] == pytest.approx(0.01)


def test_overrun_is_counted(make_env):
    env, _, _ = make_env(control_period=1e-9)
    env.reset(seed=0)
    assert env.step(0)[-1]["overrun"]
    assert env.unwrapped.overruns == 1


def test_mini_ssc_board_runs_with_dead_reckoned_joints(make_env):
    env, emu, _ = make_env(protocol="mini_ssc", mouse=None)
    env.reset(seed=0)
    # the lift's size depends on the wall-clock time between steps: end on a lift, so any time lifts
    rewards = [env.step(a)[1] for a in (3, 1, 1)]
    assert rewards == [0.0, 0.0, 0.0]
    assert env.unwrapped.joints[1] > 0.0  # tripod A lifted by the model of the servos
    assert emu.targets[CAL.channels].all()


def test_bad_arguments_name_the_fix(bench):
    url, _ = bench()
    with pytest.raises(TypeError, match="port must be"):
        gym.make("HexapodSerial-v0", port=3)
    with pytest.raises(ValueError, match="protocol must be"):
        gym.make("HexapodSerial-v0", port=url, protocol="dynamixel")
    with pytest.raises(ValueError, match="needs protocol='maestro'"):
        gym.make("HexapodSerial-v0", port=url, protocol="mini_ssc", mouse="board")
    with pytest.raises(ValueError, match="every wait is bounded"):
        gym.make("HexapodSerial-v0", port=url, read_timeout=0, mouse=None)
    with pytest.raises(TypeError, match="mouse must be"):
        gym.make("HexapodSerial-v0", port=url, mouse=42)
    with pytest.raises(ValueError, match="forward must be"):
        gym.make("HexapodSerial-v0", port=url, mouse_forward="z", mouse=None)
    env = gym.make("HexapodSerial-v0", port=url, **FAST)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="0, 1, 2 or 3"):
        env.step(4)
    env.close()


@pytest.mark.parametrize("crc", [False, True])
def test_detect_baud_board_with_and_without_crc(make_env, crc):
    env, emu, _ = make_env({"detect_baud": True, "crc": crc}, detect_baud=True, crc=crc)
    env.reset(seed=0)
    assert not env.step(1)[3]
    assert emu.commands_seen > 12


def test_calibration_file_path_is_accepted(make_env, tmp_path):
    path = tmp_path / "cal.json"
    CAL.save(path)
    env, _, _ = make_env(calibration=str(path))
    assert env.unwrapped.calibration.to_dict() == CAL.to_dict()


def test_reference_gait_walks_over_the_wire_as_in_the_simulator(make_env):
    """Host reflexes -> calibration -> bytes -> emulator -> simulator mechanics -> mouse -> reward:
    the hand-crafted gait makes the same kind of progress as on ``Hexapod-v0``."""
    from sb3_traces.envs import alternating_tripod_gait

    def forward_mickeys(env):
        obs, _ = env.reset(seed=0)
        total = 0
        for _ in range(100):
            obs, _, _, _, info = env.step(alternating_tripod_gait(obs))
            total += info["forward_mickeys"]
        return total

    simulated = forward_mickeys(gym.make("Hexapod-v0"))
    serial_env, _, _ = make_env({"time_scale": 0.36 / 0.01}, control_period=0.01)
    over_the_wire = forward_mickeys(serial_env)
    assert simulated > 1000
    assert over_the_wire > 0.5 * simulated  # an emulated 0.36 s per step (more if a step overruns)


def test_an_evdev_mouse_feeds_the_reward(make_env):
    from types import SimpleNamespace

    from sb3_traces.hardware.odometry import EV_REL, REL_X, REL_Y, EvdevMouse

    class Device:  # python-evdev's InputDevice interface: read() raises BlockingIOError when idle
        closed = False
        pending = []

        def read(self):
            if not self.pending:
                raise BlockingIOError
            events, self.pending = self.pending, []
            return events

        def close(self):
            self.closed = True

    device = Device()
    env, _, _ = make_env(mouse=EvdevMouse(device), lateral_penalty=0.5)
    env.reset(seed=0)
    device.pending = [SimpleNamespace(type=EV_REL, code=REL_Y, value=-7), SimpleNamespace(type=EV_REL, code=REL_X, value=2)]
    obs, reward, *_, info = env.step(0)
    assert (info["forward_mickeys"], info["lateral_mickeys"], reward) == (7, 2, 6.0)
    env.close()
    assert device.closed


def test_a_control_period_of_zero_is_refused_naming_the_fix():
    """0 was accepted, and the simulator's parameters silently fell back to the 0.36 s period."""
    from sb3_traces.hardware.serial_env import HexapodSerialEnv

    with pytest.raises(ValueError, match=r"control_period must be > 0 seconds .* got 0"):
        HexapodSerialEnv("hexapod://nowhere", mouse=None, control_period=0.0)

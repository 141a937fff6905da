"""Fault injection: each test drives the emulator (in-process URL handler) into a fault a real
robot meets, and checks that the env ends in a known, safe state instead of learning from
silently wrong readings."""

import gc
import itertools
import time
import warnings
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest

from sb3_traces import CTrace
from sb3_traces.envs.hexapod.constants import hexapod_params
from sb3_traces.hardware import maestro, ps2
from sb3_traces.hardware.calibration import Calibration, ServoCalibration
from sb3_traces.hardware.errors import LinkLostError, PersistentBoardError, ResponseTimeoutError
from sb3_traces.hardware.health import ODOMETRY_MARGIN, max_step_counts
from sb3_traces.hardware.maestro import MaestroError
from sb3_traces.hardware.odometry import EV_REL, EV_SYN, REL_X, REL_Y, SYN_DROPPED, SYN_REPORT, EvdevMouse
from sb3_traces.hardware.servo_board import MaestroBoard
from tests.hardware.emulated import CAL, FAST, walk

UNUSED_CHANNELS = (14, 16)  # neither a servo of the default calibration nor a counter


# --- the odometry must be chosen, and a silent one is reported -----------------------------------
def test_a_mouse_must_be_chosen_and_the_error_lists_the_choices(bench):
    url, _ = bench(counter_channels=None)  # a stock board: no counters anywhere
    with pytest.raises(TypeError, match="needs mouse=") as caught:
        gym.make("HexapodSerial-v0", port=url)
    for choice in ("mouse='evdev:/dev/input/eventN'", "PS/2 mouse", "mouse='board'", "mouse=None"):
        assert choice in str(caught.value)


@pytest.mark.parametrize("source", ["stock board counters", "a PS/2 port with no mouse on it"])
def test_servos_moving_while_the_mouse_reads_zero_warn_once_naming_the_setting(make_env, bench, source):
    if source == "stock board counters":
        env, emu, _ = make_env({"counter_channels": None}, mouse="board")
        expected = r"mouse='board' reads counters on channels \(22, 23\)"
    else:
        idle_url, _ = bench(seed=1, noise_scale=0.0)  # an emulator nobody drives: its mouse never moves
        env, emu, _ = make_env(mouse=f"{idle_url}/mouse")
        expected = "carries no PS/2 packets"
    with pytest.warns(RuntimeWarning, match=expected) as record:
        rewards, _ = walk(env, 70)  # the default silent_mouse_steps is 50
    assert len([w for w in record if issubclass(w.category, RuntimeWarning)]) == 1
    assert rewards == [0.0] * 70
    assert emu.body_mm[0] > 20.0  # meanwhile the robot really walked


def test_a_working_mouse_gives_no_warning(make_env):
    env, _, _ = make_env()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        rewards, _ = walk(env, 70)
    assert sum(rewards) > 100


# --- board errors that never go away ---------------------------------------------------------------
def test_persistent_crc_mismatch_ends_the_episode_within_k_steps_then_stops_learning(make_env):
    """Host CRC on, board CRC off: every CRC byte reads as a stray data byte (a protocol error)."""
    env, emu, _ = make_env({"crc": False}, crc=True)
    env.reset(seed=0)
    for step in range(1, 6):  # the default board_error_steps is 5
        *_, truncated, info = env.step(1)
        assert info["board_errors"] & MaestroError.SERIAL_PROTOCOL
        if truncated:
            break
    assert truncated and info["board_errors_persist"] and not info["link_lost"]
    model = CTrace(env, seed=0, exploration="boltzmann", temperature=1.0)
    with pytest.raises(PersistentBoardError, match="SERIAL_PROTOCOL") as caught:
        model.learn(100)  # the reset at the start of learn() finds the errors still there
    assert "CRC" in str(caught.value) and "crc=True" in str(caught.value)
    assert model.num_timesteps == 0
    assert not emu.targets.any()  # and the servos are home (off)


def test_a_one_off_error_streak_that_clears_at_reset_lets_training_go_on(make_env):
    env, emu, _ = make_env(board_error_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        emu.errors |= MaestroError.SERIAL_OVERRUN
        *_, truncated, info = env.step(1)
    assert truncated and info["board_errors_persist"]
    env.reset()  # the line is clean again
    for _ in range(5):
        *_, truncated, info = env.step(1)
        assert not truncated and info["board_errors"] == 0


def test_host_without_crc_to_a_crc_board_gives_up_naming_crc_and_device_number(make_env):
    """The other mismatch: the board waits for CRC bytes that never come, so it answers nothing."""
    env, _, _ = make_env({"crc": True}, crc=False, reconnect_timeout=0.2)
    with pytest.raises(LinkLostError, match="'Enable CRC'") as caught:
        env.reset(seed=0)
    assert "device_number" in str(caught.value)


# --- a one-way fault: the board hears, its replies are lost -----------------------------------------
def test_one_way_fault_go_home_reaches_the_board(make_env):
    env, emu, _ = make_env({"home": "neutral"})
    walk(env, 4)
    assert emu.targets[CAL.channels].tolist() != CAL.neutral_q.tolist()
    emu.silent = True
    *_, truncated, info = env.step(1)
    assert truncated and info["link_lost"]
    assert emu.targets[CAL.channels].tolist() == CAL.neutral_q.tolist()  # sent home
    assert emu.command_counts[maestro.GO_HOME] == 1


def test_reconnect_probes_leave_the_board_watchdog_room_to_fire(bench):
    url, emu = bench(seed=0, serial_timeout=0.15, home="off")  # time_scale 1: emulated s = real s
    arrivals = []
    receive = emu.receive

    def logged(data):
        arrivals.append(time.monotonic())
        return receive(data)

    emu.receive = logged
    env = gym.make("HexapodSerial-v0", port=url, **{**FAST, "board_serial_timeout": 0.15, "reply_timeout": 0.03,
                                                    "reconnect_timeout": 0.8})
    try:
        env.reset(seed=0)
        env.step(1)
        emu.silent = True
        assert env.step(1)[-1]["link_lost"]
        lost_at = time.monotonic()
        with pytest.raises(LinkLostError):
            env.reset()
        gaps = np.diff([t for t in arrivals if t >= lost_at])
        assert gaps.size and gaps.max() > 0.15  # the host fell silent for longer than the watchdog
        emu.advance()
        assert emu.watchdog_trips >= 1
    finally:
        env.close()


# --- odometry that cannot be what the robot did ------------------------------------------------------
def test_the_odometry_bound_is_the_robots_geometry_and_the_simulator_stays_inside_it():
    params = hexapod_params()
    assert max_step_counts(params) == pytest.approx(ODOMETRY_MARGIN * 25.0 * 2.0 * 200.0 / 25.4)
    env = gym.make("Hexapod-v0")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    largest = max(max(abs(info["forward_mickeys"]), abs(info["lateral_mickeys"]))
                  for info in (env.step(int(rng.integers(4)))[-1] for _ in range(3000)))
    assert 50 < largest <= max_step_counts(params) / ODOMETRY_MARGIN  # real motion never nears the bound


def test_corrupted_counter_replies_never_become_rewards(make_env):
    env, emu, _ = make_env()
    rng = np.random.default_rng(0)

    def corrupt(command, reply):  # 5 % of counter replies get bit 12 flipped: 4096 counts off
        if command[0] == maestro.GET_POSITION and command[1] in (22, 23) and rng.random() < 0.05:
            return bytes([reply[0], reply[1] ^ 0x10])
        return reply

    env.reset(seed=0)
    start = emu.counters[0]
    emu.reply_filter = corrupt
    _, infos = walk(env, 150)
    truth = emu.counters[0] - start
    bound = max_step_counts(env.unwrapped.params)
    assert max(max(abs(i["forward_mickeys"]), abs(i["lateral_mickeys"])) for i in infos) <= bound
    faults = sum(i["odometry_fault"] for i in infos)
    counted = sum(i["forward_mickeys"] for i in infos)
    assert faults >= 5 and env.unwrapped.odometry_faults == faults
    assert 0.6 * truth < counted <= truth + 50  # only the faulty steps' motion is lost


# --- late and garbled replies ------------------------------------------------------------------------
def test_a_reply_just_after_the_timeout_is_not_taken_by_the_next_query(bench, open_port):
    """A slow line: every reply comes 30 ms after reply_timeout, so each query's reply would
    land inside the next query's wait."""
    url, emu = bench()
    port = open_port(url, timeout=0.01)
    board = MaestroBoard(port, CAL.channels, reply_timeout=0.05)
    truth = dict(zip(UNUSED_CHANNELS, (5000, 7000)))
    port.write(b"".join(maestro.set_target(channel, target) for channel, target in truth.items()))
    emu.reply_delay = 0.08
    timeouts = 0
    for channel in UNUSED_CHANNELS * 2:
        try:
            assert board.get_position(channel) == truth[channel]  # its own reply, or none at all
        except ResponseTimeoutError:
            timeouts += 1
    emu.reply_delay = 0.0
    assert [board.get_position(channel) for channel in UNUSED_CHANNELS] == [5000, 7000]
    assert timeouts >= 1
    # the late replies were discarded while the link was distrusted (late_bytes) or before a query (stale_bytes)
    assert board.late_bytes + board.stale_bytes >= 2


def test_garbage_in_front_of_a_position_reply_never_becomes_a_joint(make_env, clock):
    env, emu, _ = make_env({"clock": clock})  # a frozen robot: the truth stays put
    replies = itertools.count()

    def garbage(command, reply):  # two noise bytes in front of every 29th servo position reply
        if command[0] == maestro.GET_POSITION and command[1] < 12 and next(replies) % 29 == 5:
            return b"\x13\x37" + reply
        return reply

    emu.reply_filter = garbage
    env.reset(seed=0)
    for action in [1, 2, 0, 3] * 6:
        *_, truncated, info = env.step(action)
        assert not truncated
        assert env.unwrapped.joints == pytest.approx(CAL.joints(CAL.pulses(emu.joints)), abs=1e-12)
    assert next(replies) > 100  # the garbage was sent several times


# --- an exception outside the env ------------------------------------------------------------------
def test_an_env_dropped_without_close_sends_the_servos_home(bench):
    url, emu = bench(seed=0, time_scale=36.0)
    env = gym.make("HexapodSerial-v0", port=url, **FAST)
    env.reset(seed=0)
    env.step(1)
    assert emu.targets.any()
    del env
    gc.collect()
    assert not emu.targets.any()


def test_as_a_context_manager_an_exception_in_user_code_sends_the_servos_home(bench):
    url, emu = bench(seed=0, time_scale=36.0)
    with pytest.raises(ZeroDivisionError):
        with gym.make("HexapodSerial-v0", port=url, **FAST) as env:
            env.reset(seed=0)
            env.step(1)
            assert emu.targets.any()
            1 / 0  # a bug in the notebook cell, outside the env
    assert not emu.targets.any()


# --- low-severity gaps -------------------------------------------------------------------------------
def test_estop_off_on_a_mini_ssc_is_refused(bench):
    url, _ = bench()
    with pytest.raises(ValueError, match="estop='off' needs protocol='maestro'"):
        gym.make("HexapodSerial-v0", port=url, protocol="mini_ssc", estop="off", mouse=None)


def test_calibration_rejects_a_bool_channel_infinite_ranges_and_short_ranges():
    with pytest.raises(ValueError, match="channel must be an int"):
        ServoCalibration("L1.alpha", True, 1000.0, 1500.0, 2000.0)
    good = Calibration.default().to_dict()
    with pytest.raises(ValueError, match="must be finite"):
        Calibration.from_dict({**good, "joint_range": {"alpha": [-np.inf, 0.0, np.inf], "beta": [0, 0.5, 1]}})
    with pytest.raises(ValueError, match=r"needs three values \(low, mid, high\)"):
        Calibration.from_dict({**good, "joint_range": {"alpha": [-1.0, 1.0], "beta": [0, 0.5, 1]}})


def test_a_servo_on_a_counter_channel_is_refused(bench):
    url, _ = bench()
    servos = [ServoCalibration(s.name, 22 if s.name == "R3.beta" else s.channel, s.min_us, s.neutral_us,
                               s.max_us, s.direction) for s in CAL.servos]
    calibration = Calibration(servos, CAL.joint_range)
    with pytest.raises(ValueError, match=r"include servo channels \{22: 'R3.beta'\}"):
        gym.make("HexapodSerial-v0", port=url, calibration=calibration, mouse="board")


def test_a_lost_ps2_byte_does_not_decode_as_bogus_motion():
    """A periodic stream stays misaligned for good when bit 3 alone marks packet starts."""
    packets = ps2.encode_packet(9, 10) * 20
    stream = packets[:30] + packets[31:]  # the head byte of packet 11 is lost
    decoder = ps2.PacketDecoder()
    assert decoder.feed(stream) == (9 * 19, 10 * 19)  # only the broken packet is missing
    assert decoder.resyncs == 2


def test_evdev_events_after_syn_dropped_are_ignored_up_to_the_next_report():
    event = lambda t, c, v: SimpleNamespace(type=t, code=c, value=v)  # noqa: E731
    device = SimpleNamespace(events=[], read=None)

    def read():
        if not device.events:
            raise BlockingIOError
        out, device.events = device.events, []
        return out

    device.read = read
    mouse = EvdevMouse(device)
    device.events = [event(EV_REL, REL_X, 3), event(EV_SYN, SYN_REPORT, 0),
                     event(EV_SYN, SYN_DROPPED, 0), event(EV_REL, REL_X, 50), event(EV_REL, REL_Y, -50),
                     event(EV_SYN, SYN_REPORT, 0), event(EV_REL, REL_Y, -2), event(EV_SYN, SYN_REPORT, 0)]
    assert mouse.read() == (2, 3)  # (forward = -REL_Y, lateral = REL_X); the partial frame dropped
    assert mouse.dropped == 1


def test_a_silent_maestro_timeout_names_crc_and_device_number(bench, open_port):
    url, _ = bench(device_number=12)
    board = MaestroBoard(open_port(url), CAL.channels, device_number=13, reply_timeout=0.03)
    with pytest.raises(ResponseTimeoutError, match="'Enable CRC'.*device_number"):
        board.errors()


# --- emulator fidelity -------------------------------------------------------------------------------
def test_emulator_obeys_speed_acceleration_multiple_targets_and_moving_state(bench, open_port, clock):
    url, emu = bench(clock=clock, noise_scale=0.0)
    port = open_port(url)
    port.write(maestro.set_speed(3, 140) + maestro.set_acceleration(3, 20)
               + maestro.set_multiple_targets(0, [7000] * 12) + maestro.get_errors())
    assert port.read(2) == b"\x00\x00"  # all of them understood
    assert (emu.speeds[3], emu.accelerations[3]) == (140, 20)
    assert emu.targets[:12].tolist() == [7000] * 12
    port.write(maestro.get_moving_state())
    assert port.read(1) == b"\x01"  # the servos are on their way
    clock.now += 5.0
    port.write(maestro.get_moving_state())
    assert port.read(1) == b"\x00"  # and have arrived
    port.write(maestro.get_errors())
    assert port.read(2) == b"\x00\x00"


def test_emulator_ignores_pololu_packets_for_another_device(bench, open_port):
    url, emu = bench(device_number=12)
    port = open_port(url)
    port.write(bytes([0xAA, 13, 0x05, 0x01, 0x7F]))  # a command only device 13 knows
    port.write(maestro.frame(maestro.set_target(0, 6000), device_number=13))
    port.write(maestro.frame(maestro.get_errors(), device_number=12))
    assert port.read(2) == b"\x00\x00"  # no protocol error
    assert emu.targets[0] == 0  # nor did it obey another device's Set Target


def test_the_emulator_help_explains_every_option(capsys):
    from sb3_traces.hardware.serve_pty import main

    with pytest.raises(SystemExit):
        main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--seed SEED seed of the emulated robot's noise" in text
    assert "--noise-scale NOISE_SCALE multiplies the simulator's servo, slip and mouse noise" in text
    assert "arguments to use" in text


def test_an_unplugged_hexapod_url_says_how_to_plug_one_in():
    import serial

    with pytest.raises(serial.SerialException, match=r"plug\('nobody', HexapodEmulator\(\)\)"):
        serial.serial_for_url("hexapod://nobody", timeout=0.01)


def test_the_packages_in_process_example_runs():
    import sb3_traces.hardware
    from sb3_traces.hardware import unplug

    docstring = sb3_traces.hardware.__doc__
    block = docstring[docstring.index("open it as ``hexapod://NAME``::"):].split("::", 1)[1]
    code = "\n".join(line[4:] for line in block.split("\n\n")[1].splitlines())
    namespace = {"gymnasium": gym}
    exec(code, namespace)  # noqa: S102 (the documented example, verbatim)
    env = namespace["env"]
    try:
        env.reset(seed=0)
        rewards = [env.step(action)[1] for action in (1, 2) * 5]
        assert any(rewards)
    finally:
        env.close()
        unplug("bench")


@pytest.mark.parametrize("board", [{}, {"crc": True}, {"detect_baud": True, "device_number": 5},
                                   {"serial_timeout": 1.0, "home": "neutral"}])
def test_the_printed_arguments_drive_each_kind_of_emulated_board_cleanly(bench, board):
    from sb3_traces.hardware.serve_pty import env_kwargs

    url, emu = bench(seed=0, time_scale=10.0, **board)
    kwargs = env_kwargs(emu, url, f"{url}/mouse")
    assert kwargs["control_period"] == pytest.approx(0.036) and ("crc" in kwargs) == board.get("crc", False)
    with gym.make("HexapodSerial-v0", **kwargs) as env:
        rewards, infos = walk(env, 12)
    assert [info["board_errors"] for info in infos] == [0] * 12
    assert not any(info["link_lost"] for info in infos)
    assert sum(rewards) > 0


# --- the lower faults: bad paths, bursts, NaN odometry, a high error rate ---------------------------
def test_a_missing_port_path_fails_at_once_naming_it(bench, tmp_path):
    missing = str(tmp_path / "ttyACM9")
    env = gym.make("HexapodSerial-v0", port=missing, **{**FAST, "reconnect_timeout": 30.0})
    try:
        with pytest.raises(FileNotFoundError, match="ttyACM9 does not exist"):
            env.reset(seed=0)  # at once: no 30 s of reconnecting
    finally:
        env.close()
    url, _ = bench(seed=0)
    env = gym.make("HexapodSerial-v0", port=url, **{**FAST, "mouse": str(tmp_path / "mouse-tty")})
    try:
        with pytest.raises(FileNotFoundError, match="the mouse .*mouse-tty does not exist"):
            env.reset(seed=0)
    finally:
        env.close()


def test_a_port_without_permission_names_the_group_to_join(tmp_path, monkeypatch):
    device = tmp_path / "ttyUSB0"
    device.write_bytes(b"")
    import os

    real_access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode: False if str(path) == str(device) else real_access(path, mode))
    env = gym.make("HexapodSerial-v0", port=str(device), **FAST)
    try:
        with pytest.raises(PermissionError, match=r"sudo usermod -aG \w+ \$USER"):
            env.reset(seed=0)
    finally:
        env.close()


def test_a_megabyte_burst_on_the_mouse_stream_is_dropped_unread_as_one_fault(make_env, bench):
    url, emu = bench(seed=0, time_scale=36.0)
    env = gym.make("HexapodSerial-v0", port=url, **{**FAST, "mouse": f"{url}/mouse"})
    try:
        walk(env, 3)
        with emu._lock:
            emu._mouse += bytes(2_000_000)  # noise: no byte of it can start a packet
        _, _, _, _, info = env.step(1)
        mouse = env.unwrapped.odometry.source
        assert info["odometry_fault"] and mouse.bursts == 1
        assert mouse.decoder.resyncs == 0  # not one byte of the burst was decoded
        rewards, infos = walk(env, 20)
        assert not any(i["odometry_fault"] for i in infos) and sum(rewards) > 0  # the stream goes on
    finally:
        env.close()


@pytest.mark.parametrize("reading", [(0, float("nan")), (float("nan"), 0), (float("inf"), 0)])
def test_custom_odometry_that_cannot_tell_is_a_fault_on_either_axis(make_env, reading):
    class Broken:
        def read(self):
            return reading

        def discard(self):
            pass

    env, _, _ = make_env(mouse=Broken())
    env.reset(seed=0)
    _, reward, _, truncated, info = env.step(1)
    assert info["odometry_fault"] and reward == 0.0 and not truncated


def test_board_errors_on_four_checks_of_five_end_the_episode_then_stop_learning(make_env):
    env, emu, _ = make_env()
    checks = itertools.count()
    receive = emu.receive

    def flaky(data):  # an overrun flag before 4 of every 5 Get Errors: never 5 in a row
        if maestro.GET_ERRORS in data and next(checks) % 5 != 4:
            emu.errors |= MaestroError.SERIAL_OVERRUN
        return receive(data)

    emu.receive = flaky
    model = CTrace(env, seed=0, exploration="boltzmann", temperature=1.0)
    with pytest.raises(PersistentBoardError, match=r"on \d+ of the last \d+ checks"):
        model.learn(1500)
    assert model.num_timesteps < 100
    assert not emu.targets.any()


def test_a_clean_reset_clears_a_streak_short_of_the_limit(make_env):
    env, emu, _ = make_env(board_error_steps=3)
    env.reset(seed=0)
    for _ in range(2):
        emu.errors |= MaestroError.SERIAL_OVERRUN
        assert not env.step(1)[3]
    env.reset()  # its error check is clean: the streak starts again
    emu.errors |= MaestroError.SERIAL_OVERRUN
    *_, truncated, info = env.step(1)
    assert info["board_errors"] and not truncated and not info["board_errors_persist"]


def test_a_board_power_cycled_behind_the_same_port_is_noticed_without_a_reward_spike(make_env):
    env, emu, _ = make_env()
    rewards, infos = walk(env, 30)
    assert emu.counters[0] > 300  # the counters are well away from 0 when the power goes
    board = env.unwrapped.board
    send = board.set_pulses
    cycled = []

    def send_then_power_cycle(pulses):  # the power goes during the step, after its targets
        send(pulses)
        if not cycled:
            cycled.append(True)
            emu.power_cycle()

    board.set_pulses = send_then_power_cycle
    _, reward, _, truncated, info = env.step(1)
    assert info["board_restarted"] and truncated and reward == 0.0
    assert env.unwrapped.board_restarts == 1
    rewards, infos = walk(env, 30)  # after the reset: walking, with rewards inside one step's motion
    bound = max_step_counts(env.unwrapped.params)
    assert not any(i["board_restarted"] or i["odometry_fault"] for i in infos)
    assert max(abs(r) for r in rewards) <= bound and sum(rewards) > 0

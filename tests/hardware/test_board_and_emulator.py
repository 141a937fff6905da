"""Drivers against the emulator: replies, CRC, errors, Pololu addressing, watchdog, faults."""

import numpy as np
import pytest
import serial

from sb3_traces.envs.hexapod.constants import (
    BODY_NOISE_SIZE, P_CONTROL_PERIOD, SERVO_NOISE_SIZE, hexapod_params)
from sb3_traces.envs.hexapod.reflexes import reflex_targets
from sb3_traces.envs.hexapod.simulator import hexapod_step
from sb3_traces.hardware import maestro
from sb3_traces.hardware.calibration import Calibration
from sb3_traces.hardware.errors import GarbageReplyError, LinkLostError, ResponseTimeoutError
from sb3_traces.hardware.maestro import MaestroError
from sb3_traces.hardware.servo_board import MaestroBoard, MiniSSCBoard, read_exact
from sb3_traces.hardware.urlhandler.protocol_hexapod import plug, unplug

CAL = Calibration.default()


def test_get_position_answers_the_commanded_pulse(bench, open_port, clock):
    url, emu = bench(clock=clock, noise_scale=0.0)
    board = MaestroBoard(open_port(url), CAL.channels)
    board.set_pulses(CAL.pulses([0.0, 0.0, 0.0, 0.0]))
    assert board.get_position(0) == 6000
    assert board.errors() == MaestroError(0)
    assert emu.commands_seen == 14


def test_emulator_walks_exactly_like_the_simulator(bench, open_port, clock):
    """One control period per step, no noise: joints and body motion match ``hexapod_step``."""
    url, emu = bench(clock=clock, noise_scale=0.0)
    board = MaestroBoard(open_port(url), CAL.channels)
    params = hexapod_params()
    joints, residual = np.zeros(4), np.zeros(2)
    servo_noise, body_noise = np.zeros(SERVO_NOISE_SIZE), np.zeros(BODY_NOISE_SIZE)
    body_noise[-1] = 1.0  # no mouse dropout
    travelled = np.zeros(2)
    for action in [1, 1, 3, 2, 2, 3, 0, 3, 1, 2, 1, 2, 3, 3]:
        board.set_pulses(CAL.pulses(reflex_targets(CAL.joints(board.read_pulses()), action, params)))
        clock.now += params[P_CONTROL_PERIOD]
        board.errors()  # any command brings the emulator up to time
        joints, forward, lateral, _, _, residual = hexapod_step(
            joints, action, residual, servo_noise, body_noise, params)
        travelled += (forward, lateral)
        assert emu.joints == pytest.approx(joints, abs=2e-3)
        assert CAL.joints(board.read_pulses()) == pytest.approx(joints, abs=2e-3)
    assert emu.body_mm == pytest.approx(travelled, abs=0.05)
    assert abs(travelled[0]) > 1.0  # the sequence actually moved the body


def test_crc_commands_accepted_and_a_bad_crc_is_flagged_and_ignored(bench, open_port, clock):
    # the emulator's own clock: on real time a loaded machine lets the robot move between the
    # commands, and the counter on channel 22 reads a count or two (16383 = -1) instead of 0
    url, emu = bench(crc=True, clock=clock, noise_scale=0.0)
    port = open_port(url)
    board = MaestroBoard(port, CAL.channels, crc=True)
    board.set_pulses([6000] * 12)
    assert board.get_position(22) == 0 and board.errors() == MaestroError(0)
    command = maestro.set_target(0, 7000)
    port.write(command + bytes([maestro.crc7(command) ^ 0x01]))
    assert emu.targets[0] == 0  # the command is ignored, and the error sends the servos home (off)
    assert board.errors() == MaestroError.SERIAL_CRC
    assert board.errors() == MaestroError(0)  # Get Errors clears the register


def test_every_error_sends_the_servos_home(bench, open_port):
    url, emu = bench(home="neutral")
    port = open_port(url)
    board = MaestroBoard(port, CAL.channels)
    board.set_pulses([7000] * 12)
    port.write(bytes([0x05]))  # protocol error
    assert emu.targets[CAL.channels].tolist() == CAL.neutral_q.tolist()
    assert board.errors() == MaestroError.SERIAL_PROTOCOL


def test_baud_detection_byte_comes_first(bench, open_port):
    url, emu = bench(detect_baud=True)
    with pytest.raises(ResponseTimeoutError):  # without 0xAA the board cannot read the line
        MaestroBoard(open_port(url), CAL.channels, reply_timeout=0.03).errors()
    board = MaestroBoard(open_port(url), CAL.channels, detect_baud=True)
    assert board.errors() == MaestroError(0)
    # and on a board that already knows its baud rate (or any other mode) it is a valid command:
    again = MaestroBoard(open_port(url), CAL.channels, detect_baud=True)
    assert again.errors() == MaestroError(0)


def test_host_without_crc_to_a_crc_board_times_out_instead_of_hanging(bench, open_port):
    url, emu = bench(crc=True)
    board = MaestroBoard(open_port(url), CAL.channels, reply_timeout=0.05)
    with pytest.raises(ResponseTimeoutError, match="expected 2 reply bytes"):
        board.errors()  # the board waits for a CRC byte that never comes


def test_pololu_protocol_addresses_one_board(bench, open_port):
    url, emu = bench(device_number=12)
    port = open_port(url)
    MaestroBoard(port, CAL.channels, device_number=12).set_pulses([5000] * 12)
    assert emu.targets[0] == 5000
    with pytest.raises(ResponseTimeoutError):
        MaestroBoard(port, CAL.channels, device_number=13, reply_timeout=0.05).errors()


def test_protocol_errors_stray_data_and_interrupted_command(bench, open_port):
    url, emu = bench()
    port = open_port(url)
    board = MaestroBoard(port, CAL.channels)
    port.write(bytes([0x05]))  # a data byte with no command
    assert board.errors() == MaestroError.SERIAL_PROTOCOL
    port.write(bytes([0x84, 0x00]) + maestro.set_target(1, 5000))  # cut short by a new command
    assert emu.targets[1] == 5000 and emu.targets[0] == 0
    assert board.errors() == MaestroError.SERIAL_PROTOCOL


def test_unknown_channel_and_command_are_protocol_errors(bench, open_port):
    url, emu = bench()
    port = open_port(url)
    board = MaestroBoard(port, CAL.channels)
    port.write(bytes([0x84, 30, 0x70, 0x2E]))  # channel 30 does not exist
    port.write(bytes([0xB5]))  # not a Maestro command this emulator knows
    assert board.errors() == MaestroError.SERIAL_PROTOCOL
    port.write(bytes([0xAA, 0x8C]))  # a command byte in the device-number slot
    assert board.errors() == MaestroError.SERIAL_PROTOCOL


def test_serial_timeout_watchdog_sends_servos_home(bench, open_port, clock):
    url, emu = bench(clock=clock, serial_timeout=1.0, home="off")
    board = MaestroBoard(open_port(url), CAL.channels)
    board.set_pulses([6000] * 12)
    clock.now = 0.5
    assert board.errors() == MaestroError(0)  # a valid command resets the watchdog
    clock.now = 1.4
    assert emu.targets[0] == 6000
    clock.now = 2.6
    assert board.errors() == MaestroError.SERIAL_TIMEOUT
    assert not emu.targets.any()  # home = off: no pulses


def test_go_home_and_servos_off(bench, open_port):
    url, emu = bench(home="neutral")
    board = MaestroBoard(open_port(url), CAL.channels)
    board.set_pulses([7000] * 12)
    board.go_home()
    assert emu.targets[CAL.channels].tolist() == CAL.neutral_q.tolist()
    board.servos_off()
    assert not emu.targets.any()


def test_stale_bytes_are_drained_before_a_query(bench, open_port):
    url, emu = bench()
    board = MaestroBoard(open_port(url), CAL.channels)
    emu.pending_output += b"\x13\x37\x00"  # a late reply to an earlier query
    board.set_pulses([6000] * 12)  # ... arrives now
    assert board.errors() == MaestroError(0)
    assert board.stale_bytes == 3


def test_garbage_in_front_of_a_reply_is_reported(bench, open_port):
    url, emu = bench()
    board = MaestroBoard(open_port(url), CAL.channels)
    emu.pending_output += b"\xff\xff"
    with pytest.raises(GarbageReplyError, match="garbage"):
        board.errors()


def test_silent_board_times_out(bench, open_port):
    url, emu = bench()
    board = MaestroBoard(open_port(url), CAL.channels, reply_timeout=0.03)
    emu.silent = True
    with pytest.raises(ResponseTimeoutError):
        board.get_position(0)


class Trickle:
    """A port that returns one byte per read, as a slow line does at its timeout."""

    timeout = 0.01

    def __init__(self, data):
        self.data = bytearray(data)
        self.reads = 0

    def read(self, n):
        self.reads += 1
        out, self.data = bytes(self.data[:1]), self.data[1:]
        return out


def test_read_exact_assembles_partial_reads_and_gives_up_bounded():
    port = Trickle(b"\x70\x17")
    assert read_exact(port, 2, timeout=1.0) == b"\x70\x17" and port.reads == 2
    with pytest.raises(ResponseTimeoutError, match="got 1: 99"):
        read_exact(Trickle(b"\x99"), 2, timeout=0.01)


def test_unplug_raises_link_lost_and_opening_an_absent_board_fails(bench, open_port):
    url, emu = bench()
    board = MaestroBoard(open_port(url), CAL.channels)
    name = url.split("//")[1]
    unplug(name)
    with pytest.raises(LinkLostError):
        board.set_pulses([6000] * 12)
    with pytest.raises(LinkLostError):
        board.errors()
    with pytest.raises(serial.SerialException, match="no emulator plugged in"):
        serial.serial_for_url(url, timeout=0.01)
    plug(name, emu)
    assert MaestroBoard(open_port(url), CAL.channels).errors() == MaestroError(0)


def test_port_without_timeout_is_refused(bench):
    url, _ = bench()
    port = serial.serial_for_url(url, timeout=None)
    with pytest.raises(ValueError, match="timeout"):
        MaestroBoard(port, CAL.channels)
    port.close()


def test_mini_ssc_board_bytes_reach_the_emulator_inside_the_limits(bench, open_port):
    url, emu = bench()
    port = open_port(url)
    servos = CAL.servos
    board = MiniSSCBoard(port, CAL.channels, [(s.min_us, s.max_us) for s in servos])
    board.set_pulses(CAL.pulses([1.0, 0.0, 0.0, 0.5]))
    pulses = emu.targets[CAL.channels] / 4.0
    top, bottom = 1500.0 + 476.25, 1500.0 - 476.25  # the board's 8-bit range is narrower than the limits
    assert pulses[0] == pytest.approx(top) and pulses[1] == pytest.approx(bottom)
    assert pulses[4] == pytest.approx(1500.0, abs=2.0)  # L2.alpha: tripod B, alpha 0
    assert pulses[6] == pytest.approx(bottom)  # R2.alpha: tripod A, right side reversed
    assert board.read_pulses() is None and board.errors() == MaestroError(0)

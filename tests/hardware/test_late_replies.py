"""Late replies over a real pseudo-terminal: whatever the delay, a query takes its own reply or
none at all, never the late reply to an earlier query."""

import sys

import pytest
import serial

from sb3_traces.hardware import maestro
from sb3_traces.hardware.emulator import HexapodEmulator
from sb3_traces.hardware.errors import GarbageReplyError, ResponseTimeoutError
from sb3_traces.hardware.servo_board import MaestroBoard
from tests.hardware.emulated import CAL
from tests.hardware.pty_thread import served

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pseudo-terminals as used here are Linux's")
TRUTH = {14: 5000, 16: 7000}  # neither a servo of the default calibration nor a counter
#: Seconds each query's reply is held back, across the whole window around the 0.2 s reply
#: timeout: in time, just late, late past the timeout plus a quiet time, and later still.
DELAYS = (0.1, 0.45, 0.1, 0.42, 0.15, 0.6, 0.1, 0.5, 0.3, 0.12, 0.44, 0.25, 0.1, 0.55, 0.1)


def test_no_late_reply_is_ever_taken_for_another_querys_answer(tmp_path):
    emulator = HexapodEmulator(seed=0, serial_timeout=1e6)
    with served(emulator, tmp_path) as (board_link, _):
        port = serial.serial_for_url(board_link, baudrate=115200, timeout=0.02)
        try:
            board = MaestroBoard(port, CAL.channels, reply_timeout=0.2)
            port.write(b"".join(maestro.set_target(channel, target) for channel, target in TRUTH.items()))
            answered, failed = [], 0
            for k, delay in enumerate(DELAYS):
                channel = (14, 16)[k % 2]
                emulator.reply_delay = delay
                try:
                    answered.append((channel, board.get_position(channel)))
                except (ResponseTimeoutError, GarbageReplyError):
                    failed += 1
            emulator.reply_delay = 0.0
            assert [(channel, TRUTH[channel]) for channel, _ in answered] == answered  # its own reply, or none
            assert failed >= sum(delay > 0.2 for delay in DELAYS)  # every late reply missed its query
            assert len(answered) >= 3 and board.link_proofs >= 1 and board.late_bytes > 0
            assert [board.get_position(channel) for channel in TRUTH] == list(TRUTH.values())  # and it recovers
        finally:
            port.close()

"""Pololu Maestro serial command set: byte encoders, reply decoders, CRC-7, error flags.

Reference: Pololu Maestro Servo Controller User's Guide (pololu.com/docs/0J40), sections 5.c
"Command Protocols", 5.d "Cyclic Redundancy Check (CRC) Error Detection", 5.e "Serial Servo
Commands" and 4.e "Errors". The drivers use Set Target, Get Position, Get Errors and Go Home; the
other servo commands are encoded too, so scripts of one's own can talk to the emulator:

=======================  =========================================  ===============================
command                  compact protocol bytes                     reply
=======================  =========================================  ===============================
Set Target               0x84, channel, low 7 bits, high 7          none
Set Multiple Targets     0x9F, count, first channel, (low, high)*   none (Mini Maestro 12, 18, 24)
Set Speed                0x87, channel, low 7 bits, high 7          none
Set Acceleration         0x89, channel, low 7 bits, high 7          none
Get Position             0x90, channel                              2 bytes, little-endian
Get Moving State         0x93                                       1 byte: 1 while any servo moves
Get Errors               0xA1                                       2 bytes, little-endian; clears
Go Home                  0xA2                                       none
=======================  =========================================  ===============================

Targets are in quarter-microseconds (the guide's example ``84 00 70 2E`` sets channel 0 to
6000 = 1500 us); target 0 stops the pulses on that channel ("servo off"). The Pololu protocol
form is ``0xAA, device number, command & 0x7F, data...``. In the serial mode "UART, detect baud
rate" the board needs a 0xAA byte before the first command; it may be the start of a Pololu
protocol command, so a Pololu-protocol Get Errors serves in every mode. Whenever
an error bit gets set, the board sends every servo to its home position (guide 4.e). With CRC enabled, the board expects a
CRC-7 byte after every command (polynomial x^7 + x^3 + 1, processed least significant bit first,
i.e. 0x91; the guide's example: ``83 01`` -> CRC ``17``) and ignores a command whose CRC is wrong,
setting the Serial CRC Error bit. Replies carry no CRC.
"""

from __future__ import annotations

import enum
from typing import Sequence

SET_TARGET = 0x84
SET_SPEED = 0x87
SET_ACCELERATION = 0x89
GET_POSITION = 0x90
GET_MOVING_STATE = 0x93
SET_MULTIPLE_TARGETS = 0x9F
GET_ERRORS = 0xA1
GO_HOME = 0xA2
POLOLU_START = 0xAA
DEFAULT_DEVICE_NUMBER = 12  # the Maestro's factory setting
CRC7_POLYNOMIAL = 0x91
MAX_CHANNEL = 23  # the Mini Maestro 24 has the most channels (0-23)
MAX_TARGET = 0x3FFF  # 14 bits of quarter-microseconds
MAX_SPEED = 0x3FFF  # Set Speed: units of 0.25 us / 10 ms, 0 = unlimited
MAX_ACCELERATION = 255  # Set Acceleration: units of 0.25 us / 10 ms / 80 ms, 0 = unlimited
REPLY_LENGTH = 2  # Get Position and Get Errors both answer 2 bytes


class MaestroError(enum.IntFlag):
    """The Maestro's error register (User's Guide, section 4.e)."""

    SERIAL_SIGNAL = 1 << 0
    SERIAL_OVERRUN = 1 << 1
    SERIAL_BUFFER_FULL = 1 << 2
    SERIAL_CRC = 1 << 3
    SERIAL_PROTOCOL = 1 << 4
    SERIAL_TIMEOUT = 1 << 5
    SCRIPT_STACK = 1 << 6
    SCRIPT_CALL_STACK = 1 << 7
    SCRIPT_PROGRAM_COUNTER = 1 << 8


ALL_ERRORS = MaestroError(0x1FF)
#: Errors after which the board has dropped or misread at least one command.
COMMAND_LOST_ERRORS = (
    MaestroError.SERIAL_SIGNAL
    | MaestroError.SERIAL_OVERRUN
    | MaestroError.SERIAL_BUFFER_FULL
    | MaestroError.SERIAL_CRC
    | MaestroError.SERIAL_PROTOCOL
)


def crc7(message: bytes) -> int:
    """CRC-7 of ``message`` as the Maestro computes it (guide 5.d; ``crc7(b"\\x83\\x01") == 0x17``)."""
    crc = 0
    for byte in message:
        crc ^= byte
        for _ in range(8):
            if crc & 1:
                crc ^= CRC7_POLYNOMIAL
            crc >>= 1
    return crc


def _check_channel(channel: int) -> int:
    if not isinstance(channel, int) or isinstance(channel, bool):
        raise TypeError(f"channel must be an int, got {type(channel).__name__}")
    if not 0 <= channel <= MAX_CHANNEL:
        raise ValueError(f"channel {channel} is outside 0..{MAX_CHANNEL}; fix the calibration file")
    return channel


def frame(command: bytes, *, crc: bool = False, device_number: int | None = None) -> bytes:
    """Wrap compact-protocol ``command`` bytes for the wire.

    :param command: the compact form (command byte with its top bit set, then 7-bit data bytes)
    :param crc: append the CRC-7 byte (the board's "Enable CRC" setting must match)
    :param device_number: ``None`` for the compact protocol, or 0..127 for the Pololu protocol
    """
    if device_number is not None:
        if not 0 <= device_number <= 127:
            raise ValueError(f"device_number must be 0..127, got {device_number}")
        command = bytes([POLOLU_START, device_number, command[0] & 0x7F]) + command[1:]
    return command + bytes([crc7(command)]) if crc else command


def set_target(channel: int, quarter_us: int) -> bytes:
    """Set Target (0x84): ``set_target(0, 6000) == bytes([0x84, 0x00, 0x70, 0x2E])``."""
    _check_channel(channel)
    if not 0 <= quarter_us <= MAX_TARGET:
        raise ValueError(f"target {quarter_us} quarter-us is outside 0..{MAX_TARGET}")
    return bytes([SET_TARGET, channel]) + _seven_bit_pair(quarter_us)


def _seven_bit_pair(value: int) -> bytes:
    return bytes([value & 0x7F, (value >> 7) & 0x7F])


def set_speed(channel: int, speed: int) -> bytes:
    """Set Speed (0x87): the channel's speed limit in 0.25 us per 10 ms (0: no limit)."""
    _check_channel(channel)
    if not 0 <= speed <= MAX_SPEED:
        raise ValueError(f"speed {speed} is outside 0..{MAX_SPEED}")
    return bytes([SET_SPEED, channel]) + _seven_bit_pair(speed)


def set_acceleration(channel: int, acceleration: int) -> bytes:
    """Set Acceleration (0x89): the channel's acceleration limit, 0..255 (0: no limit)."""
    _check_channel(channel)
    if not 0 <= acceleration <= MAX_ACCELERATION:
        raise ValueError(f"acceleration {acceleration} is outside 0..{MAX_ACCELERATION}")
    return bytes([SET_ACCELERATION, channel]) + _seven_bit_pair(acceleration)


def set_multiple_targets(first_channel: int, quarter_us: Sequence[int]) -> bytes:
    """Set Multiple Targets (0x9F): consecutive channels from ``first_channel`` at once."""
    _check_channel(first_channel)
    if not quarter_us or first_channel + len(quarter_us) - 1 > MAX_CHANNEL:
        raise ValueError(f"{len(quarter_us)} targets from channel {first_channel} do not fit channels "
                         f"0..{MAX_CHANNEL}")
    for target in quarter_us:
        if not 0 <= target <= MAX_TARGET:
            raise ValueError(f"target {target} quarter-us is outside 0..{MAX_TARGET}")
    return bytes([SET_MULTIPLE_TARGETS, len(quarter_us), first_channel]) + b"".join(
        _seven_bit_pair(int(t)) for t in quarter_us)


def get_moving_state() -> bytes:
    """Get Moving State (0x93): the board answers 1 while any servo is still moving, else 0."""
    return bytes([GET_MOVING_STATE])


def get_position(channel: int) -> bytes:
    """Get Position (0x90): the board answers the channel's current pulse in quarter-us."""
    return bytes([GET_POSITION, _check_channel(channel)])


def get_errors() -> bytes:
    """Get Errors (0xA1): the board answers its error register and clears it."""
    return bytes([GET_ERRORS])


def go_home() -> bytes:
    """Go Home (0xA2): every channel goes to its configured home ("off", "ignore" or a pulse)."""
    return bytes([GO_HOME])


def decode_u16(reply: bytes) -> int:
    """Decode a 2-byte little-endian reply (Get Position, Get Errors)."""
    if len(reply) != REPLY_LENGTH:
        raise ValueError(f"a Maestro reply is {REPLY_LENGTH} bytes, got {len(reply)}: {reply.hex(' ')}")
    return reply[0] | (reply[1] << 8)


def decode_errors(reply: bytes) -> MaestroError:
    """Decode a Get Errors reply; bits above bit 8 mean the bytes are not a Maestro reply."""
    value = decode_u16(reply)
    if value & ~int(ALL_ERRORS):
        raise ValueError(f"Get Errors reply {reply.hex(' ')} sets undefined bits: garbage on the line")
    return MaestroError(value)


def decode_position(reply: bytes) -> int:
    """Decode a Get Position reply in quarter-us; above 14 bits it is garbage, not a position."""
    value = decode_u16(reply)
    if value > MAX_TARGET:
        raise ValueError(f"Get Position reply {reply.hex(' ')} = {value} exceeds {MAX_TARGET}: garbage")
    return value


#: What makes each error persist, in the words of the guide's error descriptions (4.e) and of the
#: settings that cause it on this host.
_CAUSES = (
    (MaestroError.SERIAL_PROTOCOL,
     "crc= does not match the board's 'Enable CRC' setting, the usual cause (with crc=True and 'Enable "
     "CRC' off each CRC byte reads as a stray data byte; with crc=False and 'Enable CRC' on the next "
     "command interrupts each packet); or the board's serial mode or protocol does not match "
     "(device_number=None is the compact protocol)"),
    (MaestroError.SERIAL_CRC,
     "CRC errors: the board's 'Enable CRC' is on and the CRC bytes it gets are wrong: line noise, or a "
     "sender other than this host on the line"),
    (MaestroError.SERIAL_SIGNAL,
     "framing errors: the baud rate differs from the board's (baudrate=, or detect_baud=True when its "
     "serial mode is 'UART, detect baud rate'), or the TTL line is noisy or not grounded"),
    (MaestroError.SERIAL_OVERRUN | MaestroError.SERIAL_BUFFER_FULL,
     "the board receives bytes faster than it handles them: lower the baud rate"),
    (MaestroError.SERIAL_TIMEOUT,
     "the board's Serial timeout fires between commands: it is shorter than the longest pause between "
     "steps (control_period, and the learner's own pauses); lengthen it, and board_serial_timeout with it"),
    (MaestroError.SCRIPT_STACK | MaestroError.SCRIPT_CALL_STACK | MaestroError.SCRIPT_PROGRAM_COUNTER,
     "a script running on the board crashed: stop or fix it in the Maestro Control Center"),
)

#: Why a Maestro answers nothing at all (a timeout, not an error flag).
SILENT_BOARD_CAUSES = (
    "a Maestro also stays silent when crc= differs from its 'Enable CRC' setting (it waits for a CRC "
    "byte), when device_number= is not its device number, when its serial mode is 'UART, detect baud "
    "rate' and detect_baud=False, or when the baud rate differs")


def likely_causes(flags: MaestroError) -> str:
    """The likely causes of error ``flags`` that keep coming back, one clause per group of bits."""
    causes = [text for bits, text in _CAUSES if flags & bits]
    return "; ".join(causes) if causes else "no error bit is set"


def describe(flags: MaestroError) -> str:
    """``"SERIAL_PROTOCOL|SERIAL_CRC (0x0018)"``: the flag names and the register's value."""
    names = "|".join(flag.name for flag in MaestroError if flags & flag) or "none"
    return f"{names} (0x{int(flags):04x})"

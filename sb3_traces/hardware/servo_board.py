"""Servo-board drivers over pyserial: the Pololu Maestro (compact or Pololu protocol, optional
CRC-7) and the Mini SSC II. Both take an open pyserial port (a device path or a URL handler).

How pyserial behaves, and what the driver does about it:

- ``read(n)`` with a timeout returns *fewer* than ``n`` bytes (possibly none) when the timeout
  expires: :func:`read_exact` keeps reading until ``n`` bytes or its deadline, then raises
  :class:`~sb3_traces.hardware.errors.ResponseTimeoutError`. Every wait is bounded.
- A vanished device raises ``serial.SerialException`` (a subclass of ``OSError`` is also possible
  from the OS): both become :class:`~sb3_traces.hardware.errors.LinkLostError`.
- Bytes left over from an earlier query would be misread as this query's reply: the input
  buffer is drained (and counted in ``stale_bytes``) before every query. A reply that comes
  after its query timed out can come at any time, so no fixed discard window is enough: after a
  timeout (or garbage) the link is *distrusted* (``trusted`` False) and the next query first
  proves it. The line is drained until it has been quiet for ``quiet_time`` (default one
  ``reply_timeout``; every discarded byte counts in ``late_bytes``), then a query whose answer
  is known is sent (on a Maestro, Get Moving State: exactly one byte, 0 or 1, where every
  other reply is two bytes) and the line must stay quiet for ``quiet_time`` after its answer.
  A serial line keeps its order, so once the proof's own answer has come, every late reply has
  come before it; one that arrived with it makes the proof fail (a wrong byte or an extra
  byte), and the link stays distrusted until a proof passes. No reply read while the link is
  distrusted is ever taken for a query's answer.
- Bytes that arrive in time can still be wrong (noise in front of a reply): a Get Position reply
  outside the calibrated pulse range (``position_limits``) is garbage, not a position (and the
  link is distrusted, as after a timeout).
"""

from __future__ import annotations

import logging
import time
from typing import Any, Sequence

import numpy as np
import serial

from sb3_traces.hardware import maestro, mini_ssc
from sb3_traces.hardware.errors import GarbageReplyError, LinkLostError, ResponseTimeoutError

logger = logging.getLogger(__name__)
#: A distrusted line that is never quiet this many quiet times running is garbage, not late replies.
DRAIN_LIMIT = 20


def read_exact(port: Any, size: int, timeout: float) -> bytes:
    """Read exactly ``size`` bytes or raise :class:`ResponseTimeoutError` after ``timeout`` s.

    Each ``port.read`` returns after at most the port's own timeout, so the total wait is at
    most ``timeout`` plus one port timeout.
    """
    deadline = time.monotonic() + timeout
    data = bytearray()
    try:
        while len(data) < size:
            data += port.read(size - len(data))
            if len(data) < size and time.monotonic() >= deadline:
                raise ResponseTimeoutError(
                    f"expected {size} reply bytes within {timeout:.3f} s, got {len(data)}"
                    f"{': ' + data.hex(' ') if data else ''}; check the port, baud rate and board power"
                )
    except (serial.SerialException, OSError) as exc:
        raise LinkLostError(f"serial link lost while reading: {exc}") from exc
    return bytes(data)


class ServoBoard:
    """Common part of the drivers: channels in calibration order, guarded writes, queries.

    :param port: an open pyserial port (``serial.serial_for_url(...)``), with a read timeout
    :param channels: the board channel of each servo, in the calibration's servo order
    :param reply_timeout: longest wait for a complete reply, seconds
    :param quiet_time: after a timeout or garbage, how long the line must be silent before the
        link proof and after its answer (module docstring), seconds; default ``reply_timeout``
    """

    supports_readback = False
    #: Appended to a timeout's message: why this kind of board may say nothing at all.
    silent_causes = ""

    def __init__(self, port: Any, channels: Sequence[int], *, reply_timeout: float = 0.1,
                 quiet_time: float | None = None):
        if getattr(port, "timeout", 0) is None:
            raise ValueError("open the port with a read timeout (timeout=None would block forever)")
        if reply_timeout <= 0:
            raise ValueError(f"reply_timeout must be positive, got {reply_timeout}")
        if quiet_time is not None and not quiet_time > 0:
            raise ValueError(f"quiet_time must be positive seconds, got {quiet_time}")
        self.port = port
        self.channels = [int(c) for c in channels]
        self.reply_timeout = reply_timeout
        self.quiet_time = reply_timeout if quiet_time is None else quiet_time
        self.trusted = True  # False after a timeout or garbage, until a link proof passes
        self.stale_bytes = 0
        self.late_bytes = 0
        self.link_proofs = 0

    def _write(self, data: bytes) -> None:
        try:
            self.port.write(data)
        except (serial.SerialException, OSError) as exc:
            raise LinkLostError(f"serial link lost while writing: {exc}") from exc

    def _query(self, command: bytes, reply_size: int) -> bytes:
        if not self.trusted:
            self._prove_link()
        try:
            waiting = self.port.in_waiting
            if waiting:
                stale = self.port.read(waiting)
                self.stale_bytes += len(stale)
                logger.warning("discarded %d stale byte(s) before a query: %s", len(stale), stale.hex(" "))
        except (serial.SerialException, OSError) as exc:
            raise LinkLostError(f"serial link lost: {exc}") from exc
        self._write(command)
        return self._read_reply(reply_size)

    def _read_reply(self, size: int) -> bytes:
        """``size`` reply bytes; a timeout distrusts the link and says why a board may be silent."""
        try:
            return read_exact(self.port, size, self.reply_timeout)
        except ResponseTimeoutError as exc:
            self.trusted = False
            raise ResponseTimeoutError(f"{exc}{'; ' + self.silent_causes if self.silent_causes else ''}") from None

    def _garbage(self, message: str) -> GarbageReplyError:
        """Garbage on the line: distrust the link (module docstring) and say what was wrong."""
        self.trusted = False
        return GarbageReplyError(message)

    def _link_proof(self) -> tuple[bytes, int, Any] | None:
        """(command, reply size, test of the reply) of a query whose answer is known; None for a
        board that never answers."""
        return None

    def _receive_for(self, seconds: float) -> bytes:
        """Everything that arrives within ``seconds``."""
        deadline, data = time.monotonic() + seconds, bytearray()
        try:
            while time.monotonic() < deadline:
                data += self.port.read(max(1, self.port.in_waiting))  # waits at most the port's timeout
        except (serial.SerialException, OSError) as exc:
            raise LinkLostError(f"serial link lost: {exc}") from exc
        return bytes(data)

    def _drain_until_quiet(self) -> None:
        """Discard what arrives until the line has been quiet for ``quiet_time`` (bounded)."""
        give_up = time.monotonic() + DRAIN_LIMIT * self.quiet_time
        while True:
            late = self._receive_for(self.quiet_time)
            if not late:
                return
            self.late_bytes += len(late)
            logger.warning("discarded %d late byte(s) while the link was distrusted: %s", len(late), late.hex(" "))
            if time.monotonic() >= give_up:
                raise self._garbage(f"the line did not fall quiet for {self.quiet_time:.3f} s within "
                                    f"{DRAIN_LIMIT * self.quiet_time:.1f} s: a stream of bytes nobody asked for "
                                    "(wrong baud rate, or another sender on the line)")

    def _prove_link(self) -> None:
        """Drain, then a query with a known answer, then quiet: the link is trusted again."""
        proof = self._link_proof()
        if proof is None:
            self.trusted = True
            return
        command, size, valid = proof
        self._drain_until_quiet()
        self._write(command)
        answer = self._read_reply(size)  # a timeout leaves the link distrusted
        after = self._receive_for(self.quiet_time)
        self.link_proofs += 1
        if after or not valid(answer):
            self.late_bytes += len(answer) + len(after)
            raise self._garbage(f"the link proof expected a known {size}-byte answer and got "
                                f"{(answer + after).hex(' ')}: late replies still on the line")
        self.trusted = True

    def set_pulses(self, quarter_us: Sequence[int]) -> None:
        """Command every servo (calibration order) to a pulse in quarter-us; 0 means off."""
        raise NotImplementedError

    def read_pulses(self) -> np.ndarray | None:
        """The board's current pulse per servo in quarter-us, or None if it cannot be read."""
        return None

    def errors(self) -> maestro.MaestroError:
        """Read and clear the board's error flags (empty if the board has none)."""
        return maestro.MaestroError(0)

    def go_home(self) -> None:
        """E-stop: every servo to its home (board setting), or the safest the protocol allows."""
        raise NotImplementedError


class MaestroBoard(ServoBoard):
    """Pololu Maestro driver (User's Guide 5.c-5.e).

    Board settings it relies on (made once in the Maestro Control Center, not over serial):
    serial mode "USB Dual Port" or "UART", "Enable CRC" matching ``crc``, a *Serial timeout*
    (e.g. 1 s: the env sends a command at least every control period, so a silent host means a
    dead host, and the board then raises a serial-timeout error and sends every channel home),
    each servo channel's "On startup or error" set to Off or a safe pulse, and its speed limit
    near the servo's real speed, so Get Position tracks where the servo actually is.

    :param crc: append CRC-7 to every command; must match the board's "Enable CRC" setting
    :param device_number: ``None`` for the compact protocol, else the board's device number
        (0..127) for the Pololu protocol (several boards on one line)
    :param position_limits: per servo ``(min, max)`` quarter-us (the calibration's limits): a Get
        Position reply for a servo outside them (and not 0, "off") raises
        :class:`~sb3_traces.hardware.errors.GarbageReplyError`. The board's home pulses (its "On
        startup or error" settings) must then lie inside them too, or be Off
    :param detect_baud: start with a Pololu-protocol Get Errors (``AA``, device number, ``21``):
        its 0xAA is the baud-rate indication the serial mode "UART, detect baud rate" needs, and
        in every other mode it is an ordinary command (addressed to ``device_number``, or 12)
    """

    supports_readback = True
    silent_causes = maestro.SILENT_BOARD_CAUSES

    def __init__(self, port: Any, channels: Sequence[int], *, crc: bool = False,
                 device_number: int | None = None, detect_baud: bool = False, reply_timeout: float = 0.1,
                 position_limits: Sequence[tuple[int, int]] | None = None):
        super().__init__(port, channels, reply_timeout=reply_timeout)
        self.crc = crc
        self.device_number = device_number
        if position_limits is not None and len(position_limits) != len(self.channels):
            raise ValueError(f"position_limits needs one (min, max) per servo ({len(self.channels)}), "
                             f"got {len(position_limits)}")
        self.position_limits = None if position_limits is None else [(int(lo), int(hi)) for lo, hi in position_limits]
        if detect_baud:
            number = maestro.DEFAULT_DEVICE_NUMBER if device_number is None else device_number
            self._query(maestro.frame(maestro.get_errors(), crc=crc, device_number=number), maestro.REPLY_LENGTH)

    def _frame(self, command: bytes) -> bytes:
        return maestro.frame(command, crc=self.crc, device_number=self.device_number)

    def _link_proof(self) -> tuple[bytes, int, Any]:
        """Get Moving State: one byte, 0 or 1 (every other query here answers two bytes)."""
        return self._frame(maestro.get_moving_state()), 1, lambda answer: answer in (b"\x00", b"\x01")

    def set_pulses(self, quarter_us: Sequence[int]) -> None:
        self._write(b"".join(self._frame(maestro.set_target(c, int(q))) for c, q in zip(self.channels, quarter_us)))

    def get_position(self, channel: int) -> int:
        """Get Position of one channel in quarter-us (also reads counters a board exposes)."""
        reply = self._query(self._frame(maestro.get_position(channel)), maestro.REPLY_LENGTH)
        try:
            return maestro.decode_position(reply)
        except ValueError as exc:
            raise self._garbage(str(exc)) from exc

    def read_pulses(self) -> np.ndarray:
        pulses = np.array([self.get_position(c) for c in self.channels], dtype=np.int64)
        for channel, pulse, (low, high) in zip(self.channels, pulses, self.position_limits or ()):
            if pulse != 0 and not low <= pulse <= high:
                raise self._garbage(
                    f"Get Position of channel {channel} answered {pulse} quarter-us, outside its calibrated "
                    f"{low}..{high}: garbage on the line, or the board's home pulse for it lies outside the "
                    "calibration (set it inside, or Off)")
        return pulses

    def errors(self) -> maestro.MaestroError:
        reply = self._query(self._frame(maestro.get_errors()), maestro.REPLY_LENGTH)
        try:
            return maestro.decode_errors(reply)
        except ValueError as exc:
            raise self._garbage(str(exc)) from exc

    def go_home(self) -> None:
        self._write(self._frame(maestro.go_home()))

    def servos_off(self) -> None:
        """Stop the pulses on every servo channel (target 0): hobby servos go limp."""
        self.set_pulses([0] * len(self.channels))


class MiniSSCBoard(ServoBoard):
    """Mini SSC II driver: write-only, so no read-back, no errors, no home command.

    :param limits_us: per servo (min_us, max_us); a position byte is chosen inside them, so the
        board's 256-step quantisation never leaves the calibrated limits
    :param center_us: pulse at position 127
    :param range_us: pulse offset at positions 0 and 254 (the board's range setting)
    """

    def __init__(self, port: Any, channels: Sequence[int], limits_us: Sequence[tuple[float, float]], *,
                 center_us: float = mini_ssc.DEFAULT_CENTER_US, range_us: float = mini_ssc.DEFAULT_RANGE_US, neutral_us: Sequence[float] | None = None,
                 reply_timeout: float = 0.1):
        super().__init__(port, channels, reply_timeout=reply_timeout)
        self.limits_us = [(float(lo), float(hi)) for lo, hi in limits_us]
        self.center_us, self.range_us = center_us, range_us
        for channel, (lo, hi) in zip(self.channels, self.limits_us):
            if not lo <= mini_ssc.pulse_us(self._position_inside((lo + hi) / 2, lo, hi), center_us=center_us,
                                           range_us=range_us) <= hi:
                raise ValueError(
                    f"channel {channel}: no Mini SSC position gives a pulse in {lo}..{hi} us with center "
                    f"{center_us} us and range {range_us} us; widen the calibration or set the board's range")
        self.neutral_us = list(neutral_us) if neutral_us is not None else [center_us] * len(self.channels)

    def _position_inside(self, pulse: float, low: float, high: float) -> int:
        pos = mini_ssc.position_byte(pulse, center_us=self.center_us, range_us=self.range_us)
        args = {"center_us": self.center_us, "range_us": self.range_us}
        while pos > 0 and mini_ssc.pulse_us(pos, **args) > high:
            pos -= 1
        while pos < mini_ssc.MAX_POSITION and mini_ssc.pulse_us(pos, **args) < low:
            pos += 1
        return pos

    def set_pulses(self, quarter_us: Sequence[int]) -> None:
        commands = []
        for c, q, (lo, hi), neutral in zip(self.channels, quarter_us, self.limits_us, self.neutral_us):
            pulse = neutral if q == 0 else q / 4.0  # a Mini SSC cannot switch a servo off
            commands.append(mini_ssc.set_position(c, self._position_inside(pulse, lo, hi)))
        self._write(b"".join(commands))

    def go_home(self) -> None:
        """No home command in the protocol: the neutral stance is the safest it can do."""
        self.set_pulses([0] * len(self.channels))

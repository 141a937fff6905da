"""A servo board that speaks the real protocols and moves the simulated hexapod behind them.

:class:`HexapodEmulator` is the device side of a serial line, byte for byte: it parses the
Maestro compact and Pololu protocols (with or without CRC-7) and the Mini SSC protocol, answers
Get Position / Get Errors / Get Moving State, keeps the Maestro's error register (every error
sends the servos home, as on the board), obeys Go Home and the board's serial-timeout watchdog,
and drives the simulator's pure functions with the commanded pulses: ``servos.servo_step`` plays
the servos (the Maestro's Get Position then reports the joint's position, as with the board's
speed limit matched to the servos), ``mechanics.body_displacement`` and
``mechanics.mouse_counts`` move the body and the dragged mouse. The mouse is offered as a PS/2
packet stream (:meth:`mouse_bytes`) and, unless ``counter_channels=None`` (a stock board), as
14-bit counters on two spare channels.

It knows the Maestro servo commands of :mod:`.maestro` (Set Target, Set Multiple Targets, Set
Speed, Set Acceleration, Get Position, Get Moving State, Get Errors, Go Home); any other command
byte is a protocol error, as on the board. Speed and acceleration limits are stored
(:attr:`speeds`, :attr:`accelerations`) but the simulated servos keep the simulator's speeds.
A Pololu-protocol packet for another device number is ignored up to the next command byte, as
a board on a shared line does (guide 5.c).

Time is emulated: ``(clock() - start) * time_scale`` seconds, advanced before every command and
every mouse read, in sub-steps of at most one control period; the noise of a sub-step of length
``dt`` is the simulator's one-period noise scaled by ``sqrt(dt / period)`` (so it adds up like a
random walk, whatever the host's polling rate).

Faults for tests: :attr:`pending_output` (bytes sent at the next host transfer, ahead of any
reply: stale bytes after a write, garbage in front of a query's reply), :attr:`silent` (drop
replies: read timeouts, or a one-way fault when the board still hears), :attr:`reply_delay`
(replies sent that many ``clock`` seconds late, in order, as on a serial line: a later reply
never overtakes an earlier one; :meth:`late_output` releases them),
:attr:`reply_filter` (rewrite any reply: corrupted bytes), :attr:`errors` (set flags by hand).
What the board saw is counted in :attr:`command_counts` (per command byte) and
:attr:`watchdog_trips`. Reach it through ``hexapod://name`` (:mod:`sb3_traces.hardware.urlhandler`)
or a pseudo-terminal (``python -m sb3_traces.hardware.serve_pty``).
"""

from __future__ import annotations

import collections
import math
import threading
import time
from typing import Callable

import numpy as np

from sb3_traces.envs.hexapod.constants import (
    N_JOINTS,
    P_CONTROL_PERIOD,
    P_SERVO_POSITION_SD,
    draw_noise,
    hexapod_params,
)
from sb3_traces.envs.hexapod.mechanics import body_displacement, mouse_counts
from sb3_traces.envs.hexapod.servos import servo_step
from sb3_traces.hardware import maestro, mini_ssc, ps2
from sb3_traces.hardware.calibration import Calibration
from sb3_traces.hardware.odometry import COUNTER_MODULUS

N_CHANNELS = 24
MIN_ADVANCE_S = 1e-3  # shorter intervals are accumulated, not simulated one by one
#: Data bytes after each Maestro command byte (compact form, before any CRC); Set Multiple
#: Targets has 2 + 2 * count, its count being its first data byte.
DATA_LENGTH = {maestro.SET_TARGET: 3, maestro.SET_SPEED: 3, maestro.SET_ACCELERATION: 3,
               maestro.GET_POSITION: 1, maestro.GET_MOVING_STATE: 0, maestro.GET_ERRORS: 0,
               maestro.GO_HOME: 0, maestro.SET_MULTIPLE_TARGETS: 1}
#: Commands whose first data byte is a channel number.
CHANNEL_COMMANDS = (maestro.SET_TARGET, maestro.SET_SPEED, maestro.SET_ACCELERATION, maestro.GET_POSITION)
#: Get Moving State: a servo still farther from its target than this many times the simulator's
#: settled-position sd (normalised joint units) is moving.
MOVING_SD = 3.0


class HexapodEmulator:
    """The board + robot + mouse (module docstring).

    :param calibration: maps pulses to joints (the same file the host uses); default
        :meth:`Calibration.default`
    :param crc: the board's "Enable CRC" setting
    :param device_number: the board's device number for the Pololu protocol (factory default 12)
    :param detect_baud: serial mode "UART, detect baud rate": bytes before the first 0xAA are lost
    :param serial_timeout: the board's serial timeout in emulated seconds (0 disables it): after
        that long without a valid command it sets SERIAL_TIMEOUT and goes home
    :param home: the channels' "on startup or error" setting: ``"off"`` (no pulses, factory
        default) or ``"neutral"`` (the calibration's neutral pulses)
    :param counter_channels: the two channels reporting the forward and lateral mouse counters
        (a convention of this emulator), or None for a stock board: no counters, every unused
        channel answers Get Position with its target (0 when off)
    :param mini_ssc_center_us: pulse for Mini SSC position 127
    :param mini_ssc_range_us: pulse offset for Mini SSC positions 0 and 254
    :param noise_scale: multiplies the simulator's noise (0: a deterministic robot)
    :param params: simulator constant overrides (``envs.hexapod.constants.PARAMETERS``)
    :param seed: seeds the emulator's own ``numpy`` generator
    :param clock: real-time source in seconds (inject a fake clock for exact tests)
    :param time_scale: emulated seconds per ``clock`` second
    """

    def __init__(self, calibration: Calibration | None = None, *, crc: bool = False, device_number: int = 12,
                 detect_baud: bool = False,
                 serial_timeout: float = 0.0, home: str = "off", counter_channels: tuple[int, int] = (22, 23),
                 mini_ssc_center_us: float = mini_ssc.DEFAULT_CENTER_US,
                 mini_ssc_range_us: float = mini_ssc.DEFAULT_RANGE_US, noise_scale: float = 1.0,
                 params: dict[str, float] | None = None, seed: int | None = None,
                 clock: Callable[[], float] = time.monotonic, time_scale: float = 1.0):
        if home not in ("off", "neutral"):
            raise ValueError(f"home must be 'off' or 'neutral', got {home!r}")
        if time_scale <= 0 or serial_timeout < 0 or noise_scale < 0:
            raise ValueError("time_scale must be > 0, serial_timeout and noise_scale >= 0")
        self.calibration = calibration or Calibration.default()
        servo_channels = set(int(c) for c in self.calibration.channels)
        if counter_channels is not None and servo_channels & set(counter_channels):
            raise ValueError(f"counter_channels {counter_channels} collide with servo channels {sorted(servo_channels)}")
        self.crc, self.device_number, self.serial_timeout, self.home = crc, device_number, serial_timeout, home
        self.counter_channels = () if counter_channels is None else tuple(counter_channels)
        self.mini_ssc = {"center_us": mini_ssc_center_us, "range_us": mini_ssc_range_us}
        self.noise_scale = noise_scale
        self.params = hexapod_params(**(params or {}))
        self.rng = np.random.default_rng(seed)
        self.clock, self.time_scale = clock, time_scale
        self._lock = threading.RLock()
        self._start = clock()
        self.now = 0.0  # emulated seconds
        self._last_valid_command = 0.0
        self.targets = np.zeros(N_CHANNELS, dtype=np.int64)  # quarter-us; 0 = no pulses
        self.joints = np.zeros(N_JOINTS)  # standing, alphas centred
        self.joints[1::2] = self.calibration.joint_range["beta"][0]
        self.residual = np.zeros(2)
        self.counters = [0, 0]  # forward, lateral mickeys (unwrapped)
        self.body_mm = np.zeros(2)  # true forward, lateral travel
        self.errors = maestro.MaestroError(0)
        self.speeds = np.zeros(N_CHANNELS, dtype=np.int64)  # Set Speed, 0 = no limit
        self.accelerations = np.zeros(N_CHANNELS, dtype=np.int64)  # Set Acceleration, 0 = no limit
        self.pending_output = bytearray()
        self.silent = False
        self.reply_delay = 0.0
        self.reply_filter: Callable[[bytes, bytes], bytes] | None = None
        self._late: list[tuple[float, bytes]] = []
        self.commands_seen = 0
        self.command_counts: collections.Counter[int] = collections.Counter()
        self.watchdog_trips = 0
        self._ignoring = False  # skipping a Pololu-protocol packet addressed to another device
        self._mouse = bytearray()
        self._parser = bytearray()
        self.detect_baud = detect_baud
        self._awaiting_baud = detect_baud

    # -- time and physics ------------------------------------------------------------------
    def _servo_pulses(self) -> np.ndarray:
        return self.targets[self.calibration.channels]

    def advance(self) -> None:
        """Bring the robot up to the current emulated time (watchdog, servos, body, mouse)."""
        with self._lock:
            now = (self.clock() - self._start) * self.time_scale
            if self.serial_timeout and now - self._last_valid_command > self.serial_timeout:
                if not self.errors & maestro.MaestroError.SERIAL_TIMEOUT:
                    self._simulate_until(self._last_valid_command + self.serial_timeout)
                    self._fault(maestro.MaestroError.SERIAL_TIMEOUT)
                    self.watchdog_trips += 1
            self._simulate_until(now)

    def _simulate_until(self, until: float) -> None:
        period = self.params[P_CONTROL_PERIOD]
        while until - self.now >= MIN_ADVANCE_S:
            dt = min(until - self.now, period)
            self._simulate(dt, period)
            self.now += dt

    def _simulate(self, dt: float, period: float) -> None:
        pulses = self._servo_pulses()
        current = self.calibration.pulses(self.joints)
        targets = self.calibration.joints(np.where(pulses == 0, current, pulses))  # limp servos hold
        servo_noise, body_noise = draw_noise(self.rng, self.noise_scale * math.sqrt(dt / period))
        params = self.params.copy()
        params[P_CONTROL_PERIOD] = dt
        after = servo_step(self.joints, targets, servo_noise, params)
        forward_mm, lateral_mm = body_displacement(self.joints, after, body_noise, self.params)
        forward, lateral, res_f, res_l = mouse_counts(
            forward_mm, lateral_mm, self.residual[0], self.residual[1], body_noise, self.params)
        self.joints, self.residual[:] = after, (res_f, res_l)
        self.body_mm += (forward_mm, lateral_mm)
        self.counters[0] += forward
        self.counters[1] += lateral
        if forward or lateral:
            self._mouse += ps2.encode_motion(lateral, forward)  # PS/2: +X right, +Y forward

    # -- the serial line -------------------------------------------------------------------
    def receive(self, data: bytes) -> bytes:
        """Feed bytes from the host; return the bytes the board sends back now (late replies,
        with :attr:`reply_delay` set, come from :meth:`late_output`)."""
        with self._lock:
            self.advance()
            out = bytearray()
            for byte in data:
                if self._awaiting_baud:  # nothing is understood before the baud-rate byte 0xAA,
                    if byte != maestro.POLOLU_START:  # which also starts a Pololu-protocol command
                        continue
                    self._awaiting_baud = False
                if self._ignoring:  # another device's packet lasts until the next command byte
                    if byte < 0x80:
                        continue
                    self._ignoring = False
                self._parser.append(byte)
                reply = self._parse()
                if reply is not None and not self.silent:
                    out += reply
            if self.pending_output:  # injected bytes go out with the next transfer
                out = self.pending_output + out
                self.pending_output = bytearray()
            if (self.reply_delay > 0 or self._late) and out:  # a line keeps its order: never overtake
                due = max([self.clock() + self.reply_delay] + [at for at, _ in self._late])
                self._late.append((due, bytes(out)))
                return b""
            return bytes(out)

    def late_output(self) -> bytes:
        """Replies held back by :attr:`reply_delay` whose time has come."""
        with self._lock:
            now = self.clock()
            due = [data for at, data in self._late if at <= now]
            self._late = [(at, data) for at, data in self._late if at > now]
            return b"".join(due)

    def _parse(self) -> bytes | None:
        """Act on the parser buffer once it holds a complete command; return a reply or None."""
        buf = self._parser
        first = buf[0]
        if first == mini_ssc.SYNC:
            if len(buf) < 3:
                return None
            servo, position = buf[1], buf[2]
            del buf[:]
            if servo < N_CHANNELS and position <= mini_ssc.MAX_POSITION:
                self._valid_command()
                self.targets[servo] = round(4 * mini_ssc.pulse_us(position, **self.mini_ssc))
            return None
        if first < 0x80:  # a data byte where a command byte must be
            del buf[:]
            self._fault(maestro.MaestroError.SERIAL_PROTOCOL)
            return None
        if len(buf) > 1 and buf[-1] >= 0x80:  # a new command byte interrupts an incomplete command
            self._fault(maestro.MaestroError.SERIAL_PROTOCOL)
            del buf[:-1]
            return self._parse()
        pololu = first == maestro.POLOLU_START
        if pololu and len(buf) == 2 and buf[1] != self.device_number:
            del buf[:]  # addressed to another board on the line: ignored, whatever it says
            self._ignoring = True
            return None
        header = 3 if pololu else 1
        if len(buf) < header:
            return None
        command = (buf[2] | 0x80) if pololu else first
        if command not in DATA_LENGTH:
            del buf[:]
            self._fault(maestro.MaestroError.SERIAL_PROTOCOL)
            return None
        length = header + DATA_LENGTH[command]
        if command == maestro.SET_MULTIPLE_TARGETS and len(buf) > header:
            length += 1 + 2 * buf[header]  # first channel, then a (low, high) pair per target
        length += 1 if self.crc else 0
        if len(buf) < length:
            return None
        packet = bytes(buf[:length])
        del buf[:]
        if self.crc:
            packet, crc = packet[:-1], packet[-1]
            if maestro.crc7(packet) != crc:
                self._fault(maestro.MaestroError.SERIAL_CRC)
                return None
        reply = self._execute(command, packet[header:])
        if reply is not None and self.reply_filter is not None:
            reply = self.reply_filter(bytes([command]) + packet[header:], reply)
        return reply

    def _valid_command(self) -> None:
        self.commands_seen += 1
        self._last_valid_command = self.now

    def _execute(self, command: int, data: bytes) -> bytes | None:
        if command in CHANNEL_COMMANDS and data[0] >= N_CHANNELS:
            self._fault(maestro.MaestroError.SERIAL_PROTOCOL)  # no such channel: ignored, no reply
            return None
        if command == maestro.SET_MULTIPLE_TARGETS and not (data[0] >= 1 and data[1] + data[0] <= N_CHANNELS):
            self._fault(maestro.MaestroError.SERIAL_PROTOCOL)
            return None
        self._valid_command()
        self.command_counts[command] += 1
        value = data[-2] | (data[-1] << 7) if len(data) >= 3 else 0
        if command == maestro.SET_TARGET:
            self.targets[data[0]] = value
        elif command == maestro.SET_MULTIPLE_TARGETS:
            count, first = data[0], data[1]
            for k in range(count):
                self.targets[first + k] = data[2 + 2 * k] | (data[3 + 2 * k] << 7)
        elif command == maestro.SET_SPEED:
            self.speeds[data[0]] = value
        elif command == maestro.SET_ACCELERATION:
            self.accelerations[data[0]] = min(value, maestro.MAX_ACCELERATION)
        elif command == maestro.GET_POSITION:
            return self._position(data[0]).to_bytes(2, "little")
        elif command == maestro.GET_MOVING_STATE:
            return bytes([int(self._moving())])
        elif command == maestro.GET_ERRORS:
            value, self.errors = int(self.errors), maestro.MaestroError(0)
            return value.to_bytes(2, "little")
        else:  # GO_HOME
            self._go_home()
        return None

    def _moving(self) -> bool:
        """A powered servo is still on its way to its target (beyond its settling noise)."""
        pulses = self._servo_pulses()
        if not pulses.any():
            return False
        current = self.calibration.pulses(self.joints)
        targets = self.calibration.joints(np.where(pulses == 0, current, pulses))
        tolerance = MOVING_SD * self.noise_scale * self.params[P_SERVO_POSITION_SD] + 1e-3
        return bool(np.max(np.abs(self.joints - targets)) > tolerance)

    def _position(self, channel: int) -> int:
        if channel in self.counter_channels:
            return self.counters[self.counter_channels.index(channel)] % COUNTER_MODULUS
        servo = np.flatnonzero(self.calibration.channels == channel)
        if servo.size and self.targets[channel] != 0:
            return int(self.calibration.pulses(self.joints)[servo[0]])
        return int(self.targets[channel])

    def _fault(self, error: maestro.MaestroError) -> None:
        """Set an error bit; as on the board, every error sends the servos home (guide 4.e)."""
        self.errors |= error
        self._go_home()

    def _go_home(self) -> None:
        if self.home == "off":
            self.targets[:] = 0
        else:
            self.targets[self.calibration.channels] = self.calibration.neutral_q

    def power_cycle(self) -> None:
        """Switch the board off and on (for tests): targets back to their startup setting (the
        home), error register and parser cleared, counters from 0; the robot stays where it is."""
        with self._lock:
            self.advance()
            self._go_home()
            self.errors = maestro.MaestroError(0)
            self._parser.clear()
            self._ignoring, self._awaiting_baud = False, self.detect_baud
            self.counters = [0, 0]
            self._last_valid_command = self.now

    # -- the mouse -------------------------------------------------------------------------
    def mouse_bytes(self) -> bytes:
        """PS/2 packets for the motion since the last call."""
        with self._lock:
            self.advance()
            out, self._mouse = bytes(self._mouse), bytearray()
            return out


def warm_up() -> None:
    """Load every compiled function an emulator uses (from numba's cache), so a freshly started
    server answers its first query in time instead of after a compile or cache load."""
    clock = [0.0]
    emulator = HexapodEmulator(seed=0, clock=lambda: clock[0])
    emulator.receive(maestro.set_target(0, 6000) + maestro.get_position(0))
    clock[0] = 1.0
    emulator.mouse_bytes()

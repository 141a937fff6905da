"""``HexapodSerial-v0``: the hexapod of domain 3 on a real servo board (or the emulator).

Same spaces, reflexes, observation boxes and reward as the simulator (``Hexapod-v0``;
``continuous_observation=True`` gives ``HexapodContinuous-v0``'s Box), so a model learns on
either. The loop runs at a fixed rate, like a robot's control loop: observations are sampled
every ``control_period`` seconds, on a schedule that starts at the end of :meth:`reset`. Each step:

1. the simulator's reflex controller (``reflexes.reflex_targets``) turns the action and the
   current joint positions into tripod targets; the calibration maps them to 12 clamped pulses,
   sent to the board at once;
2. sleep until the next tick of the schedule. If it has already passed (the learner and the
   reads took longer than a period), that is an overrun: logged, counted in ``overruns`` and
   ``info["overrun"]``, and the schedule restarts from now;
3. Get Errors (a health check that also proves the link is alive), then the joints are read
   back with Get Position (on a Mini SSC, which cannot be read, they are dead-reckoned with the
   simulator's noise-free ``servos.servo_step``) and the mouse is read;
4. observation ``encoding.encode_box(joints, triggers)``, reward as ``Hexapod-v0``:
   ``reward_scale * (forward - lateral_penalty * |lateral|)`` in mickeys.

Faults (each one ends in a known state, never in a silently wrong reading):

- A lost link, a reply timeout or garbage that persists after one retry: the env sends Go Home
  (it may still reach a board that hears but cannot answer), closes the port and ends the
  episode with ``truncated=True`` and ``info["link_lost"]``. The next :meth:`reset` reconnects,
  bounded by ``reconnect_timeout`` (then :class:`~sb3_traces.hardware.errors.LinkLostError`).
  While it waits it stays quiet for longer than ``board_serial_timeout`` after every
  unanswered probe, so the board's own watchdog fires and sends the servos home.
- Board errors: those that mean the board lost a command (CRC, protocol, overrun, ...) make the
  step resend its targets; a serial-timeout error (the watchdog sent the servos home) truncates
  the episode. Errors on ``board_error_steps`` checks in a row, or on half of the last ten
  times as many checks, truncate it
  (``info["board_errors_persist"]``); if they come back after the reset,
  :class:`~sb3_traces.hardware.errors.PersistentBoardError` stops ``learn()``, naming the flags
  and their likely cause (``maestro.likely_causes``: CRC, device number, baud rate, ...).
- Read-back positions outside the calibrated limits are garbage (retried); a mouse reading
  beyond what one step can move (:func:`~sb3_traces.hardware.health.max_step_counts`, from the
  robot's ``params``) is a fault: reward 0, ``info["odometry_fault"]``, the mouse resynchronised.
- A read-back board whose servos all read off right after a step's targets, with no error flag
  to explain it, has restarted (a power cycle behind the same port, its counters from 0): reward
  0, fresh odometry baselines, the episode ends (``info["board_restarted"]``). A board whose
  servos' startup setting is a pulse, not Off, restarts unseen.
- Servos that move for ``silent_mouse_steps`` steps while the mouse reads exactly zero give one
  ``RuntimeWarning`` naming the ``mouse`` setting.

Reset moves slowly (``reset_duration``) to a neutral stance: alphas centred, feet down, and with
a read-back board waits (``settle_timeout``) until the servos report they are there.
E-stop (Go Home, then servos off when ``estop="off"``) on :meth:`close`, on any exception
raised inside the env, on Ctrl-C, SIGTERM or SIGHUP anywhere, at exit (:mod:`.estop`), and when
the env is garbage collected. A board that reports its Serial timeout off (only the in-process
emulator can) gives one ``RuntimeWarning``: after a SIGKILL nothing else sends the servos home.
An exception *outside* the env (say in a notebook cell) leaves it open: use it as a
context manager (``with gym.make("HexapodSerial-v0", ...) as env:``) or call ``close()``, and
set the board's Serial timeout, which sends the servos home whenever the host falls silent.
"""

from __future__ import annotations

import logging
import os
import time
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import serial

try:
    import grp  # names a device's group in the permission error
except ImportError:  # not on Windows
    grp = None

from sb3_traces.envs.hexapod.constants import (
    BETA_MIN,
    CONTROL_PERIOD_S,
    P_CONTROL_PERIOD,
    P_COUNTS_PER_MM,
    SERVO_NOISE_SIZE,
    hexapod_params,
)
from sb3_traces.envs.hexapod.encoding import encode_box
from sb3_traces.envs.hexapod.env import HexapodEnv, hexapod_reward
from sb3_traces.envs.hexapod.reflexes import action_triggers, reflex_targets
from sb3_traces.envs.hexapod.servos import servo_step
from sb3_traces.hardware import estop as estop_registry
from sb3_traces.hardware import maestro, mini_ssc
from sb3_traces.hardware.calibration import Calibration
from sb3_traces.hardware.errors import (
    GarbageReplyError, HardwareError, LinkLostError, PersistentBoardError, ResponseTimeoutError)
from sb3_traces.hardware.health import ErrorStreak, SilentMouseWatch, max_step_counts
from sb3_traces.hardware.odometry import BoardCounterMouse, EvdevMouse, PS2StreamMouse, find_mice, mounted
from sb3_traces.hardware.servo_board import MaestroBoard, MiniSSCBoard
from sb3_traces.hardware.traffic_log import TrafficLog

logger = logging.getLogger(__name__)
PROTOCOLS = ("maestro", "mini_ssc")
RETRIED_FAULTS = (ResponseTimeoutError, GarbageReplyError)
#: Reset waits (up to ``settle_timeout``) until every read-back joint is this close to the stance.
SETTLED_JOINT_ERROR = 0.1
#: After an unanswered probe the reconnect loop stays quiet this many board serial timeouts.
WATCHDOG_MARGIN = 1.5
_REQUIRED = object()
MOUSE_CHOICES = (
    "mouse='evdev:/dev/input/eventN': a USB mouse dragged behind the robot, read through Linux's evdev "
    "(the paper's set-up; pip install 'sb3-traces[evdev]')",
    "mouse='/dev/ttyUSB1' (any port or pyserial URL): the packet stream of a PS/2 mouse on a serial adapter",
    "mouse='board': counters the board reports on counter_channels (22, 23 by default): the emulator "
    "does this, a stock Maestro does not",
    "mouse=<object>: your own odometry, with read() -> (forward, lateral) counts and discard()",
    "mouse=None: no odometry at all, every reward 0 (to test the link only)",
)


def _mouse_required() -> TypeError:
    try:
        mice = find_mice()
        found = f"mice found: {', '.join(mice)}" if mice else "no readable evdev mouse was found"
    except ImportError:
        found = "python-evdev is not installed, so no mouse was looked for"
    return TypeError("HexapodSerial-v0 needs mouse=, the odometry that turns the robot's motion into "
                     "rewards; one of:\n  " + "\n  ".join(MOUSE_CHOICES) + f"\n({found})")


def _open_port(url: str, baudrate: int, timeout: float) -> Any:
    try:
        return serial.serial_for_url(url, baudrate=baudrate, timeout=timeout, write_timeout=max(timeout, 0.5))
    except (serial.SerialException, OSError) as exc:
        raise LinkLostError(f"cannot open {url}: {exc}") from exc
    except ValueError as exc:  # pyserial: unknown URL scheme or bad setting
        raise ValueError(f"bad port {url!r}: {exc}") from exc


def check_device_path(url: str, what: str) -> None:
    """Fail at once, naming the fix, when a device path (not a pyserial URL) is missing or not
    readable and writable: no reconnect loop can mend either (the env checks before its first
    connect; later, a vanished path is a USB adapter coming back, and it waits)."""
    if "://" in url:
        return
    if not os.path.exists(url):
        raise FileNotFoundError(
            f"{what} {url} does not exist: is it plugged in and powered? (ls /dev/ttyACM* /dev/ttyUSB* /dev/input/ "
            "lists the candidates; the emulator prints its link)")
    if not os.access(url, os.R_OK | os.W_OK):
        try:
            group = grp.getgrgid(os.stat(url).st_gid).gr_name if grp is not None else "its group"
        except KeyError:
            group = "its group"
        raise PermissionError(
            f"no permission to read and write {what} {url}: add yourself to {group} (sudo usermod -aG {group} "
            "$USER, then log in again) or add a udev rule that gives you the device")


def _check_counter_channels(channels: Any, calibration: Calibration) -> None:
    """``mouse="board"``: two distinct channel numbers, none of them driving a servo."""
    channels = tuple(channels)
    if (len(channels) != 2 or len(set(channels)) != 2
            or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= maestro.MAX_CHANNEL
                       for c in channels)):
        raise ValueError(f"counter_channels must be two distinct channels in 0..{maestro.MAX_CHANNEL}, got {channels!r}")
    servos = {int(c): s.name for c, s in zip(calibration.channels, calibration.servos)}
    taken = {c: servos[c] for c in channels if c in servos}
    if taken:
        raise ValueError(f"counter_channels {channels} include servo channels {taken}: move the counters or the "
                         "servos in the calibration")


class HexapodSerialEnv(gym.Env):
    """The hexapod over a serial servo board (module docstring).

    :param port: the board's port: a device path (``"/dev/ttyACM0"``, or the link the emulator's
        ``sb3-traces emulator --link /tmp/hexapod`` prints) or any pyserial URL
        (``"rfc2217://host:port"``; ``"hexapod://NAME"`` is an emulator plugged in *in this process*
        with ``sb3_traces.hardware.plug(NAME, HexapodEmulator())``)
    :param protocol: ``"maestro"`` (Pololu Maestro compact/Pololu protocol) or ``"mini_ssc"``
    :param calibration: a :class:`Calibration`, a path to its JSON file, or None for
        :meth:`Calibration.default`
    :param mouse: required, the odometry: ``"evdev:/dev/input/eventN"`` (a USB mouse, the paper's
        set-up), a port or URL carrying a PS/2 packet stream, ``"board"`` (counters on
        ``counter_channels``: the emulator's convention, not a stock Maestro's), an odometry
        object (with ``read()`` and ``discard()``), or None (no odometry: every reward is 0)
    :param mouse_forward: which mouse axis points forward (``"+y"``, ``"-y"``, ``"+x"``, ``"-x"``)
    :param control_period: seconds per step (the paper's robot: about 0.36 s)
    :param baudrate: the board's baud rate (the Maestro detects it automatically)
    :param mouse_baudrate: baud rate of a PS/2 stream port
    :param crc: CRC-7 on every Maestro command (must match the board's setting)
    :param device_number: None for the compact protocol, else the Pololu-protocol device number
    :param detect_baud: the board's serial mode is "UART, detect baud rate" (the Maestro's factory
        setting on its TTL pins; not needed on its USB command port, e.g. ``/dev/ttyACM0``)
    :param read_timeout: pyserial read timeout, seconds
    :param reply_timeout: longest wait for a complete reply, seconds
    :param reset_duration: seconds taken to move to the neutral stance at reset
    :param reset_steps: intermediate poses on the way there
    :param settle_timeout: then wait at most this long for the read-back joints to arrive
    :param reconnect_timeout: how long :meth:`reset` keeps trying to reconnect, seconds (long
        enough for a USB adapter to come back, or the emulator to restart from cold)
    :param reconnect_interval: pause between reconnection attempts, seconds
    :param board_serial_timeout: the board's Serial timeout setting in seconds (Maestro Control
        Center, Serial Settings; 0 if it is off). Recommended: on, at 1 s, the default here. A
        control period or reset pace as long as it is refused (the watchdog would fire in every
        step), and after an unanswered probe the reconnect loop is silent for 1.5 times it
    :param board_error_steps: board error checks in a row that end the episode (and stop
        learning if they come back after the reset); errors on half of the last ten times as
        many checks do too
    :param silent_mouse_steps: steps with moving servos and a mouse reading exactly zero before
        the env warns (once) that the odometry is not connected
    :param estop: ``"home"`` (Go Home: the board's configured home) or ``"off"`` (then no pulses;
        Maestro only)
    :param traffic_log: path of a raw traffic log (appended; see :mod:`.traffic_log`), or None
    :param counter_channels: the board channels with the forward and lateral mouse counters
    :param continuous_observation: the simulator's continuous Box(6) instead of Discrete(1024)
    :param lateral_penalty: weight of ``|lateral|`` in the reward, as in ``Hexapod-v0``
    :param reward_scale: multiplies the reward, as in ``Hexapod-v0``
    :param params: simulator constants the host uses (the reflexes' ``lifted_beta``, servo speeds
        for a Mini SSC's dead reckoning, ``stride_mm`` and ``counts_per_mm`` for the bound on one
        step's odometry: set ``counts_per_mm`` to your mouse's counts per inch / 25.4)
    :param mini_ssc_center_us: a Mini SSC board's pulse at position 127
    :param mini_ssc_range_us: a Mini SSC board's pulse offset at positions 0 and 254
    """

    #: ``discount`` and ``relative_temperature``: the simulator's (``gamma=None`` and
    #: ``relative_temperature=None`` take them, ``sb3_traces/common/task_declarations.py``)
    metadata = {"render_modes": [], "discount": 0.9, "relative_temperature": 0.1}

    def __init__(
        self,
        port: str,
        *,
        protocol: str = "maestro",
        calibration: Calibration | str | os.PathLike | None = None,
        mouse: Any = _REQUIRED,
        mouse_forward: str = "+y",
        control_period: float = CONTROL_PERIOD_S,
        baudrate: int = 115200,
        mouse_baudrate: int = 9600,
        crc: bool = False,
        device_number: int | None = None,
        detect_baud: bool = False,
        read_timeout: float = 0.02,
        reply_timeout: float = 0.2,
        reset_duration: float = 2.0,
        reset_steps: int = 20,
        settle_timeout: float = 3.0,
        reconnect_timeout: float = 30.0,
        reconnect_interval: float = 0.5,
        board_serial_timeout: float = 1.0,
        board_error_steps: int = 5,
        silent_mouse_steps: int = 50,
        estop: str = "home",
        traffic_log: str | os.PathLike | None = None,
        counter_channels: tuple[int, int] = (22, 23),
        continuous_observation: bool = False,
        lateral_penalty: float = 1.0,
        reward_scale: float = 1.0,
        params: dict[str, float] | None = None,
        mini_ssc_center_us: float = mini_ssc.DEFAULT_CENTER_US,
        mini_ssc_range_us: float = mini_ssc.DEFAULT_RANGE_US,
    ) -> None:
        if not isinstance(port, str) or not port:
            raise TypeError(f"port must be a device path or pyserial URL string, got {port!r}")
        if protocol not in PROTOCOLS:
            raise ValueError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
        if estop not in ("home", "off"):
            raise ValueError(f"estop must be 'home' or 'off', got {estop!r}")
        if estop == "off" and protocol == "mini_ssc":
            raise ValueError("estop='off' needs protocol='maestro': a Mini SSC cannot switch its pulses off "
                             "(its e-stop is the neutral stance); use estop='home'")
        if mouse is _REQUIRED:
            raise _mouse_required()
        if not (mouse is None or isinstance(mouse, str) or (hasattr(mouse, "read") and hasattr(mouse, "discard"))):
            raise TypeError(f"mouse must be 'board', a port/URL, 'evdev:PATH', an odometry object (read, discard) "
                            f"or None, got {mouse!r}")
        if mouse == "board" and protocol != "maestro":
            raise ValueError("mouse='board' needs protocol='maestro' (a Mini SSC cannot be read); "
                             "give a PS/2 port, 'evdev:/dev/input/eventN' or None")
        for name, value in (("control_period", control_period), ("reset_duration", reset_duration),
                            ("settle_timeout", settle_timeout),
                            ("reconnect_timeout", reconnect_timeout), ("reconnect_interval", reconnect_interval),
                            ("board_serial_timeout", board_serial_timeout)):
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be finite and >= 0 seconds, got {value}")
        if control_period == 0:
            raise ValueError(
                "control_period must be > 0 seconds (the simulator's servo and ground parameters are set per "
                f"control period), got 0; the paper's robot steps every {CONTROL_PERIOD_S} s"
            )
        if protocol == "maestro" and board_serial_timeout > 0:
            pause = max(control_period, reset_duration / max(int(reset_steps), 1))
            if pause >= board_serial_timeout:
                raise ValueError(
                    f"control_period {control_period} s (or reset_duration / reset_steps) is not shorter than "
                    f"board_serial_timeout {board_serial_timeout} s: the board's watchdog would fire between "
                    "commands; lengthen the board's Serial timeout and pass it as board_serial_timeout")
        for name, value in (("read_timeout", read_timeout), ("reply_timeout", reply_timeout)):
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be finite and > 0 seconds (every wait is bounded), got {value}")
        if int(reset_steps) < 1:
            raise ValueError(f"reset_steps must be >= 1, got {reset_steps}")
        # The simulator's env defines the spaces and validates the reward settings: borrow them.
        reference = HexapodEnv(continuous_observation=continuous_observation,
                               lateral_penalty=lateral_penalty, reward_scale=reward_scale, params=params)
        self.observation_space, self.action_space = reference.observation_space, reference.action_space
        self.continuous_observation = reference.continuous_observation
        self.lateral_penalty, self.reward_scale = reference.lateral_penalty, reference.reward_scale
        self.params = hexapod_params(**{**(params or {}), "control_period": control_period})

        self.port_url, self.protocol, self.baudrate, self.mouse_baudrate = port, protocol, baudrate, mouse_baudrate
        if calibration is None:
            calibration = Calibration.default()
        elif not isinstance(calibration, Calibration):
            calibration = Calibration.load(calibration)
        self.calibration = calibration
        if mouse == "board":
            _check_counter_channels(counter_channels, calibration)
        self.mouse_spec, self.mouse_forward = mouse, mouse_forward
        mounted(None, mouse_forward)  # validates the orientation now, not at the first reset
        self.control_period, self.crc, self.device_number = control_period, crc, device_number
        self.detect_baud = detect_baud
        self.read_timeout, self.reply_timeout = read_timeout, reply_timeout
        self.reset_duration, self.reset_steps = reset_duration, int(reset_steps)
        self.settle_timeout = settle_timeout
        self.reconnect_timeout, self.reconnect_interval = reconnect_timeout, reconnect_interval
        self.board_serial_timeout = board_serial_timeout
        self.estop_mode, self.counter_channels = estop, tuple(counter_channels)
        self._error_streak = ErrorStreak(board_error_steps)
        self._silent_mouse = SilentMouseWatch(silent_mouse_steps)
        self.max_step_counts = max_step_counts(self.params)
        self.mini_ssc = {"center_us": mini_ssc_center_us, "range_us": mini_ssc_range_us}
        self._log_file = open(traffic_log, "a") if traffic_log is not None else None
        self._warned_watchdog_off = False

        self.board: MaestroBoard | MiniSSCBoard | None = None
        self.odometry: Any = None
        self._ports: list[Any] = []
        self.joints = self._stance()
        self.triggers = (False, False)
        self._tick = time.monotonic()  # when the last observation was sampled
        self.overruns = 0
        self.reconnects = 0
        self.board_faults = 0
        self.odometry_faults = 0
        self.board_restarts = 0
        estop_registry.register(self)

    # -- connection --------------------------------------------------------------------------
    def _wrap(self, port: Any, name: str) -> Any:
        return TrafficLog(port, self._log_file, name) if self._log_file is not None else port

    def _check_paths(self) -> None:
        """Before the first connect: the board's and the mouse's device paths exist and open."""
        check_device_path(self.port_url, "the board's port")
        spec = self.mouse_spec
        if isinstance(spec, str) and spec != "board":
            check_device_path(spec.removeprefix("evdev:"), "the mouse")

    def _connect(self) -> None:
        if self.reconnects == 0:
            self._check_paths()
        port = self._wrap(_open_port(self.port_url, self.baudrate, self.read_timeout), "board")
        self._ports = [port]
        channels = self.calibration.channels
        if self.protocol == "maestro":
            limits = list(zip(self.calibration.min_q, self.calibration.max_q))
            self.board = MaestroBoard(port, channels, crc=self.crc, device_number=self.device_number,
                                      detect_baud=self.detect_baud, reply_timeout=self.reply_timeout,
                                      position_limits=limits)
            self._retry(self.board.errors)  # clears old flags and proves the board answers
            self._check_watchdog(port)
        else:
            servos = self.calibration.servos
            self.board = MiniSSCBoard(port, channels, [(s.min_us, s.max_us) for s in servos],
                                      neutral_us=[s.neutral_us for s in servos],
                                      reply_timeout=self.reply_timeout, **self.mini_ssc)
        self.odometry = self._open_odometry()

    def _check_watchdog(self, port: Any) -> None:
        """Warn once if the board reports its Serial timeout off (only an emulator can tell):
        after a SIGKILL or a hung host nothing else sends the servos home."""
        try:
            reported = getattr(port, "board_serial_timeout", None)
        except (serial.SerialException, OSError):
            return
        if reported is None or reported > 0 or self._warned_watchdog_off:
            return
        self._warned_watchdog_off = True
        warnings.warn(
            f"the board on {self.port_url} reports its Serial timeout off: if this process is killed (SIGKILL) or "
            "hangs, the servos keep their last pulses. Set it (Maestro Control Center, Serial Settings; 1 s suits "
            "the default control_period), or serve the emulator without --serial-timeout 0", RuntimeWarning,
            stacklevel=2)

    def _open_odometry(self) -> Any:
        spec = self.mouse_spec
        if spec is None:
            return None
        if spec == "board":
            source = BoardCounterMouse(self.board, *self.counter_channels)
        elif isinstance(spec, str) and spec.startswith("evdev:"):
            source = EvdevMouse(spec[len("evdev:"):])
        elif isinstance(spec, str):
            port = self._wrap(_open_port(spec, self.mouse_baudrate, self.read_timeout), "mouse")
            self._ports.append(port)
            source = PS2StreamMouse(port)
        else:
            source = spec  # the caller's own odometry object
        return mounted(source, self.mouse_forward)

    def _disconnect(self) -> None:
        if isinstance(getattr(self.odometry, "source", None), EvdevMouse):
            self._ports.append(self.odometry.source)
        for port in self._ports:
            try:
                port.close()
            except Exception:  # closing a dead port may fail; it is gone either way
                pass
        self._ports, self.board, self.odometry = [], None, None

    def _link_lost(self, exc: Exception) -> None:
        """Declare the link lost: Go Home first (a board that hears but cannot answer still obeys),
        then close, and say nothing more until the reconnect loop (module docstring)."""
        logger.warning("link to %s lost mid-episode (%s): servos sent home, truncating; reset() reconnects",
                       self.port_url, exc)
        self.emergency_stop()
        self._disconnect()

    @property
    def connected(self) -> bool:
        return self.board is not None

    def _retry(self, query):
        """Run a board query; one retry on a timeout or garbage (stale bytes are drained first)."""
        try:
            return query()
        except RETRIED_FAULTS as exc:
            logger.warning("board query failed (%s); retrying once", exc)
            return query()

    # -- readings ----------------------------------------------------------------------------
    def _stance(self) -> np.ndarray:
        """Neutral stance: alphas centred, feet down (``Hexapod-v0``'s reset without jitter)."""
        alpha_mid = self.calibration.joint_range["alpha"][1]
        return np.array([alpha_mid, BETA_MIN, alpha_mid, BETA_MIN])

    def _read_joints(self, targets: np.ndarray, elapsed: float, info: dict[str, Any] | None = None) -> np.ndarray:
        """The joints read back (dead-reckoned without read-back or with the servos off). With
        ``info`` (a step, targets just sent, no error flag that sends them home): every servo
        reading 0, off, means the board forgot its targets, as a board does that restarted
        (``info["board_restarted"]``)."""
        if self.board.supports_readback:
            pulses = self._retry(self.board.read_pulses)
            if np.all(pulses > 0):
                return self.calibration.joints(pulses)
            if info is not None and not pulses.any():
                info["board_restarted"] = True
        params = self.params.copy()  # no read-back (or servos off): dead-reckon the servos
        params[P_CONTROL_PERIOD] = max(elapsed, 1e-9)
        return servo_step(self.joints, targets, np.zeros(SERVO_NOISE_SIZE), params)

    def _read_odometry(self, info: dict[str, Any]) -> tuple[int, int]:
        """The mouse's counts since the last read; beyond one step's physical bound, a fault."""
        if self.odometry is None:
            return 0, 0
        forward, lateral = self.odometry.read()
        if all(np.isfinite((forward, lateral))) and max(abs(forward), abs(lateral)) <= self.max_step_counts:
            return int(forward), int(lateral)
        self.odometry_faults += 1
        info["odometry_fault"] = True
        if self.odometry_faults == 1 or self.odometry_faults % 100 == 0:
            logger.warning(
                "odometry read (%s, %s) counts in one step: unknown (NaN), or more than the robot can move (%.0f: "
                "twice a full stance stroke at counts_per_mm=%.2f): a corrupted reading, taken as 0 (%d so far). If your "
                "mouse has more than 200 counts per inch, pass params={'counts_per_mm': CPI / 25.4}",
                forward, lateral, self.max_step_counts, self.params[P_COUNTS_PER_MM], self.odometry_faults)
        self.odometry.discard()  # resynchronise (board counters: fresh baselines)
        return 0, 0

    def _board_restarted(self) -> tuple[int, int]:
        """The board restarted (a power cycle behind the same port): its counters started again
        from 0, so this step's motion is unknown; fresh odometry baselines, reward 0, and the
        episode ends (the next reset moves to the stance again)."""
        self.board_restarts += 1
        logger.warning("every servo on %s reads off although targets were just sent, with no error flag: the board "
                       "restarted (power?); reward 0 for this step, odometry restarted, ending the episode (%d so far)",
                       self.port_url, self.board_restarts)
        if self.odometry is not None:
            self.odometry.discard()
        return 0, 0

    def _watch_mouse(self, joints_before: np.ndarray, counts: tuple[int, int]) -> None:
        if self.odometry is not None and self._silent_mouse.update(joints_before, self.joints, counts):
            warnings.warn(
                f"the servos moved for {self._silent_mouse.limit} steps in a row while the odometry read exactly "
                f"zero, so every reward was 0: {self._mouse_hint()}", RuntimeWarning, stacklevel=3)

    def _mouse_hint(self) -> str:
        spec = self.mouse_spec
        if spec == "board":
            return (f"mouse='board' reads counters on channels {self.counter_channels} (counter_channels), a "
                    "convention of this package's emulator that a stock Maestro does not follow; give the "
                    "robot's mouse instead: mouse='evdev:/dev/input/eventN' (a USB mouse; "
                    "sb3_traces.hardware.odometry.find_mice() lists them) or a PS/2 stream's port")
        if isinstance(spec, str) and spec.startswith("evdev:"):
            return (f"is mouse={spec!r} the mouse dragged behind the robot "
                    "(sb3_traces.hardware.odometry.find_mice() lists them), and does it touch the floor?")
        if isinstance(spec, str):
            return (f"mouse={spec!r} carries no PS/2 packets: check the port, the adapter and "
                    f"mouse_baudrate={self.mouse_baudrate}")
        return f"the odometry object given as mouse= ({type(spec).__name__}) reads (0, 0) every step"

    def _board_errors(self, flags: maestro.MaestroError, info: dict[str, Any] | None = None, *,
                      at_reset: bool = False) -> bool:
        """Account for one check of the board's errors; True when the episode must end now."""
        if flags:
            self.board_faults += 1
            logger.warning("board reports %s", maestro.describe(flags))
        verdict = self._error_streak.update(flags, at_reset=at_reset)
        if verdict == ErrorStreak.STOP:
            streak = self._error_streak
            raise PersistentBoardError(
                f"the board on {self.port_url} reported errors {streak.describe()}, and they came "
                f"back after a reset: {maestro.describe(maestro.MaestroError(streak.flags))}. Likely cause: "
                f"{maestro.likely_causes(maestro.MaestroError(streak.flags))}. Stopped, servos sent home")
        if verdict == ErrorStreak.END_EPISODE:
            logger.error("board errors %s (%s): ending the episode; they must clear by the next reset",
                         self._error_streak.describe(), maestro.describe(maestro.MaestroError(flags)))
            if info is not None:
                info["board_errors_persist"] = True
            return True
        return bool(flags & maestro.MaestroError.SERIAL_TIMEOUT)  # the watchdog sent the servos home

    def _observation(self):
        if self.continuous_observation:
            return np.concatenate([self.joints, np.asarray(self.triggers, float)]).astype(np.float32)
        return int(encode_box(self.joints, self.triggers[0], self.triggers[1]))

    # -- gymnasium API -----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reconnect if needed, then move slowly to the neutral stance (module docstring)."""
        super().reset(seed=seed)
        deadline = time.monotonic() + self.reconnect_timeout
        attempts = 0
        while True:
            try:
                if not self.connected:
                    self._connect()
                    self.reconnects += 1
                self._move_to_stance()
                break
            except PersistentBoardError:
                self.emergency_stop()
                raise
            except HardwareError as exc:
                probed = bool(self._ports)  # the port opened, so something was sent and went unanswered
                self._disconnect()
                if time.monotonic() >= deadline:
                    raise LinkLostError(
                        f"no board on {self.port_url} after {self.reconnect_timeout:.1f} s ({exc}); check the "
                        "cable and power, or raise reconnect_timeout") from exc
                attempts += 1
                pause = self.reconnect_interval
                if probed and self.protocol == "maestro":  # let the board's watchdog fire meanwhile
                    pause = max(pause, WATCHDOG_MARGIN * self.board_serial_timeout)
                logger.log(logging.WARNING if attempts == 1 else logging.DEBUG,
                           "link to %s down (%s); retrying every %.2f s for up to %.1f s", self.port_url, exc,
                           pause, max(deadline - time.monotonic(), 0.0))
                time.sleep(min(pause, max(deadline - time.monotonic(), 0.0)))
            except BaseException:
                self.emergency_stop()
                raise
        self.triggers = (False, False)
        return self._observation(), {"reconnects": self.reconnects}

    def _move_to_stance(self) -> None:
        stance = self._stance()
        start = self.joints
        if self.board.supports_readback:
            self._retry(self.board.errors)  # flags from before the reset (a watchdog between episodes)
            pulses = self._retry(self.board.read_pulses)
            if np.all(pulses > 0):  # servos powered: ramp from where they are
                start = self.calibration.joints(pulses)
        for k in range(1, self.reset_steps + 1):
            self.board.set_pulses(self.calibration.pulses(start + (stance - start) * k / self.reset_steps))
            time.sleep(self.reset_duration / self.reset_steps)
        self.joints = self._read_joints(stance, self.reset_duration)
        settle_by = time.monotonic() + self.settle_timeout
        while np.max(np.abs(self.joints - stance)) > SETTLED_JOINT_ERROR and time.monotonic() < settle_by:
            time.sleep(0.005)  # the servos are still on their way (read-back boards only)
            self.joints = self._read_joints(stance, self.settle_timeout)
        if self.board.supports_readback:  # what the reset's own commands caused; clears the register
            self._board_errors(self._retry(self.board.errors), at_reset=True)
        if self.odometry is not None:
            self.odometry.discard()
        self._tick = time.monotonic()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"HexapodSerial action must be 0, 1, 2 or 3, got {action!r}")
        if not self.connected:
            return self._observation(), 0.0, False, True, {"link_lost": True}
        action = int(action)
        targets = reflex_targets(self.joints, action, self.params)
        pulses = self.calibration.pulses(targets)
        info: dict[str, Any] = {"link_lost": False, "overrun": False, "board_errors": 0,
                                "board_errors_persist": False, "odometry_fault": False, "board_restarted": False}
        joints_before = self.joints
        try:
            sent = time.monotonic()
            self.board.set_pulses(pulses)
            tick = self._tick + self.control_period
            remaining = tick - time.monotonic()
            if remaining > 0:
                time.sleep(remaining)
            elif self.control_period > 0:
                self.overruns += 1
                info["overrun"] = True
                logger.warning("control period overrun by %.1f ms (%d so far)", -1e3 * remaining, self.overruns)
                tick = time.monotonic()
            info["step_interval"] = tick - self._tick
            self._tick = tick
            flags = self._retry(self.board.errors)
            info["board_errors"] = int(flags)
            if flags & maestro.COMMAND_LOST_ERRORS:
                self.board.set_pulses(pulses)  # the board ignored a command: say it again
            truncated = self._board_errors(flags, info)
            self.joints = self._read_joints(targets, time.monotonic() - sent, None if flags else info)
            if info["board_restarted"]:
                forward, lateral = self._board_restarted()
                truncated = True
            else:
                forward, lateral = self._read_odometry(info)
        except PersistentBoardError:
            self.emergency_stop()
            raise
        except HardwareError as exc:
            self._link_lost(exc)
            info["link_lost"] = True
            return self._observation(), 0.0, False, True, info
        except BaseException:
            self.emergency_stop()
            raise
        if not info["odometry_fault"]:
            self._watch_mouse(joints_before, (forward, lateral))
        self.triggers = action_triggers(action)
        info.update(forward_mickeys=forward, lateral_mickeys=lateral)
        reward = hexapod_reward(forward, lateral, self.reward_scale, self.lateral_penalty)
        return self._observation(), float(reward), False, truncated, info

    def emergency_stop(self) -> None:
        """Send the servos home (and off with ``estop="off"``); never raises."""
        board = self.board
        if board is None:
            return
        try:
            board.go_home()
            if self.estop_mode == "off" and isinstance(board, MaestroBoard):
                board.servos_off()
        except Exception as exc:
            logger.warning("e-stop could not reach the board (%s); its serial timeout must act", exc)

    def close(self) -> None:
        self.emergency_stop()
        self._disconnect()
        estop_registry.unregister(self)
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
        super().close()

    def __del__(self) -> None:
        """Garbage collected while open (say, dropped after an exception): e-stop and close."""
        try:
            if getattr(self, "board", None) is not None or getattr(self, "_log_file", None) is not None:
                self.close()
        except Exception:  # during interpreter shutdown anything may already be gone
            pass

"""Odometry from a mouse dragged behind the robot: movement in mickeys since the last read.

Every source returns ``(forward, lateral)`` counts accumulated since its last :meth:`read`,
in the sensor's own frame converted to "+forward = mouse +Y (PS/2 up), +lateral = mouse +X
(right)", or NaN on an axis it cannot tell (:data:`UNKNOWN_MOTION`; the env counts that as a
fault). A mouse mounted another way is fixed with :func:`mounted`. Sources:

- :class:`PS2StreamMouse`: the legacy 3-byte PS/2 packet stream on a serial port (or URL);
- :class:`EvdevMouse`: a Linux input device (``/dev/input/eventN``) through python-evdev
  (optional extra ``sb3-traces[evdev]``, imported only when a device path is opened): a USB
  mouse, the paper's set-up (:func:`find_mice` lists the candidates);
- :class:`BoardCounterMouse`: counts the servo board itself reports, read with Maestro Get
  Position on two spare channels holding 14-bit wrapping counters (a board-side convention:
  the emulator implements it; a stock Maestro has no such counters, so a real one needs a
  script or a co-processor to provide them).
"""

from __future__ import annotations

import logging
from typing import Any

import serial

from sb3_traces.hardware import ps2
from sb3_traces.hardware.errors import LinkLostError

logger = logging.getLogger(__name__)

# Linux input ABI (linux/input-event-codes.h): stable, so no evdev import is needed to decode.
EV_SYN, SYN_REPORT, SYN_DROPPED = 0x00, 0x00, 0x03
EV_REL, REL_X, REL_Y = 0x02, 0x00, 0x01
COUNTER_MODULUS = 1 << 14  # Get Position replies carry 14 bits
#: What a source returns when it cannot tell this read's motion: the env counts it as a fault.
UNKNOWN_MOTION = (float("nan"), float("nan"))
#: The most bytes a PS/2 stream is read in one go: a mouse reporting at 200 Hz sends 600 bytes
#: a second, so this covers seven seconds between reads; more is a burst of noise, dropped unread
#: (decoding megabytes would hold up the step past the board's Serial timeout).
MAX_READ_BYTES = 4096


def find_mice() -> list[str]:
    """``"/dev/input/event5 (Logitech USB Optical Mouse)"`` for each readable input device that
    reports relative X and Y motion.

    :raises ImportError: python-evdev is not installed, naming the extra that brings it
    """
    try:
        import evdev
    except ImportError as error:
        raise ImportError(f"finding mice needs python-evdev ({error}): pip install 'sb3-traces[evdev]'") from error
    found = []
    for path in evdev.list_devices():
        try:
            device = evdev.InputDevice(path)
        except OSError:  # unplugged meanwhile, or not readable
            continue
        try:
            relative = device.capabilities().get(EV_REL, [])
            if REL_X in relative and REL_Y in relative:
                found.append(f"{path} ({device.name})")
        finally:
            device.close()
    return found


class PS2StreamMouse:
    """Mouse packets arriving on a serial port; :meth:`read` never blocks (reads what is there).

    :param port: an open pyserial port carrying the PS/2 packet stream
    """

    def __init__(self, port: Any, max_read_bytes: int = MAX_READ_BYTES):
        self.port = port
        self.decoder = ps2.PacketDecoder()
        self.max_read_bytes = int(max_read_bytes)
        self.bursts = 0
        self.discard()

    def discard(self) -> None:
        """Drop buffered motion (stale packets from before a reset or a reconnect)."""
        self._receive()
        self.decoder.reset()

    def _receive(self) -> bytes | None:
        """What is waiting; None (and the buffer dropped unread) when more is waiting than a
        mouse can send between two reads: a burst, whose motion is unknown."""
        try:
            waiting = self.port.in_waiting
            if waiting > self.max_read_bytes:
                self.port.reset_input_buffer()
                self.bursts += 1
                logger.warning("%d bytes waiting on the mouse stream, more than %d a mouse sends between two "
                               "reads: dropped unread, this step's motion is unknown (%d bursts so far)",
                               waiting, self.max_read_bytes, self.bursts)
                return None
            return self.port.read(waiting) if waiting else b""
        except (serial.SerialException, OSError) as exc:
            raise LinkLostError(f"mouse link lost: {exc}") from exc

    def read(self) -> tuple[float, float]:
        data = self._receive()
        if data is None:
            self.decoder.reset()
            return UNKNOWN_MOTION
        dx, dy = self.decoder.feed(data)
        return dy, dx


class EvdevMouse:
    """Relative motion events of a Linux input device, read without blocking.

    :param device: a path like ``"/dev/input/event3"`` (opened with python-evdev), or any object
        with evdev's ``read()`` (an iterable of events with ``type``, ``code``, ``value``; raising
        ``BlockingIOError`` when no event is pending) and ``close()``
    :param grab: take the device exclusively, so the robot's mouse does not move the desktop pointer

    When the kernel's event buffer overflows it sends ``SYN_DROPPED``; the events after it up to
    the next ``SYN_REPORT`` are an incomplete frame and are ignored, as the kernel's input
    documentation asks (``dropped`` counts them; that motion is lost).
    """

    def __init__(self, device: Any, *, grab: bool = False):
        if isinstance(device, str):
            try:
                import evdev  # optional dependency, imported lazily
            except ImportError as exc:
                raise ImportError("EvdevMouse needs python-evdev: pip install 'sb3-traces[evdev]'") from exc
            device = evdev.InputDevice(device)
            if grab:
                device.grab()
        self.device = device
        self.dropped = 0
        self._skipping = False  # inside the incomplete frame after a SYN_DROPPED
        self.discard()

    def _events(self):
        try:
            return list(self.device.read())
        except BlockingIOError:
            return []
        except OSError as exc:  # ENODEV when the mouse is unplugged
            raise LinkLostError(f"mouse device lost: {exc}") from exc

    def discard(self) -> None:
        self.read()

    def close(self) -> None:
        self.device.close()

    def read(self) -> tuple[int, int]:
        dx = dy = 0
        for event in self._events():
            if event.type == EV_SYN and event.code == SYN_DROPPED:
                self.dropped += 1
                self._skipping = True
                logger.warning("the mouse's event buffer overflowed (SYN_DROPPED, %d so far): motion lost", self.dropped)
            elif self._skipping:
                self._skipping = not (event.type == EV_SYN and event.code == SYN_REPORT)
            elif event.type == EV_REL and event.code == REL_X:
                dx += event.value
            elif event.type == EV_REL and event.code == REL_Y:
                dy += event.value
        return -dy, dx  # evdev's REL_Y grows towards the user (screen down)


class BoardCounterMouse:
    """Counts reported by the servo board on two channels (see the module docstring).

    :param board: a :class:`~sb3_traces.hardware.servo_board.MaestroBoard`
    :param forward_channel: channel whose "position" is the forward counter
    :param lateral_channel: channel whose "position" is the lateral counter
    """

    def __init__(self, board: Any, forward_channel: int = 22, lateral_channel: int = 23):
        self.board = board
        self.channels = (forward_channel, lateral_channel)
        self.discard()

    def discard(self) -> None:
        self._last = [self.board.get_position(c) for c in self.channels]

    def read(self) -> tuple[int, int]:
        now = [self.board.get_position(c) for c in self.channels]
        half = COUNTER_MODULUS // 2
        forward, lateral = (((n - o + half) % COUNTER_MODULUS) - half for n, o in zip(now, self._last))
        self._last = now
        return forward, lateral


class mounted:
    """Re-orient a source: ``mounted(source, forward="-y")`` for a mouse mounted backwards.

    :param forward: which mouse axis points along the robot's forward direction: ``"+y"``,
        ``"-y"``, ``"+x"`` or ``"-x"``; lateral is the other axis, right positive
    """

    _MAPS = {"+y": (1, 1, False), "-y": (-1, -1, False), "+x": (1, -1, True), "-x": (-1, 1, True)}

    def __init__(self, source: Any, forward: str = "+y"):
        if forward not in self._MAPS:
            raise ValueError(f"forward must be one of {sorted(self._MAPS)}, got {forward!r}")
        self.source = source
        self._sign_f, self._sign_l, self._swap = self._MAPS[forward]

    def discard(self) -> None:
        self.source.discard()

    def read(self) -> tuple[int, int]:
        forward, lateral = self.source.read()
        if self._swap:
            forward, lateral = lateral, forward
        return self._sign_f * forward, self._sign_l * lateral

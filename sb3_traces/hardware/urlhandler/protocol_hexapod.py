"""pyserial URL handler ``hexapod://NAME[/mouse]``: an in-process :class:`HexapodEmulator`.

Plug an emulator in under a name, then open it like any port::

    plug("bench", HexapodEmulator(seed=0))
    port = serial.serial_for_url("hexapod://bench", timeout=0.05)

It behaves as pyserial's native ports do (see ``serial/serialposix.py``): ``read(n)`` waits up to
``timeout`` and may return fewer bytes; opening a name with nothing plugged in, and reading or
writing after :func:`unplug`, raise ``serial.SerialException`` (a vanished USB adapter).
"""

from __future__ import annotations

import threading
import time
import urllib.parse

from serial.serialutil import PortNotOpenError, SerialBase, SerialException

from sb3_traces.hardware.emulator import HexapodEmulator

_plugged: dict[str, "_Socket"] = {}
_registry_lock = threading.Lock()


class _Socket:
    """One plugging-in of an emulator; unplugging kills every port opened on it."""

    def __init__(self, emulator: HexapodEmulator):
        self.emulator = emulator
        self.alive = True
        self.changed = threading.Condition()


def plug(name: str, emulator: HexapodEmulator) -> HexapodEmulator:
    """Make ``emulator`` reachable as ``hexapod://name`` (replacing whatever was there)."""
    with _registry_lock:
        old = _plugged.pop(name, None)
        _plugged[name] = _Socket(emulator)
    if old is not None:
        _kill(old)
    return emulator


def unplug(name: str) -> None:
    """Pull the cable: open ports on ``name`` fail from now on, and so does opening it."""
    with _registry_lock:
        socket = _plugged.pop(name, None)
    if socket is not None:
        _kill(socket)


def _kill(socket: _Socket) -> None:
    with socket.changed:
        socket.alive = False
        socket.changed.notify_all()


class Serial(SerialBase):
    """The port object ``serial.serial_for_url("hexapod://...")`` returns."""

    def __init__(self, *args, **kwargs):
        self._socket: _Socket | None = None
        self._mouse = False
        self._rx = bytearray()
        super().__init__(*args, **kwargs)

    def open(self) -> None:
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        parts = urllib.parse.urlsplit(self._port)
        if parts.scheme != "hexapod" or not parts.netloc or parts.path not in ("", "/", "/mouse"):
            raise SerialException(f"expected hexapod://NAME or hexapod://NAME/mouse, got {self._port!r}")
        with _registry_lock:
            socket = _plugged.get(parts.netloc)
        if socket is None:
            raise SerialException(
                f"could not open port {self._port}: no emulator plugged in as {parts.netloc!r} in this process; "
                f"plug one in first (sb3_traces.hardware.plug({parts.netloc!r}, HexapodEmulator())), or serve one "
                "on a pseudo-terminal (sb3-traces emulator --link /tmp/hexapod) and use that path as the port")
        self._socket, self._mouse, self._rx = socket, parts.path == "/mouse", bytearray()
        self.is_open = True

    def close(self) -> None:
        self.is_open = False
        self._socket = None

    def _reconfigure_port(self, *args, **kwargs) -> None:
        """Baud rate and framing have no meaning for an in-process device."""

    def _live(self) -> _Socket:
        if not self.is_open:
            raise PortNotOpenError()
        socket = self._socket
        if socket is None or not socket.alive:
            raise SerialException("device reports readiness to read but returned no data "
                                  "(device disconnected or multiple access on port?)")
        return socket

    def _pull(self, socket: _Socket) -> None:
        if self._mouse:
            self._rx += socket.emulator.mouse_bytes()
        else:
            self._rx += socket.emulator.late_output()  # replies the emulator was told to delay

    @property
    def board_serial_timeout(self) -> float:
        """The emulated board's Serial timeout in real seconds (0: off); a real port cannot tell."""
        emulator = self._live().emulator
        return emulator.serial_timeout / emulator.time_scale

    @property
    def in_waiting(self) -> int:
        self._pull(self._live())
        return len(self._rx)

    def read(self, size: int = 1) -> bytes:
        socket = self._live()
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        while len(self._rx) < size:  # pull only when short, so in_waiting bytes are exactly what read returns
            self._pull(socket)
            if len(self._rx) >= size:
                break
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                break
            with socket.changed:  # woken by unplug; the mouse and late replies are polled every 5 ms
                socket.changed.wait(0.005 if remaining is None else min(remaining, 0.005))
            self._live()
        data, self._rx = bytes(self._rx[:size]), self._rx[size:]
        return data

    def write(self, data) -> int:
        socket = self._live()
        data = bytes(data)
        if not self._mouse:
            self._rx += socket.emulator.receive(data)
        return len(data)

    def reset_input_buffer(self) -> None:
        self._live()
        self._rx.clear()

    def reset_output_buffer(self) -> None:
        self._live()

    @property
    def out_waiting(self) -> int:
        return 0

    def _update_rts_state(self) -> None:
        pass

    def _update_dtr_state(self) -> None:
        pass

    def _update_break_state(self) -> None:
        pass

    @property
    def cts(self) -> bool:
        return True

    @property
    def dsr(self) -> bool:
        return True

    @property
    def ri(self) -> bool:
        return False

    @property
    def cd(self) -> bool:
        return True

"""Serve the emulated hexapod on pseudo-terminals, for a real tty end to end.

::

    python -m sb3_traces.hardware.serve_pty --link /tmp/hexapod --mouse-link /tmp/hexapod-mouse

prints the board and mouse ttys, then the exact arguments for ``HexapodSerial-v0`` (as Python, as
``sb3-traces train`` and rl-zoo3 ``--env-kwargs``, and as a dict), then ``ready``, and serves until
killed. ``--link`` makes a
symlink that survives restarts: kill the server ("unplug") and start it again with the same link,
and the env's reconnect finds the new tty behind the same path. The board side never blocks: like
a real board's transmitter, bytes nobody reads are dropped.

``--physics`` serves the MuJoCo robot of ``HexapodPhysics-v0`` behind the same board and mouse
(:class:`~sb3_traces.hardware.physics_emulator.PhysicsEmulator`).

Fast mode: ``--time-scale 10`` runs the robot ten times faster than the wall clock, so the env's
``control_period``, ``reset_duration`` and ``settle_timeout`` shrink by the same factor (the
printed arguments do this): a 0.36 s robot step then takes 36 ms, and learning runs ten times
faster than on the robot, with the same bytes on the line.
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import os
import select
import signal
import sys
import threading
import tty
from typing import Any, Iterator, Sequence

from sb3_traces.hardware import maestro
from sb3_traces.hardware.calibration import Calibration
from sb3_traces.hardware.emulator import HexapodEmulator, warm_up
from sb3_traces.hardware.physics_emulator import PhysicsEmulator
from sb3_traces.hardware.serial_env import HexapodSerialEnv

POLL_S = 0.005  # the mouse stream is refreshed at least this often
#: The env's defaults that fast mode scales with the emulator's time.
SCALED_DEFAULTS = {name: inspect.signature(HexapodSerialEnv).parameters[name].default
                   for name in ("control_period", "reset_duration", "settle_timeout")}
#: The board Serial timeout the env assumes (real seconds): the emulator's default watchdog.
ENV_SERIAL_TIMEOUT = inspect.signature(HexapodSerialEnv).parameters["board_serial_timeout"].default


def env_kwargs(emulator: HexapodEmulator, board: str, mouse: str, calibration: str | None = None) -> dict[str, Any]:
    """The ``HexapodSerial-v0`` arguments that match ``emulator`` served on ``board`` and ``mouse``."""
    scale = emulator.time_scale
    kwargs: dict[str, Any] = {"port": board, "mouse": mouse}
    if calibration:
        kwargs["calibration"] = calibration
    if emulator.crc:
        kwargs["crc"] = True
    if emulator.detect_baud:
        kwargs["detect_baud"] = True  # its baud-rate byte starts a Pololu-protocol command to this device:
        if emulator.device_number != maestro.DEFAULT_DEVICE_NUMBER:
            kwargs["device_number"] = emulator.device_number
    if scale != 1.0:
        kwargs.update({name: round(value / scale, 6) for name, value in SCALED_DEFAULTS.items()})
    kwargs["board_serial_timeout"] = round(emulator.serial_timeout / scale, 6)  # the env counts real seconds
    return kwargs


def _announce(kwargs: dict[str, Any], board_path: str, mouse_path: str) -> None:
    python = ", ".join(f"{key}={value!r}" for key, value in kwargs.items())
    cli = " ".join(f"{key}={value}" if isinstance(value, str) else f"{key}={value!r}" for key, value in kwargs.items())
    zoo = " ".join(f"{key}:\"{value!r}\"" if isinstance(value, str) else f"{key}:{value!r}"
                   for key, value in kwargs.items())
    print(f"board {board_path}\nmouse {mouse_path}\n"
          f"python: gymnasium.make(\"sb3_traces:HexapodSerial-v0\", {python})\n"
          f"sb3-traces: sb3-traces train ctrace HexapodSerial-v0 --env-kwargs {cli}\n"
          f"rl-zoo3: python -m sb3_traces.zoo train --algo ctrace --env HexapodSerial-v0 --env-kwargs {zoo}\n"
          f"env_kwargs {kwargs!r}\nready", flush=True)


@contextlib.contextmanager
def _pty(link: str | None) -> Iterator[tuple[int, str]]:
    """A raw pseudo-terminal pair: yields (master fd, slave path); the slave stays open here so
    the master never sees EIO between two clients."""
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    path = os.ttyname(slave)
    if link:
        temporary = f"{link}.{os.getpid()}"
        os.symlink(path, temporary)
        os.replace(temporary, link)
    try:
        yield master, path
    finally:
        if link and os.path.islink(link) and os.readlink(link) == path:
            os.unlink(link)
        os.close(master)
        os.close(slave)


def _send(fd: int, data: bytes) -> None:
    if data:
        try:
            os.write(fd, data)
        except BlockingIOError:  # nobody reading: the bytes are lost, as on a real line
            pass


def serve(emulator: HexapodEmulator, board_link: str | None = None, mouse_link: str | None = None,
          calibration: str | None = None, stop: threading.Event | None = None) -> None:
    """Serve ``emulator`` until SIGTERM/SIGINT, or until ``stop`` is set (module docstring)."""
    warm_up()  # before the tty appears: a client may connect at once
    with _pty(board_link) as (board, board_path), _pty(mouse_link) as (mouse, mouse_path):
        kwargs = env_kwargs(emulator, board_link or board_path, mouse_link or mouse_path, calibration)
        _announce(kwargs, board_path, mouse_path)
        while stop is None or not stop.is_set():
            readable, _, _ = select.select([board], [], [], POLL_S)
            reply = b""
            if readable:
                try:
                    reply = emulator.receive(os.read(board, 4096))
                except BlockingIOError:
                    pass
            _send(mouse, emulator.mouse_bytes())  # motion first, so a reply finds it already sent
            _send(board, emulator.late_output() + reply)  # late replies are the older bytes


def _stop(signum: int, frame) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a second signal must not interrupt the clean-up
    raise SystemExit(0)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     epilog="It prints the HexapodSerial-v0 arguments to use, then 'ready'.")
    parser.add_argument("--link", help="symlink to the board tty (stable across restarts)")
    parser.add_argument("--mouse-link", help="symlink to the PS/2 mouse tty")
    parser.add_argument("--calibration", help="calibration JSON (default: Calibration.default())")
    parser.add_argument("--crc", action="store_true", help="require CRC-7 on every command")
    parser.add_argument("--device-number", type=int, default=12, help="Pololu-protocol device number")
    parser.add_argument("--detect-baud", action="store_true", help='serial mode "UART, detect baud rate"')
    parser.add_argument("--serial-timeout", type=float, default=None,
                        help="the board's watchdog, emulated seconds without a valid command (0: off); default: "
                             f"the {ENV_SERIAL_TIMEOUT:g} s of real time HexapodSerial-v0 assumes "
                             "(board_serial_timeout), i.e. that times --time-scale")
    parser.add_argument("--home", choices=("off", "neutral"), default="off", help="channels' home setting")
    parser.add_argument("--no-counters", action="store_true",
                        help="a stock board: no mouse counters on channels 22 and 23 (only the PS/2 mouse tty)")
    parser.add_argument("--seed", type=int, default=None,
                        help="seed of the emulated robot's noise (default: fresh entropy, a new robot every run)")
    parser.add_argument("--noise-scale", type=float, default=1.0,
                        help="multiplies the simulator's servo, slip and mouse noise (0: a deterministic robot)")
    parser.add_argument("--time-scale", type=float, default=1.0,
                        help="emulated seconds per real second (fast mode: 10 runs the robot ten times faster; "
                             "the printed env arguments shrink control_period to match)")
    parser.add_argument("--physics", action="store_true",
                        help="serve the MuJoCo robot (HexapodPhysics-v0's) instead of the kinematic simulator")
    args = parser.parse_args(argv)
    calibration = Calibration.load(args.calibration) if args.calibration else None
    emulator_class = PhysicsEmulator if args.physics else HexapodEmulator
    emulator = emulator_class(calibration, crc=args.crc, device_number=args.device_number,
                               detect_baud=args.detect_baud,
                               serial_timeout=(ENV_SERIAL_TIMEOUT * args.time_scale if args.serial_timeout is None
                                               else args.serial_timeout), home=args.home, seed=args.seed,
                               noise_scale=args.noise_scale, time_scale=args.time_scale,
                               counter_channels=None if args.no_counters else (22, 23))
    signal.signal(signal.SIGTERM, _stop)
    try:
        serve(emulator, args.link, args.mouse_link, args.calibration)
    except (KeyboardInterrupt, SystemExit):
        pass
    sys.stdout.flush()


if __name__ == "__main__":
    main()

"""The hexapod on real hardware: servo-board protocols, calibration, mouse odometry, the serial
env ``HexapodSerial-v0`` and a device emulator (docs/experiments.md, the hexapod domain).

Importing this package registers ``HexapodSerial-v0`` (``nondeterministic=True``: a real robot
never repeats itself; the same 1000-step TimeLimit as ``Hexapod-v0``) and adds the
``hexapod://`` pyserial URL handler. On a robot (a Pololu Maestro on USB, a USB mouse dragged
behind it, the board's Serial timeout set to 1 s)::

    from sb3_traces import CTrace
    from sb3_traces.hardware import Calibration
    Calibration.default().save("hexapod.json")   # then measure and edit each servo's limits
    with gymnasium.make("HexapodSerial-v0", port="/dev/ttyACM0", calibration="hexapod.json",
                        mouse="evdev:/dev/input/event5", traffic_log="traffic.log") as env:
        CTrace(env, gamma=0.9, temperature=2.0).learn(5000)

``sb3_traces.hardware.odometry.find_mice()`` lists the mice evdev can read. Without a robot,
``sb3-traces emulator --link /tmp/hexapod`` serves the emulated board on a pseudo-terminal and
prints the env arguments to use; or, inside one Python process, plug an emulator in under a name
and open it as ``hexapod://NAME``::

    from sb3_traces.hardware import HexapodEmulator, plug
    # a robot ten times faster than real time, its Serial timeout 1 s of real time
    plug("bench", HexapodEmulator(time_scale=10.0, serial_timeout=10.0))
    env = gymnasium.make("HexapodSerial-v0", port="hexapod://bench", mouse="hexapod://bench/mouse",
                         control_period=0.036, reset_duration=0.2, settle_timeout=0.3)

A saved model is code (loading one unpickles it, as in SB3): drive a robot only with models you
trust. Modules: :mod:`.maestro` and :mod:`.mini_ssc` (bytes), :mod:`.servo_board` (drivers),
:mod:`.calibration`, :mod:`.ps2` and :mod:`.odometry` (the mouse), :mod:`.health` (plausibility
of what they report), :mod:`.serial_env`, :mod:`.estop`, :mod:`.traffic_log`, :mod:`.emulator`,
:mod:`.urlhandler`, :mod:`.serve_pty`.
"""

import serial

from sb3_traces.lazy_exports import lazy_exports
from sb3_traces.envs import time_limits
from sb3_traces.envs.registration import register_env

_HANDLERS = "sb3_traces.hardware.urlhandler"
if _HANDLERS not in serial.protocol_handler_packages:
    serial.protocol_handler_packages.append(_HANDLERS)

register_env(
    "HexapodSerial-v0",
    entry_point="sb3_traces.hardware.serial_env:HexapodSerialEnv",
    nondeterministic=True,
    max_episode_steps=time_limits.HEXAPOD,  # as Hexapod-v0: a continuing task, truncated for reporting
)

__all__ = [
    "BoardCounterMouse", "Calibration", "EvdevMouse", "GarbageReplyError", "HardwareError",
    "HexapodEmulator", "HexapodSerialEnv", "LinkLostError", "MaestroBoard", "MiniSSCBoard",
    "PS2StreamMouse", "PersistentBoardError", "ResponseTimeoutError", "ServoCalibration", "find_mice",
    "mounted", "plug", "unplug",
]

# imported when first used: registering the env above loads neither the drivers nor numba
__getattr__, __dir__ = lazy_exports(__name__, {
    "Calibration": "sb3_traces.hardware.calibration",
    "ServoCalibration": "sb3_traces.hardware.calibration",
    "HexapodEmulator": "sb3_traces.hardware.emulator",
    "GarbageReplyError": "sb3_traces.hardware.errors",
    "HardwareError": "sb3_traces.hardware.errors",
    "LinkLostError": "sb3_traces.hardware.errors",
    "PersistentBoardError": "sb3_traces.hardware.errors",
    "ResponseTimeoutError": "sb3_traces.hardware.errors",
    "BoardCounterMouse": "sb3_traces.hardware.odometry",
    "EvdevMouse": "sb3_traces.hardware.odometry",
    "PS2StreamMouse": "sb3_traces.hardware.odometry",
    "find_mice": "sb3_traces.hardware.odometry",
    "mounted": "sb3_traces.hardware.odometry",
    "HexapodSerialEnv": "sb3_traces.hardware.serial_env",
    "MaestroBoard": "sb3_traces.hardware.servo_board",
    "MiniSSCBoard": "sb3_traces.hardware.servo_board",
    "plug": "sb3_traces.hardware.urlhandler.protocol_hexapod",
    "unplug": "sb3_traces.hardware.urlhandler.protocol_hexapod",
})

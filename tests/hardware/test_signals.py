"""SIGTERM and SIGHUP, like Ctrl-C, send an open robot home, then end the process as the signal
does; the handlers before the env's are back once it closes."""

import json
import os
import select
import signal
import subprocess
import sys
import time

import gymnasium as gym
import pytest

from sb3_traces.hardware import estop, maestro
from sb3_traces.hardware.emulator import HexapodEmulator
from tests.hardware.emulated import FAST
from tests.hardware.pty_thread import served

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pseudo-terminals as used here are Linux's")
#: The robot's process: open the env on the served board, walk, say so, and keep walking.
WALKER = """
import json, signal, sys
import gymnasium as gym
# a test runner started under nohup passes SIGHUP on ignored, which the env rightly keeps ignored
signal.signal(signal.SIGHUP, signal.SIG_DFL)
import sb3_traces.hardware
env = gym.make("HexapodSerial-v0", **json.loads(sys.argv[1]))
env.reset(seed=0)
env.step(1)
print("walking", flush=True)
while True:
    env.step(2)
"""
START_TIMEOUT_S = 120.0  # importing torch and SB3 in a fresh interpreter


def _wait_for_line(process, text):
    deadline, output = time.monotonic() + START_TIMEOUT_S, b""
    while time.monotonic() < deadline and process.poll() is None:
        if select.select([process.stdout], [], [], 0.5)[0]:
            output += os.read(process.stdout.fileno(), 4096)
            if text.encode() in output:
                return
    pytest.fail(f"the walker never printed {text!r} (exit {process.poll()}): {output!r}")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_a_terminating_signal_sends_the_servos_home_then_ends_the_process(tmp_path, signum):
    emulator = HexapodEmulator(seed=0, time_scale=36.0, serial_timeout=1e6)
    with served(emulator, tmp_path) as (board, _):
        kwargs = {**FAST, "port": board}
        process = subprocess.Popen([sys.executable, "-c", WALKER, json.dumps(kwargs)], stdout=subprocess.PIPE,
                                   env={**os.environ, "PYTHONPATH": os.getcwd()})
        try:
            _wait_for_line(process, "walking")
            assert emulator.command_counts[maestro.GO_HOME] == 0 and emulator.targets.any()
            process.send_signal(signum)
            assert process.wait(30) == -signum  # ended by the signal itself, as without the env
        finally:
            if process.poll() is None:
                process.kill()
            process.wait(10)
            process.stdout.close()
        time.sleep(0.05)  # the serving thread hands the last bytes to the emulator
        assert emulator.command_counts[maestro.GO_HOME] >= 1
        assert not emulator.targets.any()  # home is "off" on this board: no pulses


@pytest.mark.usefixtures("no_env_open")
def test_the_previous_handlers_are_back_after_close(make_env):
    def mine(signum, frame):
        pass

    before = {signum: signal.getsignal(signum) for signum in estop.STOP_SIGNALS}
    signal.signal(signal.SIGTERM, mine)
    signal.signal(signal.SIGHUP, signal.SIG_DFL)  # not ignored, even if the runner was started under nohup
    try:
        env, _, _ = make_env()
        env.reset(seed=0)
        assert signal.getsignal(signal.SIGTERM) is not mine and signal.getsignal(signal.SIGHUP) is not signal.SIG_DFL
        env.close()
        assert signal.getsignal(signal.SIGTERM) is mine
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_DFL
        assert signal.getsignal(signal.SIGINT) is before[signal.SIGINT]
    finally:
        signal.signal(signal.SIGTERM, before[signal.SIGTERM])
        signal.signal(signal.SIGHUP, before[signal.SIGHUP])


@pytest.mark.usefixtures("no_env_open")
def test_a_callable_previous_handler_runs_after_the_e_stop(make_env):
    calls = []
    before = signal.signal(signal.SIGTERM, lambda signum, frame: calls.append(signum))
    try:
        env, emu, _ = make_env()
        env.reset(seed=0)
        env.step(1)
        assert emu.targets.any()
        signal.raise_signal(signal.SIGTERM)
        assert not emu.targets.any() and calls == [signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, before)


def test_the_emulator_defaults_to_the_watchdog_the_env_assumes(monkeypatch):
    from sb3_traces.hardware import serve_pty

    emulators = []
    monkeypatch.setattr(serve_pty, "serve", lambda emulator, *args, **kwargs: emulators.append(emulator))
    before = signal.getsignal(signal.SIGTERM)
    try:
        serve_pty.main(["--time-scale", "10"])
        serve_pty.main(["--serial-timeout", "0"])
    finally:
        signal.signal(signal.SIGTERM, before)  # main() installs the server's own
    assert serve_pty.ENV_SERIAL_TIMEOUT == 1.0
    assert [e.serial_timeout for e in emulators] == [10.0, 0.0]  # emulated seconds: 1 s of real time
    assert serve_pty.env_kwargs(emulators[0], "b", "m")["board_serial_timeout"] == 1.0


def test_a_board_reporting_its_watchdog_off_warns_once(make_env):
    env, _, _ = make_env({"serial_timeout": 0.0})
    with pytest.warns(RuntimeWarning, match="Serial timeout off") as record:
        env.reset(seed=0)
        env.unwrapped._disconnect()
        env.reset()  # a reconnect does not warn again
    assert len([w for w in record if "Serial timeout off" in str(w.message)]) == 1


@pytest.mark.usefixtures("no_env_open")
def test_an_ignored_signal_stays_ignored(make_env):
    """A process that ignores SIGINT (a background job, a test runner's worker) keeps ignoring it."""
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        env, _, _ = make_env()
        env.reset(seed=0)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        assert signal.getsignal(signal.SIGTERM) is estop._on_signal
    finally:
        signal.signal(signal.SIGINT, before)

"""Fixtures: an emulator plugged in as ``hexapod://<unique name>``, an env on one, a hand-driven clock."""

import gc
import itertools
import signal

import gymnasium as gym
import pytest
import serial

import sb3_traces.hardware  # noqa: F401  (adds the hexapod:// URL handler)
from sb3_traces.hardware import estop
from sb3_traces.hardware.emulator import HexapodEmulator
from sb3_traces.hardware.urlhandler.protocol_hexapod import plug, unplug
from tests.hardware.emulated import FAST

_names = itertools.count()
WATCHDOG_NEVER_FIRES_S = 1e6  # emulated seconds


class ManualClock:
    """A clock that moves only when the test says so (exact, wall-clock free emulator tests)."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


@pytest.fixture
def clock():
    return ManualClock()


@pytest.fixture
def bench(request):
    """Factory: ``bench(**emulator_kwargs) -> (url, emulator)``; everything unplugged afterwards."""
    names = []

    def make(**kwargs):
        name = f"bench{next(_names)}"
        names.append(name)
        # the watchdog on (the env warns about a board without one), too long to fire in a test
        kwargs.setdefault("serial_timeout", WATCHDOG_NEVER_FIRES_S)
        return f"hexapod://{name}", plug(name, HexapodEmulator(**kwargs))

    yield make
    for name in names:
        unplug(name)


@pytest.fixture
def open_port():
    ports = []

    def make(url, timeout=0.02):
        port = serial.serial_for_url(url, timeout=timeout)
        ports.append(port)
        return port

    yield make
    for port in ports:
        port.close()


@pytest.fixture
def make_env(bench):
    """Factory: ``make_env(emulator_kwargs, **env_kwargs) -> (env, emulator, name)`` (FAST settings,
    an emulated robot 36 times faster than real time); every env closed afterwards."""
    envs = []

    def make(emulator_kwargs=None, **kwargs):
        url, emu = bench(**{"seed": 0, "time_scale": 36.0, **(emulator_kwargs or {})})
        env = gym.make("HexapodSerial-v0", port=url, **{**FAST, **kwargs})
        envs.append(env)
        return env, emu, url.split("//")[1]

    yield make
    for env in envs:
        env.close()


@pytest.fixture
def no_env_open():
    """Start with no serial env tracked: an env another test left open would keep the handlers
    installed, and these tests watch them come and go."""
    gc.collect()
    for env in list(estop._live):
        estop.unregister(env)
    yield


@pytest.fixture
def interactive_ctrl_c(no_env_open):
    """SIGINT as an interactive Python has it (raise KeyboardInterrupt), whatever the test runner set:
    pytest-xdist's workers ignore it, and an env respects an ignored signal."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)

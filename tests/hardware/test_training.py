"""C-Trace learns on HexapodSerial-v0: in-process emulator, a pulled cable mid-training, a real pty."""

import ast
import os
import select
import subprocess
import sys
import threading
import time

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback

from sb3_traces import CTrace
from sb3_traces.hardware.urlhandler.protocol_hexapod import plug, unplug

FAST = dict(control_period=0.002, reset_duration=0.0, reset_steps=2, reconnect_timeout=5.0,
            reconnect_interval=0.02, reply_timeout=0.05, read_timeout=0.01,
            board_serial_timeout=0.0, mouse="board")


class PullCable(BaseCallback):
    """Unplug the emulator at step ``at`` and plug it back ``after`` seconds later."""

    def __init__(self, name, emulator, at, after=0.1):
        super().__init__()
        self.name, self.emulator, self.at, self.after = name, emulator, at, after
        self.timer = None
        self.link_lost_seen = 0

    def _on_step(self):
        self.link_lost_seen += sum(bool(info.get("link_lost")) for info in self.locals["infos"])
        if self.num_timesteps == self.at:
            unplug(self.name)
            self.timer = threading.Timer(self.after, plug, (self.name, self.emulator))
            self.timer.start()
        return True


class RewardTally(BaseCallback):
    """Sum of |reward| the learner was given."""

    moved = 0.0

    def _on_step(self):
        self.moved += float(np.abs(self.locals["rewards"]).sum())
        return True


def test_ctrace_keeps_training_through_a_pulled_cable(bench):
    url, emu = bench(seed=0, time_scale=36.0)
    name = url.split("//")[1]
    env = gym.make("HexapodSerial-v0", port=url, **FAST)
    try:
        model = CTrace(env, seed=0, temperature=1.0)
        callback = PullCable(name, emu, at=60)
        model.learn(200, callback=callback)
        callback.timer.join()
        assert model.num_timesteps == 200
        assert callback.link_lost_seen == 1  # exactly one truncated step
        assert env.unwrapped.reconnects == 2  # the first connect, then one reconnect
        assert model.q_table.shape == (1024, 4) and np.isfinite(model.q_table).all()
        assert np.abs(model.q_table).sum() > 0  # it learnt something from the mouse
        model.learn(20, reset_num_timesteps=False)  # and carries on
        assert model.num_timesteps == 220
    finally:
        env.close()


# --- a real pseudo-terminal, the emulator in its own process ------------------------------------
START_TIMEOUT_S = 120.0  # importing torch and loading numba's cache; a cold cache compiles


def _start_server(directory, environment=None, extra_arguments=()):
    command = [sys.executable, "-m", "sb3_traces.hardware.serve_pty", "--link", str(directory / "board"),
               "--mouse-link", str(directory / "mouse"), "--time-scale", "36", "--seed", "0", *extra_arguments]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, env=environment)
    deadline = time.monotonic() + START_TIMEOUT_S
    output = b""
    while time.monotonic() < deadline:  # raw fd reads: a buffered readline would hide lines from select
        ready, _, _ = select.select([process.stdout], [], [], 0.5)
        if ready:
            chunk = os.read(process.stdout.fileno(), 4096)
            if not chunk:
                break
            output += chunk
            if b"ready\n" in output:
                process.printed = output.decode().splitlines()
                return process
    lines = output.decode(errors="replace").splitlines()
    process.kill()
    process.wait(5)
    pytest.fail(f"serve_pty did not become ready within {START_TIMEOUT_S} s; it printed {lines}")


@pytest.fixture
def pty_server(tmp_path):
    """Start ``python -m sb3_traces.hardware.serve_pty``; always killed at the end."""
    processes = []

    def start(environment=None):
        processes.append(_start_server(tmp_path, environment))
        return processes[-1]

    yield tmp_path, start
    for process in processes:
        if process.poll() is None:
            process.kill()
        process.wait(10)
        process.stdout.close()


def _printed_env_kwargs(server):
    """The ``env_kwargs {...}`` line the server prints at start-up, as a dict."""
    (line,) = [line for line in server.printed if line.startswith("env_kwargs ")]
    return ast.literal_eval(line[len("env_kwargs "):])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pseudo-terminals as used here are Linux's")
def test_ctrace_learns_over_a_real_pty_with_the_arguments_the_emulator_prints(pty_server):
    directory, start = pty_server
    server = start()
    assert os.path.realpath(directory / "board").startswith("/dev/pts/")
    kwargs = _printed_env_kwargs(server)
    assert kwargs == {"port": str(directory / "board"), "mouse": str(directory / "mouse"),
                      "control_period": 0.01, "reset_duration": round(2.0 / 36, 6),
                      "settle_timeout": round(3.0 / 36, 6), "board_serial_timeout": 1.0}
    assert any(line.startswith('python: gymnasium.make("sb3_traces:HexapodSerial-v0", port=') for line in server.printed)
    env = gym.make("HexapodSerial-v0", **kwargs)  # exactly as printed
    try:
        tally = RewardTally()
        model = CTrace(env, seed=0, exploration="boltzmann", temperature=1.0).learn(150, callback=tally)
        assert model.num_timesteps == 150 and np.isfinite(model.q_table).all()
        assert env.unwrapped.reconnects == 1
        assert tally.moved > 0  # the PS/2 stream over the tty produced rewards
    finally:
        env.close()
    server.terminate()  # SIGTERM: the server removes its links
    server.wait(10)
    assert not os.path.lexists(directory / "board") and not os.path.lexists(directory / "mouse")


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pseudo-terminals as used here are Linux's")
def test_killing_the_pty_server_truncates_and_a_restart_reconnects(pty_server):
    directory, start = pty_server
    first = start()
    env = gym.make("HexapodSerial-v0", port=str(directory / "board"),
                   **{**FAST, "mouse": str(directory / "mouse"), "reconnect_timeout": START_TIMEOUT_S})
    try:
        env.reset(seed=0)
        env.step(1)
        first.kill()
        first.wait(10)
        obs, reward, terminated, truncated, info = env.step(2)
        assert truncated and info["link_lost"]
        restarter = threading.Thread(target=start)
        restarter.start()
        obs, info = env.reset()
        restarter.join()
        assert info["reconnects"] == 2
        assert not env.step(0)[3]
    finally:
        env.close()


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pseudo-terminals as used here are Linux's")
def test_a_cold_emulator_restart_fits_in_the_default_reconnect_timeout(pty_server, capsys):
    """Unplug by killing the server, restart it with an empty compile cache (its slowest start:
    importing the package, then compiling the emulator), and reconnect with the env's defaults."""
    directory, start = pty_server
    first = start()
    env = gym.make("HexapodSerial-v0", **_printed_env_kwargs(first))  # the default reconnect_timeout
    try:
        env.reset(seed=0)
        env.step(1)
        first.kill()
        first.wait(10)
        assert env.step(2)[-1]["link_lost"]
        cold = {**os.environ, "NUMBA_CACHE_DIR": str(directory / "empty-cache")}
        restarted = []
        restarter = threading.Thread(target=lambda: restarted.append(start(cold)))
        began = time.monotonic()
        restarter.start()
        obs, info = env.reset()
        waited = time.monotonic() - began
        restarter.join()
        assert info["reconnects"] == 2 and restarted
        with capsys.disabled():
            print(f"\ncold emulator restart: reconnected after {waited:.1f} s "
                  f"(reconnect_timeout {env.unwrapped.reconnect_timeout:.0f} s)")
        assert not env.step(0)[3]
    finally:
        env.close()

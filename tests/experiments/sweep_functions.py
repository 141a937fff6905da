"""Trivial run functions for the sweep-runner tests (module-level, so workers can import them)."""

from __future__ import annotations

import os
import time
from pathlib import Path


def square_run(key: dict) -> dict:
    """Known answer: seed squared, plus the worker's pid; sleeps ``settings["sleep"]`` seconds."""
    time.sleep(key["settings"].get("sleep", 0.0))
    return {"square": key["seed"] ** 2, "pid": os.getpid()}


def failing_run(key: dict) -> dict:
    """Fails on seed 3, answers otherwise."""
    if key["seed"] == 3:
        raise ArithmeticError("seed 3 is unlucky")
    return {"square": key["seed"] ** 2}


def _wait_for(path: Path, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > deadline:
            raise TimeoutError(f"{path} never appeared")
        time.sleep(0.01)


def handshake_run(key: dict) -> dict:
    """Seed 1 fails once seed 0 is under way; seed 0 finishes a second after seed 1 has failed
    (marker files in ``settings["dir"]``); every other seed answers at once."""
    folder, seed = Path(key["settings"]["dir"]), key["seed"]
    if seed == 0:
        (folder / "0-started").touch()
        _wait_for(folder / "1-failed")
        time.sleep(1.0)  # the sweep has seen the failure by now
    elif seed == 1:
        _wait_for(folder / "0-started")
        (folder / "1-failed").touch()
        raise ArithmeticError("seed 1 is unlucky")
    return {"square": seed**2}


def counted_run(key: dict) -> dict:
    """Appends a line to ``settings["log"]`` each time it runs (in-process runs: max_workers=1)."""
    with open(key["settings"]["log"], "a") as log:
        log.write(f"{key['seed']}\n")
    return {"square": key["seed"] ** 2}


def pid_then_sleep_run(key: dict) -> dict:
    """Writes its worker's pid to ``settings["dir"]/<seed>.pid``, then sleeps a minute."""
    (Path(key["settings"]["dir"]) / f"{key['seed']}.pid").write_text(str(os.getpid()))
    time.sleep(60.0)
    return {"square": key["seed"] ** 2}

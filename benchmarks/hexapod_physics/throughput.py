"""Env steps per second of ``HexapodPhysics-v0`` against ``Hexapod-v0``, in the same process.

Random actions, continuing, one core; each env warmed up first (compiled functions loaded, MuJoCo
model built) and timed over the same number of steps. Writes ``throughput.md``::

    python -m benchmarks.hexapod_physics.throughput [--steps 2000] [--out DIR]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import sb3_traces  # noqa: F401  (registers the envs)
from benchmarks.common.experiment_cli import RESULTS_ROOT

ENV_IDS = ("Hexapod-v0", "HexapodPhysics-v0")
WARM_UP_STEPS = 50


def steps_per_second(env_id: str, steps: int, seed: int = 0) -> float:
    """Env steps per second of ``env_id`` under random actions (process CPU time, so other
    processes on a shared machine do not count against it)."""
    env = gym.make(env_id, max_episode_steps=-1)
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).integers(4, size=WARM_UP_STEPS + steps)
    for action in actions[:WARM_UP_STEPS]:
        env.step(int(action))
    start = time.process_time()
    for action in actions[WARM_UP_STEPS:]:
        env.step(int(action))
    return steps / (time.process_time() - start)


def measure(steps: int) -> dict[str, float]:
    rates = {env_id: steps_per_second(env_id, steps) for env_id in ENV_IDS}
    rates["ratio"] = rates["HexapodPhysics-v0"] / rates["Hexapod-v0"]
    rates["seconds_per_20000"] = 20_000 / rates["HexapodPhysics-v0"]
    return rates


def rate_sentence(rates: dict[str, float]) -> str:
    """The physics robot's rate as a ratio to ``Hexapod-v0``'s, and a 20,000-step run's CPU cost."""
    return (f"`HexapodPhysics-v0` runs at {rates['ratio']:.4f} of `Hexapod-v0`'s rate (1 / {1 / rates['ratio']:,.0f}); "
            f"a 20,000-step run takes {rates['seconds_per_20000']:.0f} s of CPU on one core.")


def write(rates: dict[str, float], steps: int, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "throughput.md"
    path.write_text(
        "# Env throughput: `HexapodPhysics-v0` against `Hexapod-v0`\n\n"
        f"Random actions, {steps:,} timed steps each after {WARM_UP_STEPS} warm-up steps, one process, CPU time "
        f"(`python -m benchmarks.hexapod_physics.throughput`; {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores shared with other work).\n\n"
        "| env | steps / s |\n|---|---|\n"
        f"| `Hexapod-v0` | {rates['Hexapod-v0']:,.0f} |\n"
        f"| `HexapodPhysics-v0` | {rates['HexapodPhysics-v0']:,.0f} |\n\n"
        f"{rate_sentence(rates)}\n")
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.hexapod_physics.throughput",
                                     description="Env steps per second of HexapodPhysics-v0 against Hexapod-v0.")
    parser.add_argument("--steps", type=int, default=2_000)
    parser.add_argument("--out", type=Path, default=RESULTS_ROOT / "hexapod_physics")
    args = parser.parse_args(argv)
    print(write(measure(args.steps), args.steps, args.out).read_text())


if __name__ == "__main__":
    main()

"""The physics hexapod's fixed references: the gait, its reverse, standing, time-step convergence.

- **The gait** (``envs.hexapod_gait``) through ``HexapodPhysics-v0``'s reflexes.
- **The reversed gait.** With the reflexes no action sequence walks backward (a tripod's feet on
  the floor only ever swing back), so the reverse is played one layer down, on the robot itself:
  the gait's commanded tripod positions over one cycle (they repeat every six steps) sent as
  targets in reverse order, so planted feet swing forward and lifted ones back. It checks the
  model (contacts, mouse signs), not the controller.
- **Standing**: "trigger neither" after its first stroke.
- **Time-step convergence**: the gait's score at the model's time step and at half of it.

``python -m benchmarks.hexapod_physics.references`` writes ``references.md``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any, Callable

import numpy as np

from benchmarks.common.experiment_cli import RESULTS_ROOT
from sb3_traces.envs.hexapod_gait import alternating_tripod_gait
from sb3_traces.envs.hexapod_physics.constants import PARAMETERS
from sb3_traces.envs.hexapod_physics.env import HexapodPhysicsEnv

TRIGGER_NEITHER = 3
#: steps before a reference is scored (the first strokes from the neutral stance)
WARM_UP = 12


def forward_per_100(policy: Callable[[Any], int], steps: int, seed: int, skip: int = WARM_UP,
                    **env_kwargs: Any) -> float:
    """Forward mickeys per 100 steps of ``policy(observation)`` over ``steps`` steps after ``skip``."""
    env = HexapodPhysicsEnv(**env_kwargs)
    obs, _ = env.reset(seed=seed)
    total = 0
    for t in range(skip + steps):
        obs, _, _, _, info = env.step(policy(obs))
        total += info["forward_mickeys"] if t >= skip else 0
    return 100.0 * total / steps


def gait_cycle(seed: int, max_period: int = 12, **env_kwargs: Any) -> np.ndarray:
    """The gait's commanded tripod positions after each step of one cycle, ``(period, 4)``."""
    env = HexapodPhysicsEnv(**env_kwargs)
    obs, _ = env.reset(seed=seed)
    commanded = []
    for _ in range(WARM_UP + 2 * max_period):
        obs, *_ = env.step(alternating_tripod_gait(obs))
        commanded.append(env.joints.copy())
    history = np.array(commanded)
    for period in range(1, max_period + 1):
        if np.array_equal(history[-period:], history[-2 * period:-period]):
            return history[-period:]
    raise RuntimeError(f"the gait's commanded positions did not repeat within {max_period} steps")


def reversed_gait_forward(steps: int, seed: int, **env_kwargs: Any) -> float:
    """Forward mickeys per 100 steps of the reversed gait (module docstring), after ``WARM_UP``."""
    cycle = gait_cycle(seed, **env_kwargs)[::-1]
    env = HexapodPhysicsEnv(**env_kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    total = 0
    for t in range(WARM_UP + steps):
        result = env.robot.step(cycle[t % len(cycle)], rng)
        total += result.forward_mickeys if t >= WARM_UP else 0
    return 100.0 * total / steps


def servo_lag(steps: int, seed: int, **env_kwargs: Any) -> dict[str, float]:
    """How far the servos are from their commands when the controller samples (end of each step),
    under random actions: mean and 95th percentile of ``|angle - command|`` in degrees."""
    env = HexapodPhysicsEnv(**env_kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    lags = []
    for _ in range(steps):
        env.step(int(rng.integers(4)))
        robot = env.robot
        lags.append(np.degrees(np.abs(robot.joint_angles - robot.commanded[robot.command_index] * robot.command_scale)))
    lag = np.array(lags)
    return {"alpha_mean": float(lag[:, 0::2].mean()), "alpha_p95": float(np.percentile(lag[:, 0::2], 95)),
            "beta_mean": float(lag[:, 1::2].mean()), "beta_p95": float(np.percentile(lag[:, 1::2], 95))}


def gait_references(steps: int, seeds) -> dict[str, Any]:
    """Per seed: the gait, the reversed gait, standing, and the gait at half the time step."""
    half = {"params": {"timestep": PARAMETERS["timestep"][0] / 2}}
    rows = {"gait": [], "reversed": [], "neither": [], "gait_half_timestep": []}
    for seed in seeds:
        rows["gait"].append(forward_per_100(alternating_tripod_gait, steps, seed))
        rows["reversed"].append(reversed_gait_forward(steps, seed))
        rows["neither"].append(forward_per_100(lambda obs: TRIGGER_NEITHER, steps, seed))
        rows["gait_half_timestep"].append(forward_per_100(alternating_tripod_gait, steps, seed, **half))
    summary = {name: float(np.mean(values)) for name, values in rows.items()}
    summary["timestep_change"] = abs(summary["gait_half_timestep"] - summary["gait"]) / abs(summary["gait"])
    return {"per_seed": rows, "mean": summary, "steps": steps, "timestep": PARAMETERS["timestep"][0],
            "servo_lag": servo_lag(steps, seed=0)}


def write(result: dict[str, Any], out: Path) -> Path:
    """``references.md`` (and ``references.json``) in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "references.json").write_text(json.dumps(result, indent=1) + "\n")
    mean, rows, lag = result["mean"], result["per_seed"], result["servo_lag"]
    seeds = len(rows["gait"])
    text = (
        "# The physics hexapod's fixed references\n\n"
        f"Forward mickeys per 100 steps over {result['steps']:,} steps after {WARM_UP} warm-up steps, mean over "
        f"seeds 0-{seeds - 1} (`python -m benchmarks.hexapod_physics.references`).\n\n"
        "| reference | forward mickeys / 100 steps | per seed |\n|---|---|---|\n"
        + "".join(f"| {label} | {mean[name]:,.0f} | {', '.join(f'{v:,.0f}' for v in rows[name])} |\n"
                  for name, label in (("gait", "the alternating-tripod gait"),
                                      ("reversed", "the reversed gait (robot level)"),
                                      ("neither", '"trigger neither"'),
                                      ("gait_half_timestep", f"the gait at half the time step "
                                                             f"({result['timestep'] / 2:g} s)")))
        + f"\nHalving the physics time step ({result['timestep']:g} s) changes the gait's score by "
          f"{100 * mean['timestep_change']:.2f} %.\n\n"
          "Servo lag when the controller samples (the end of each step, random actions, seed 0): "
          f"alpha {lag['alpha_mean']:.2f} degrees on average (95th percentile {lag['alpha_p95']:.1f}), beta "
          f"{lag['beta_mean']:.2f} ({lag['beta_p95']:.1f}); a box's alpha range is 12.5 degrees wide, its beta "
          "range 7.5.\n")
    path = out / "references.md"
    path.write_text(text)
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.hexapod_physics.references",
                                     description="The physics hexapod's gait, reversed gait, standing and "
                                                 "time-step convergence.")
    parser.add_argument("--steps", type=int, default=1_000)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--out", type=Path, default=RESULTS_ROOT / "hexapod_physics")
    args = parser.parse_args(argv)
    print(write(gait_references(args.steps, range(args.seeds)), args.out).read_text())


if __name__ == "__main__":
    main()

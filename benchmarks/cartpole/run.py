"""Experiment 1, the noisy pole-and-cart: one compiled learning run per key, the sweep in rounds of
seeds, then the report (the protocol: :mod:`benchmarks.cartpole.protocol`)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from benchmarks.cartpole.deep import run_deep_cartpole
from benchmarks.cartpole.protocol import (
    CRITERION,
    DEEP_DOMAIN,
    RESTARTS,
    ROBUSTNESS_SEED,
    SCALES,
    choose,
    deep_keys,
    primary_keys,
    tuning_keys,
    variant_keys,
    with_continuations,
)
from benchmarks.cartpole.report import write_report
from benchmarks.common.experiment_cli import SweepOptions


def run_tabular(key: dict[str, Any]) -> dict[str, Any]:
    """One compiled learning run to the criterion (or a cap), then the frozen robustness test; the
    result includes the run's CPU seconds (``cpu_s``: the machine is shared, so wall time overstates)."""
    from sb3_traces.runner import cartpole_robustness, run_cartpole

    start = time.process_time()
    s = key["settings"]
    env = dict(s["env"])
    start_state = env.pop("start_state")
    run = run_cartpole(
        key["algorithm"], key["seed"], **env, start_state=start_state, criterion=CRITERION,
        max_trials=s["max_trials"], max_total_steps=s["max_steps"], **s["hyper"],
    )
    robustness = 0
    if not run.censored:
        robustness = cartpole_robustness(
            run, key["algorithm"], ROBUSTNESS_SEED + key["seed"], **env, restarts=RESTARTS, criterion=CRITERION,
        )
    return {"trials_to_criterion": run.trials_to_criterion, "censored": run.censored, "stopped_by": run.stopped_by,
            "trials": run.trials, "steps": run.steps, "robustness": robustness,
            "cpu_s": round(time.process_time() - start, 3)}


def run_cartpole_key(key: dict[str, Any]) -> dict[str, Any]:
    """The sweep's run function: tabular keys to the compiled runner, deep ones to SB3."""
    if key["domain"] == DEEP_DOMAIN:
        return run_deep_cartpole(key, CRITERION, RESTARTS)
    return run_tabular(key)


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """Every run of the experiment at ``scale`` (tuning, primary grid, variants, SB3 baselines), then
    the report; returns every record (the tuning runs included)."""
    out.mkdir(parents=True, exist_ok=True)
    config = SCALES[scale]
    tuning = options.run(run_cartpole_key, tuning_keys(config), out / "tuning.jsonl", "cart-pole tuning runs")
    chosen, _ = choose(tuning)
    primary_grid = primary_keys(config, chosen)
    variant_grid = variant_keys(config, chosen)
    # in rounds of seeds (config["rounds"]: the primary grid up to p seeds, then the variants up to v),
    # so that a sweep stopped early has every cell with its first seeds
    for primary_seeds, variant_seeds in config["rounds"]:
        for grid, seeds, path, what in ((primary_grid, primary_seeds, "results.jsonl", "runs"),
                                        (variant_grid, variant_seeds, "variants.jsonl", "variants")):
            options.run(run_cartpole_key, [k for k in grid if k["seed"] < seeds], out / path,
                        f"cart-pole {what}, seeds 0-{seeds - 1}")
    primary = options.run(run_cartpole_key, primary_grid, out / "results.jsonl", "cart-pole runs")
    variants = options.run(run_cartpole_key, variant_grid, out / "variants.jsonl", "cart-pole variants")
    primary, variants = with_continuations(config, primary, variants, lambda name, keys: options.run(
        run_cartpole_key, keys, out / name, f"cart-pole {name.split('.')[0]} continued"))
    deep = options.run(run_cartpole_key, deep_keys(config), out / "deep_results.jsonl", "cart-pole SB3 baselines")
    write_report(scale, out, tuning, primary, variants, deep)
    return [*tuning, *primary, *variants, *deep]

"""Experiment 3 on the MuJoCo hexapod: every run of the protocol (``protocol``), resumable.

Stages, each appending to its JSONL file as runs finish (``sb3_traces.sweep``), in the order they
run: ``markov.jsonl`` (the history dependence of three robots' boxes) and ``markov_diagnostic.jsonl``
(the same measure on a labelled diagnostic variant: no speed limit on the board), ``tuning.jsonl``
(the grid on the tuning seeds), the rule, ``references.jsonl`` (the gait, the gait under each
chosen cell's exploration, random actions), ``grid.jsonl`` (each learner at its chosen cell on the
reported seeds), ``best_box.json`` and the best box policy's runs (in ``references.jsonl``),
``deep_baselines.jsonl`` (SB3's PPO and DQN); then ``report.md`` and the figures. The learners'
stages run seed by seed, both learners side by side, so a sweep stopped part-way has whole seeds::

    python -m benchmarks.hexapod_physics --scale quick     # a check of the pipeline, minutes
    nice -n 10 python -m benchmarks.hexapod_physics --scale paper --workers 2
"""

from __future__ import annotations

import json
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common.experiment_cli import SweepOptions, experiment_main
from benchmarks.hexapod.run import run_deep, run_learner
from benchmarks.hexapod.run import run_reference as run_kinematic_reference
from benchmarks.hexapod.analysis import LEARNERS
from benchmarks.hexapod.best_box import find_best_box_policy
from benchmarks.hexapod.gait_values import MODEL_DATA_EPSILON, box_model, gait_values, policy_q_values
from benchmarks.hexapod.markov import hexapod_dependence
from benchmarks.hexapod_physics.protocol import (
    DEEP_ENV_ID,
    ENV_ID,
    DIAGNOSTIC_ENVS,
    MARKOV_ENVS,
    MARKOV_REWARD_UNITS,
    MODEL_SEED,
    SCALES,
    grid_settings,
    learner_settings,
)
from benchmarks.hexapod.rollouts import (
    GAIT_TABLE,
    boltzmann_policy,
    epsilon_policy,
    per_window,
    policy_from_string,
    random_policy,
    roll_out,
)
from benchmarks.hexapod.rule import per_learner_rule, setting_of, shared_rule, tuning_scores
from sb3_traces.sweep import make_grid
from sb3_traces.sweep.grid import canonical_json

PHYSICS = {"env_id": ENV_ID}


# --------------------------------------------------------------------------- the gait's values
@lru_cache(maxsize=None)
def _model_data(model_steps: int, seed: int, env_json: str):
    env_kwargs = json.loads(env_json)
    return box_model([roll_out(epsilon_policy(GAIT_TABLE, MODEL_DATA_EPSILON), model_steps, seed, env_kwargs=env_kwargs),
                      roll_out(random_policy, model_steps, seed + 1, env_kwargs=env_kwargs)])


def env_gait_values(gamma: float, model_steps: int, env_kwargs: dict[str, Any]) -> np.ndarray:
    """``Q^gait`` at ``gamma`` in the box model of the env ``env_kwargs`` (``hexapod_gait_values``'s
    method and data: the gait with a quarter of its actions random, and random actions)."""
    if env_kwargs.get("env_id") == "Hexapod-v0":  # the kinematic robot: its own cached values
        return gait_values(gamma, model_steps, MODEL_SEED, tuple(sorted(env_kwargs.get("params", {}).items())))
    rewards, transitions, _ = _model_data(model_steps, MODEL_SEED, canonical_json(env_kwargs))
    return policy_q_values(rewards, transitions, GAIT_TABLE, gamma)


# --------------------------------------------------------------------------- one run
def run_reference(name: str, seed: int, settings: dict[str, Any]) -> dict[str, Any]:
    """A policy that does not learn (``benchmarks.hexapod.run_reference`` on this robot; the gait
    under exploration takes this robot's own values), on-line forward mickeys per 100 steps."""
    if name != "gait_boltzmann":
        return run_kinematic_reference(name, seed, settings)
    q = env_gait_values(settings["gamma"], settings["model_steps"], settings["env"])
    trajectory = roll_out(boltzmann_policy(q, settings["temperature"]), settings["steps"], seed,
                          env_kwargs=settings["env"])
    curve = per_window(trajectory.forward, settings["steps"])
    return {"curve": curve.tolist(), "online_mean": float(curve.mean())}


def run_markov(key: dict[str, Any]) -> dict[str, Any]:
    """The report's history-dependence measure (``hexapod_markov``) of one env and behaviour."""
    settings, seed = key["settings"], key["seed"]
    env_kwargs = {**MARKOV_ENVS, **DIAGNOSTIC_ENVS}[settings["env_label"]]
    if settings["behaviour"] == "random":
        policy = random_policy
    else:
        q = env_gait_values(settings["gamma"], settings["model_steps"], env_kwargs)
        temperature = settings["relative_temperature"] * MARKOV_REWARD_UNITS[settings["env_label"]]
        policy = boltzmann_policy(q, temperature)
    trajectory = roll_out(policy, settings["steps"], 500 + seed, env_kwargs=env_kwargs)
    return hexapod_dependence(trajectory, settings["gamma"], seed)


def run_physics(key: dict[str, Any]) -> dict[str, Any]:
    """One run of the experiment: a learner, a reference, an SB3 baseline or a measurement."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    name, seed, settings = key["algorithm"], key["seed"], key["settings"]
    if name == "markov":
        return run_markov(key)
    if name in LEARNERS:
        return run_learner(name, seed, settings)
    if name in ("dqn", "ppo", "a2c"):  # SB3 on the Box twin, the registered 1,000-step limit as on Hexapod-v0
        return run_deep(name, seed, settings, DEEP_ENV_ID)
    return run_reference(name, seed, settings)


# --------------------------------------------------------------------------- the stages' keys
def choose_rules(tuning: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-learner and shared cells from the tuning runs (``hexapod_rule``)."""
    scores = tuning_scores(tuning, lambda record: record["result"]["online_mean"])
    shared, worst = shared_rule(scores)
    return {"scores": scores, "per_learner": per_learner_rule(scores), "shared": shared, "shared_worst": worst}


def chosen_cells(rules: dict[str, Any]) -> list[tuple[float, float, float]]:
    """The per-learner cells (q_init multiple, T, gamma), each once, C-Trace's first."""
    return list(dict.fromkeys(rules["per_learner"][name] for name in LEARNERS))


def seed_major(keys: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``keys`` run seed by seed, the learners side by side in each cell (a sweep stopped part-way
    leaves whole seeds of both learners, not all of one learner and none of the other)."""
    cells = {canonical_json(k["settings"]): i for i, k in enumerate(keys)}
    return sorted(keys, key=lambda k: (k["seed"], cells[canonical_json(k["settings"])], LEARNERS.index(k["algorithm"])))


def tuning_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    """Both learners in every cell of the grid on the tuning seeds, seed by seed."""
    return seed_major(make_grid(list(LEARNERS), [ENV_ID], config["tuning_seeds"],
                                grid_settings(config, config["tuning_steps"], (config["tuning_steps"],))))


def grid_keys(config: dict[str, Any], rules: dict[str, Any]) -> list[dict[str, Any]]:
    """Each learner at its own chosen cell, reported seeds, seed by seed."""
    keys = []
    for name in LEARNERS:
        multiple, temperature, gamma = rules["per_learner"][name]
        keys += make_grid([name], [ENV_ID], config["seeds"], [learner_settings(
            multiple, temperature, gamma, config["steps"], config["checkpoints"])])
    return sorted(keys, key=lambda k: (k["seed"], LEARNERS.index(k["algorithm"])))


def reference_keys(config: dict[str, Any], rules: dict[str, Any]) -> list[dict[str, Any]]:
    """The gait, random actions, and the gait under each chosen cell's (T, gamma)."""
    steps, seeds = config["reference_steps"], config["reference_seeds"]
    plain = {"steps": steps, "protocol": "continuing", "env": PHYSICS}
    keys = make_grid(["gait", "random"], [ENV_ID], seeds, [plain])
    pairs = dict.fromkeys((t, g) for _, t, g in chosen_cells(rules))
    matched = [{**plain, "temperature": float(t), "gamma": float(g), "model_steps": config["model_steps"],
                "model_seed": MODEL_SEED} for t, g in pairs]
    return keys + make_grid(["gait_boltzmann"], [ENV_ID], seeds, matched)


def markov_keys(config: dict[str, Any], envs=MARKOV_ENVS) -> list[dict[str, Any]]:
    """Random actions and the gait under exploration, on each of the three robots (or ``envs``)."""
    behaviours = [{"behaviour": "random", "gamma": 0.9},
                  {"behaviour": "gait_boltzmann", "gamma": 0.9,
                   "relative_temperature": config["markov_relative_temperature"]}]
    settings = [{**b, "env_label": label, "steps": config["markov_steps"], "model_steps": config["model_steps"]}
                for label in envs for b in behaviours]
    return make_grid(["markov"], ["hexapods"], [0], settings)


def deep_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    return make_grid(list(config["deep"]), [DEEP_ENV_ID], config["deep_seeds"], [{"steps": config["deep_steps"]}])


def best_greedy_tables(grid: list[dict[str, Any]], count: int = 2) -> list[np.ndarray]:
    """The greedy tables of the runs whose last greedy checkpoint walked fastest."""
    ranked = sorted(grid, key=lambda r: -r["result"]["greedy"][-1])[:count]
    return [policy_from_string(r["result"]["greedy_policy"]) for r in ranked]


# --------------------------------------------------------------------------- the experiment
def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """Every stage (module docstring), each resumed from its file; then the report."""
    from benchmarks.hexapod_physics.report import write_report

    out.mkdir(parents=True, exist_ok=True)
    config = SCALES[scale]
    markov = options.run(run_physics, markov_keys(config), out / "markov.jsonl", "history dependence of the boxes")
    markov += options.run(run_physics, markov_keys(config, DIAGNOSTIC_ENVS), out / "markov_diagnostic.jsonl",
                          "history dependence without the board's speed limit (a diagnostic)")
    tuning = options.run(run_physics, tuning_keys(config), out / "tuning.jsonl", "physics hexapod tuning")
    rules = choose_rules(tuning)
    references = options.run(run_physics, reference_keys(config, rules), out / "references.jsonl",
                             "physics hexapod references")
    grid = options.run(run_physics, grid_keys(config, rules), out / "grid.jsonl", "physics hexapod reported runs")
    best = None
    if grid or options.report_only:
        best_path = out / "best_box.json"
        if grid and not options.report_only:
            best = find_best_box_policy(best_path, [GAIT_TABLE, *best_greedy_tables(grid)], config["hill_climb"],
                                        PHYSICS)
        elif best_path.exists():
            best = json.loads(best_path.read_text())
    if best is not None:
        references += options.run(run_physics, make_grid(["best_box"], [ENV_ID], config["reference_seeds"],
                                                         [{"steps": config["reference_steps"], "protocol": "continuing",
                                                           "env": PHYSICS, "policy": best["policy"]}]),
                                  out / "references.jsonl", "physics hexapod best box policy")
    deep = options.run(run_physics, deep_keys(config), out / "deep_baselines.jsonl", "physics hexapod SB3 baselines")
    write_report({"tuning": tuning, "grid": grid, "references": references, "markov": markov, "deep": deep},
                 rules, best, config, scale, out)
    return tuning + grid + references + markov + deep


def main(argv: list[str] | None = None) -> None:
    experiment_main("hexapod_physics", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])

"""Experiment 3: the simulated hexapod learning to walk (docs/experiments.md, domain 3).

C-Trace against 1-step Q-learning on ``Hexapod-v0`` (1,024 boxes), run as the paper's robot
walked: continuing, without resets (the registered 1,000-step TimeLimit removed; the truncated
protocol is kept as a labelled variant). Metric: nett forward mickeys per 100 steps, on-line
during training (exploration included, the paper's figure 5), and the greedy policy's at
checkpoints (1,000 steps without exploration or learning).

The paper gives no initial Q, temperature or gamma: ``hexapod_rule`` picks them for both learners
by one rule on tuning seeds 100+ from a grid (q_init as a multiple of the gait's discounted value,
T, gamma), and the same grid on the reported seeds 0-9 is the sensitivity study. References: the
deterministic gait, the gait under the learners' exploration (``hexapod_gait_values``), random
actions and the best box policy found (``hexapod_best_box``); "comparable to the gait" is the
threshold of ``hexapod_criteria``; ``hexapod_markov`` measures how non-Markov the boxes are.
SB3's DQN, PPO and A2C on ``HexapodContinuous-v0`` are kept from their committed runs (truncated
protocol, same budget and seeds: unaffected by the tabular tie rule).

Writes ``references.jsonl``, ``tuning.jsonl``, ``grid.jsonl``, ``variants.jsonl``,
``best_box.json``, ``markov.jsonl``, ``deep_baselines.jsonl``, ``report.md`` and figures::

    python -m benchmarks.hexapod --scale quick     # 2,000 steps, a 2 x 2 grid, seeds 0-1
    python -m benchmarks.hexapod --scale paper     # 20,000 steps, the full grid, seeds 0-9
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from benchmarks.deep_baselines import DEEP_ALGOS, make_deep_model
from benchmarks.experiment_cli import SweepOptions, experiment_main
from benchmarks.hexapod_analysis import LEARNERS
from benchmarks.hexapod_best_box import find_best_box_policy
from benchmarks.hexapod_gait_values import gait_values
from benchmarks.hexapod_markov import markov_keys, run_markov
from benchmarks.hexapod_rollouts import (
    ENV_ID,
    GAIT_TABLE,
    WINDOW,
    ForwardMickeys,
    boltzmann_policy,
    make_env,
    per_window,
    policy_from_string,
    policy_string,
    random_policy,
    roll_out,
    table_policy,
)
from benchmarks.hexapod_rule import per_learner_rule, q_init_for, setting_of, shared_rule, tuning_scores
from sb3_traces.common.learn_loop import ACTIONS, NON_POLICY, UPDATES
from sb3_traces.envs.hexapod.constants import LOADED_SERVOS
from sb3_traces.registry import ALGOS
from sb3_traces.sweep import make_grid
from sb3_traces.sweep.grid import canonical_json

DEEP_ENV_ID = "HexapodContinuous-v0"
EVAL_STEPS = 1_000
LEARNING_RATE = 0.5
#: reference lines: the deterministic gait, the gait under Boltzmann exploration over its own
#: values, random actions, the best box policy found
REFERENCES = ("gait", "gait_boltzmann", "random", "best_box")
#: the old protocol's settings (q_init 0, gamma 0.9, each learner's T from the earlier rule)
OLD_SETTINGS = {"ctrace": (0.0, 30.0, 0.9), "qlearning": (0.0, 3.0, 0.9)}
#: simulator variants run at the rule's settings (labelled; never tuned): env options of gym.make
SIMULATOR_VARIANTS = {"loaded servos": {"params": LOADED_SERVOS}}
MODEL_SEED = 7  # seed of the data behind the gait's values
SCALES = {
    "quick": {"steps": 2_000, "seeds": range(2), "tuning_seeds": range(100, 101),
              "q_multiples": (0.0, 1.0), "temperatures": (10.0, 30.0), "gammas": (0.9,),
              "checkpoints": (1_000, 2_000), "model_steps": 5_000, "figure_steps": 2_000,
              "deep": ("dqn", "ppo"), "deep_seeds": range(2), "deep_steps": 2_000,
              "markov_steps": 5_000, "markov_seeds": range(1),
              "variant_grid": {"q_multiples": (0.0, 1.0), "temperatures": (10.0,), "gammas": (0.9,)},
              "hill_climb": {"seeds": (0,), "steps": 600, "passes": 1, "boxes": 4}},
    "paper": {"steps": 20_000, "seeds": range(10), "tuning_seeds": range(100, 105),
              "q_multiples": (0.0, 0.5, 1.0, 2.0), "temperatures": (3.0, 10.0, 30.0, 100.0),
              "gammas": (0.9, 0.95, 0.99),
              "checkpoints": (*range(1_000, 10_001, 1_000), 12_500, 15_000, 17_500, 20_000),
              "model_steps": 100_000, "figure_steps": 10_000,
              "deep": DEEP_ALGOS, "deep_seeds": range(10), "deep_steps": 20_000,
              "markov_steps": 200_000, "markov_seeds": range(3),
              "variant_grid": {"q_multiples": (0.0, 0.5, 1.0, 2.0), "temperatures": (3.0, 10.0, 30.0, 100.0),
                               "gammas": (0.9, 0.95)},
              "hill_climb": {"seeds": (0, 1, 2), "steps": 3_000, "passes": 2, "boxes": 60}},
}


# --------------------------------------------------------------------------- one run
class GreedyCheckpoints(BaseCallback):
    """At each checkpoint step, runs the greedy policy of the table for ``EVAL_STEPS`` steps (a
    separate env, no learning) and keeps its forward mickeys per 100 steps."""

    def __init__(self, checkpoints: list[int], seed: int, env_kwargs: dict[str, Any]) -> None:
        super().__init__()
        self.checkpoints, self.seed, self.env_kwargs = list(checkpoints), seed, env_kwargs
        self.values: list[float] = []

    def _on_step(self) -> bool:
        if len(self.values) < len(self.checkpoints) and self.num_timesteps == self.checkpoints[len(self.values)]:
            greedy = np.argmax(self.model.q_table, axis=1)  # the first largest, as predict(deterministic=True)
            seed = 1_000_000 + 1_000 * self.seed + len(self.values)
            trajectory = roll_out(table_policy(greedy), EVAL_STEPS, seed, env_kwargs=self.env_kwargs)
            self.values.append(float(per_window(trajectory.forward, EVAL_STEPS).mean()))
        return True


def learner_settings(multiple: float, temperature: float, gamma: float, steps: int, checkpoints,
                     protocol: str = "continuing", env: dict[str, Any] | None = None) -> dict[str, Any]:
    """A learner run's settings: every exploration setting explicit, q_init included."""
    return {"steps": steps, "protocol": protocol, "env": env or {}, "q_init_multiple": float(multiple),
            "checkpoints": [int(c) for c in checkpoints],
            "hyper": {"learning_rate": LEARNING_RATE, "gamma": float(gamma), "temperature": float(temperature),
                      "q_init": q_init_for(multiple, gamma)}}


def run_learner(name: str, seed: int, settings: dict[str, Any]) -> dict[str, Any]:
    """Train C-Trace or QL; on-line curve, greedy checkpoints, share of non-policy actions."""
    steps = settings["steps"]
    env = ForwardMickeys(make_env(settings["protocol"], **settings["env"]))
    model = ALGOS[name](env, seed=seed, exploration="boltzmann", **settings["hyper"])
    checkpoints = GreedyCheckpoints(settings["checkpoints"], seed, settings["env"])
    model.learn(total_timesteps=steps, callback=checkpoints)
    curve = per_window(env.counts, steps)
    stats = model._stats  # counters since the last log dump: none in these runs
    return {
        "curve": curve.tolist(),
        "online_mean": float(curve.mean()),
        "greedy": checkpoints.values,
        "non_policy_share": float(stats[NON_POLICY] / max(stats[ACTIONS], 1)),
        "updates": int(stats[UPDATES]),
        "boxes_visited": len(env.boxes),
        "greedy_policy": policy_string(np.argmax(model.q_table, axis=1)),
    }


def reference_settings(steps: int, protocol: str = "continuing", env: dict[str, Any] | None = None,
                       **extra: Any) -> dict[str, Any]:
    return {"steps": steps, "protocol": protocol, "env": env or {}, **extra}


def run_reference(name: str, seed: int, settings: dict[str, Any]) -> dict[str, Any]:
    """Roll out a reference policy (no learning): on-line forward mickeys per 100 steps."""
    if name == "gait":
        policy = table_policy(GAIT_TABLE)
    elif name == "random":
        policy = random_policy
    elif name == "best_box":
        policy = table_policy(policy_from_string(settings["policy"]))
    elif name == "gait_boltzmann":
        q = gait_values(settings["gamma"], settings["model_steps"], settings["model_seed"],
                        tuple(sorted(settings["env"].get("params", {}).items())))
        policy = boltzmann_policy(q, settings["temperature"])
    else:
        raise ValueError(f"no hexapod reference named {name!r}; choose from {REFERENCES}")
    steps = settings["steps"]
    trajectory = roll_out(policy, steps, seed, settings["protocol"], settings["env"])
    curve = per_window(trajectory.forward, steps)
    return {"curve": curve.tolist(), "online_mean": float(curve.mean())}


def run_deep(name: str, seed: int, settings: dict[str, Any], env_id: str = DEEP_ENV_ID) -> dict[str, Any]:
    """SB3 baseline on the continuous observation ``env_id`` (truncated protocol, as committed)."""
    steps = settings["steps"]
    env = ForwardMickeys(gym.make(env_id))
    model = make_deep_model(name, env, seed, steps)
    model.learn(total_timesteps=steps)
    curve = per_window(env.counts, steps)
    evaluation = ForwardMickeys(gym.make(env_id))
    observation, _ = evaluation.reset(seed=10_000 + seed)
    for _ in range(EVAL_STEPS):
        action = int(np.asarray(model.predict(observation, deterministic=True)[0]).item())
        observation, _, terminated, truncated, _ = evaluation.step(action)
        if terminated or truncated:
            observation, _ = evaluation.reset()
    return {"curve": curve.tolist(), "online_mean": float(curve.mean()),
            "greedy_eval": float(per_window(evaluation.counts, EVAL_STEPS).mean())}


def run_hexapod(key: dict[str, Any]) -> dict[str, Any]:
    """One run of the experiment (a learner, a reference or an SB3 baseline)."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    name, seed, settings = key["algorithm"], key["seed"], key["settings"]
    if name in LEARNERS:
        return run_learner(name, seed, settings)
    if name in DEEP_ALGOS:
        return run_deep(name, seed, settings)
    return run_reference(name, seed, settings)


# --------------------------------------------------------------------------- the grids
def grid_settings(config: dict[str, Any], checkpoints, env: dict[str, Any] | None = None,
                  axes: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """Learner settings of every (q_init multiple, T, gamma) cell of ``axes`` (default: the grid's)."""
    axes = axes or config
    return [learner_settings(m, t, g, config["steps"], checkpoints, env=env)
            for m in axes["q_multiples"] for t in axes["temperatures"] for g in axes["gammas"]]


def grid_keys(config: dict[str, Any], seeds, checkpoints) -> list[dict[str, Any]]:
    """Both learners in every cell of the (q_init multiple, T, gamma) grid."""
    return make_grid(list(LEARNERS), [ENV_ID], seeds, grid_settings(config, checkpoints))


def reference_keys(config: dict[str, Any], temperature_gammas=None, env: dict[str, Any] | None = None,
                   gait_truncated: bool = True) -> list[dict[str, Any]]:
    """The gait (continuing, and truncated), random actions, and the gait under each (T, gamma) of
    the grid (or of ``temperature_gammas``), on the simulator variant ``env``."""
    steps, seeds = config["steps"], config["seeds"]
    gait = [reference_settings(steps, env=env)] + ([reference_settings(steps, "truncated", env)] if gait_truncated else [])
    keys = make_grid(["gait"], [ENV_ID], seeds, gait)
    keys += make_grid(["random"], [ENV_ID], seeds, [reference_settings(steps, env=env)])
    pairs = temperature_gammas or [(t, g) for t in config["temperatures"] for g in config["gammas"]]
    matched = [reference_settings(steps, env=env, temperature=float(t), gamma=float(g), model_steps=config["model_steps"],
                                  model_seed=MODEL_SEED) for t, g in pairs]
    return keys + make_grid(["gait_boltzmann"], [ENV_ID], seeds, matched)


def variant_keys(config: dict[str, Any], rules: dict[str, Any]) -> list[dict[str, Any]]:
    """Learner runs beside the grid: the truncated protocol at each learner's rule setting, the
    shared one and the old one; each simulator variant at the rule and shared settings and over
    the smaller ``variant_grid`` (its sensitivity)."""
    keys = []
    for name in LEARNERS:
        truncated = [rules["per_learner"][name], rules["shared"], OLD_SETTINGS[name]]
        for setting in dict.fromkeys(truncated):
            keys += make_grid([name], [ENV_ID], config["seeds"],
                              [learner_settings(*setting, config["steps"], config["checkpoints"], "truncated")])
        for env in SIMULATOR_VARIANTS.values():
            chosen = [learner_settings(*setting, config["steps"], config["checkpoints"], env=env)
                      for setting in (rules["per_learner"][name], rules["shared"])]
            settings = chosen + grid_settings(config, config["checkpoints"], env, config["variant_grid"])
            keys += make_grid([name], [ENV_ID], config["seeds"], list({canonical_json(s): s for s in settings}.values()))
    return keys


def variant_reference_keys(config: dict[str, Any], rules: dict[str, Any]) -> list[dict[str, Any]]:
    """The references on each simulator variant, at the (T, gamma) its learners run with."""
    axes = config["variant_grid"]
    pairs = list(dict.fromkeys([*((t, g) for _, t, g in [*rules["per_learner"].values(), rules["shared"]]),
                                *((t, g) for t in axes["temperatures"] for g in axes["gammas"])]))
    return [key for env in SIMULATOR_VARIANTS.values()
            for key in reference_keys(config, pairs, env, gait_truncated=False)]


def deep_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    """The SB3 baselines' keys as committed (resumed from ``deep_baselines.jsonl``)."""
    return [key for name in config["deep"]
            for key in make_grid([name], [ENV_ID], config["deep_seeds"], [{"steps": config["deep_steps"], "hyper": {}}])]


def online_score(record: dict[str, Any]) -> float:
    """The rule's score: mean on-line forward mickeys per 100 steps over the whole run."""
    return record["result"]["online_mean"]


def choose_rules(tuning: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-learner and shared settings from the tuning runs (``hexapod_rule``)."""
    scores = tuning_scores(tuning, online_score)
    shared, worst = shared_rule(scores)
    return {"scores": scores, "per_learner": per_learner_rule(scores), "shared": shared, "shared_worst": worst}


# --------------------------------------------------------------------------- the experiment
def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """References, tuning, the reported grid, variants, the best box policy, the non-Markov
    measurement; then the report. Every stage resumes from its file."""
    from benchmarks.hexapod_report import write_report

    out.mkdir(parents=True, exist_ok=True)
    config = SCALES[scale]
    references = options.run(run_hexapod, reference_keys(config), out / "references.jsonl", "hexapod references")
    tuning = options.run(run_hexapod, grid_keys(config, config["tuning_seeds"], (config["steps"],)),
                         out / "tuning.jsonl", "hexapod tuning")
    rules = choose_rules(tuning)
    grid = options.run(run_hexapod, grid_keys(config, config["seeds"], config["checkpoints"]), out / "grid.jsonl",
                       "hexapod grid")
    variants = options.run(run_hexapod, variant_keys(config, rules), out / "variants.jsonl", "hexapod variants")
    references += options.run(run_hexapod, variant_reference_keys(config, rules), out / "references.jsonl",
                              "hexapod references on the simulator variants")
    best = find_best_box_policy(out / "best_box.json", [GAIT_TABLE, *best_greedy_tables(grid)], config["hill_climb"])
    references += options.run(run_hexapod, make_grid(["best_box"], [ENV_ID], config["seeds"],
                                                     [reference_settings(config["steps"], policy=best["policy"])]),
                              out / "references.jsonl", "hexapod best box policy")
    markov = options.run(run_markov, markov_keys(config, rules), out / "markov.jsonl", "hexapod non-Markov measure")
    deep = options.run(run_hexapod, deep_keys(config), out / "deep_baselines.jsonl", "hexapod SB3 baselines")
    records = references + tuning + grid + variants + markov + deep
    write_report(records, rules, best, scale, out)
    return records


def best_greedy_tables(grid: list[dict[str, Any]], count: int = 2) -> list[np.ndarray]:
    """The greedy tables of the runs whose last greedy checkpoint walked fastest (starts for the
    best-box search)."""
    ranked = sorted(grid, key=lambda r: -r["result"]["greedy"][-1])[:count]
    return [policy_from_string(r["result"]["greedy_policy"]) for r in ranked]


def main(argv: list[str] | None = None) -> None:
    experiment_main("hexapod", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])

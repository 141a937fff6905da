"""Experiment 1: the noisy pole-and-cart (docs/experiments.md, "Noisy pole-and-cart").

Learning time (trials until one trial balances 10,000 steps) and robustness (learning frozen, 20
restarts from random small states, count those balancing 10,000 steps; a censored run scores 0)
against the noise level, for Sammut & Law's BOXES (the paper's), the classic BOXES, AHC, 1-step
QL, P-Trace, Q-Trace and C-Trace on the 162 boxes, learning factor 0.5, on the compiled runner
(``sb3_traces.runner.run_cartpole``, the same run as ``learn()``).

The protocol, and which of its choices are ours:

- **Caps** ``CAPS``: a run stops at the criterion or at 1,000,000 trials or 50,000,000 steps,
  whichever comes first; the results say which (``stopped_by``). A run that hit a cap is censored:
  its learning time is a lower bound (its trials so far), drawn and tabulated as one.
- **Start states** (the paper does not say): every learning trial starts from a uniform random
  state in +-0.05 per variable, as the robustness restarts and Sammut & Law's trials do; the
  zero start (pole.c's) is a labelled variant.
- **Readings of the noise** ``READINGS`` (the text says only "white noise perturbation applied to each
  state variable ... proportional to the current absolute value" and "noise and disturbance"): the
  literal one (sensor noise and a disturbance of the true state every 20 ms step) is the primary
  run, on both noise models; the alternatives are labelled variants on model 1, never presented as
  the paper's.
- **Settings passed to every run**: learning rate 0.5 (the paper's), gamma 0.99 (ours; AHC 0.95,
  pole.c's), initial table value 0 (ours: the paper gives none), and a temperature T. The paper
  gives no T for this domain: the Boltzmann learners take theirs from ``exploration_rule`` (grid
  ``temperatures`` at zero noise on tuning seeds 100+, the lowest median trials to criterion with
  censored runs at their cap), fixed for every noise level; a variant runs them at the other of
  T = 0.01 and 0.02. BOXES acts greedily on its statistics and AHC samples its actor: they ignore
  T (given as 1.0, since the runner takes a number).

SB3's DQN, PPO and A2C (``benchmarks/cartpole/deep.py``) were run earlier under another protocol
(zero start, caps 5,000 trials / 500,000 steps, the literal reading) and are kept, labelled with it,
in ``deep_results.jsonl`` (hours to redo at SB3's speed).

Writes ``tuning.jsonl``, ``results.jsonl`` (the primary grid), ``variants.jsonl`` (readings, zero
start, temperature), ``report.md`` and the figures; every file is appended run by run, so a killed
sweep resumes::

    python -m benchmarks.cartpole --scale quick
    python -m benchmarks.cartpole --scale paper
"""

from __future__ import annotations

from typing import Any

import numpy as np

from benchmarks.cartpole.analysis import censored_median
from benchmarks.cartpole.deep import DEEP_DOMAIN
from benchmarks.cartpole.exploration_rule import choose_temperatures
from sb3_traces.sweep import make_grid
from sb3_traces.sweep.grid import run_id

DOMAIN = "NoisyCartPoleBoxes-v0"
NOISE_MODELS = ("proportional", "normalised")
CRITERION = 10_000
RESTARTS = 20
#: robustness restarts are seeded 1,000,000 + the run's seed (disjoint from every learning seed)
ROBUSTNESS_SEED = 1_000_000
BOLTZMANN_LEARNERS = ("qlearning", "ptrace", "qtrace", "ctrace")
OWN_EXPLORATION = ("boxes_sl", "boxes", "ahc")
LEARNERS = (*OWN_EXPLORATION, *BOLTZMANN_LEARNERS)
#: the settings every run is given (docstring): the paper's learning factor, our gamma and q_init
LEARNING_RATE, GAMMA, AHC_GAMMA, Q_INIT = 0.5, 0.99, 0.95, 0.0
#: what BOXES and AHC are given for T, which they do not use (the runner takes a number)
UNUSED_TEMPERATURE = 1.0
#: the two temperatures the learning-time claims are reported under
CLAIM_TEMPERATURES = (0.01, 0.02)


def _levels(*values: float) -> tuple[float, ...]:
    return tuple(round(v, 4) for v in values)


#: model 1: 0-4 % in 0.5 % steps (where learning times change), then 5-8 %; model 2: 0-8 %
PAPER_LEVELS = {
    "proportional": _levels(*(0.005 * i for i in range(9)), 0.05, 0.06, 0.07, 0.08),
    "normalised": _levels(*(0.01 * i for i in range(9))),
}

#: the readings of "noise and disturbance" as env options; "literal" is the primary one
READINGS: dict[str, dict[str, Any]] = {
    "literal": {"sensor_noise": True, "disturbance": True, "disturbance_interval": 1, "disturbance_target": "state"},
    "disturbance every 10th step": {"sensor_noise": True, "disturbance": True, "disturbance_interval": 10,
                                    "disturbance_target": "state"},
    "sensor noise only": {"sensor_noise": True, "disturbance": False, "disturbance_interval": 1,
                          "disturbance_target": "state"},
    "disturbance on the increment": {"sensor_noise": True, "disturbance": True, "disturbance_interval": 1,
                                     "disturbance_target": "increment"},
}
READING_WHY = {
    "literal": "both sources, every 20 ms step, scale sigma |v| (model 1) or sigma sd(v) (model 2)",
    "disturbance every 10th step": "a disturbance as an occasional push (every 0.2 s) rather than continual "
                                   "process noise; k = 10 is ours",
    "sensor noise only": "the perturbation read as noise on what the learner senses, the true state untouched",
    "disturbance on the increment": "the perturbation applied to each variable's change in the step (noise in "
                                    "the integrated rates), proportional to that change",
}
CAPS = {"max_trials": 1_000_000, "max_steps": 50_000_000}
#: a run the step cap stopped with fewer trials than ``bound_factor`` times the fastest median at
#: zero noise is continued to ``max_steps`` (the same run: same seed and draws, a larger step cap)
CONTINUATION = {"bound_factor": 1_000, "max_steps": 500_000_000}
#: tuning runs use seeds from here on (the reported ones are 0-19)
TUNING_SEEDS_FROM = 100
#: the levels of the summary in REPORT.md
HEADLINE_LEVELS = _levels(0.0, 0.01, 0.02, 0.03, 0.04, 0.08)
#: the SB3 baselines' protocol when they were run (kept, not rerun)
DEEP_CAPS = {"max_trials": 5_000, "max_steps": 500_000}

SCALES: dict[str, dict[str, Any]] = {
    "quick": {
        "caps": {"max_trials": 1_000, "max_steps": 300_000},
        "levels": {"proportional": (0.0, 0.04), "normalised": (0.0, 0.04)}, "seeds": range(2),
        "tuning": {"temperatures": (0.005, 0.02), "seeds": range(TUNING_SEEDS_FROM, TUNING_SEEDS_FROM + 2)},
        "readings": {"levels": (0.0, 0.04), "seeds": range(1)},
        "zero_start": {"levels": {"proportional": (0.0,)}, "seeds": range(1)},
        "temperature": {"cells": {("literal", "normalised"): (0.04,)}, "seeds": range(1)},
        "deep": {"runs": {"dqn": {"seeds": range(1), "levels": (0.0,)}}, "caps": {"max_trials": 1_000, "max_steps": 3_000}},
        "rounds": ((1, 1), (2, 1)),
    },
    "paper": {
        "caps": CAPS, "levels": PAPER_LEVELS, "seeds": range(20),
        # the grid brackets every learner's best T (0.005 was the smallest of a first grid, on 10
        # seeds; 0.0005 was added when P-Trace and Q-Trace chose 0.001, the then smallest: neither moved)
        "tuning": {"temperatures": (0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05),
                   "seeds": range(TUNING_SEEDS_FROM, TUNING_SEEDS_FROM + 20)},
        "readings": {"levels": _levels(0.0, 0.02, 0.04, 0.06, 0.08), "seeds": range(10)},
        "zero_start": {"levels": {"proportional": _levels(0.0, 0.02), "normalised": _levels(0.0, 0.04, 0.08)},
                       "seeds": range(10)},
        "temperature": {"cells": {("literal", "normalised"): _levels(0.0, 0.04, 0.08),
                                  ("literal", "proportional"): _levels(0.0, 0.02, 0.03),
                                  ("disturbance every 10th step", "proportional"): _levels(0.0, 0.04, 0.08)},
                        "seeds": range(10)},
        # PPO stopped at the criterion after 35k-130k steps and got the tabular grid; DQN spent the
        # whole 500k-step cap (about 5 min a run) and A2C 50k-480k steps, so every other level and
        # fewer seeds
        "deep": {"runs": {"ppo": {"seeds": range(20), "levels": _levels(*(0.01 * i for i in range(9)))},
                          "dqn": {"seeds": range(2), "levels": _levels(0.0, 0.02, 0.04, 0.06, 0.08)},
                          "a2c": {"seeds": range(1), "levels": _levels(0.0, 0.02, 0.04, 0.06, 0.08)}},
                 "caps": DEEP_CAPS},
        # (primary seeds, variant seeds) per round: on the shared machine the whole grid may not
        # fit the CPU budget, and fewer seeds on every cell beat cells with none
        "rounds": ((6, 3), (10, 5), (20, 10)),
        "continuation": CONTINUATION,
    },
}


def hyper(name: str, temperature: float | None) -> dict[str, float]:
    """Every learning setting of a run, explicit (see the docstring)."""
    own = name in OWN_EXPLORATION
    return {"learning_rate": LEARNING_RATE, "gamma": AHC_GAMMA if name == "ahc" else GAMMA, "q_init": Q_INIT,
            "temperature": UNUSED_TEMPERATURE if own else float(temperature)}


def settings(reading: str, model: str, level: float, start_state: str, caps: dict[str, int],
             hyperparameters: dict[str, float]) -> dict[str, Any]:
    """A tabular run's settings: the reading's name and its env options, the caps, the learning settings."""
    env = {"noise_model": model, "noise_level": float(level), **READINGS[reading], "start_state": start_state}
    return {"reading": reading, "env": env, **caps, "hyper": hyperparameters}


def _grid(names, seeds, cells_of) -> list[dict[str, Any]]:
    """Keys of ``names`` x ``cells_of(name)`` x ``seeds``, seed-major: a sweep stopped early still
    covers every cell with its first seeds."""
    keys = []
    for name in names:
        keys += make_grid([name], [DOMAIN], seeds, cells_of(name))
    return sorted(keys, key=lambda k: k["seed"])


def tuning_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    """Every Boltzmann learner at every grid temperature, zero noise, tuning seeds."""
    tuning = config["tuning"]
    return _grid(BOLTZMANN_LEARNERS, tuning["seeds"], lambda name: [
        settings("literal", "proportional", 0.0, "random", config["caps"], hyper(name, t)) for t in tuning["temperatures"]
    ])


def primary_keys(config: dict[str, Any], chosen: dict[str, float]) -> list[dict[str, Any]]:
    """The literal reading, both models, every level, every learner at its chosen T."""
    return _grid(LEARNERS, config["seeds"], lambda name: [
        settings("literal", model, level, "random", config["caps"], hyper(name, chosen.get(name)))
        for model in NOISE_MODELS for level in config["levels"][model]
    ])


def other_temperature(name: str, chosen: dict[str, float]) -> list[float]:
    """The claim temperatures (0.01, 0.02) a Boltzmann learner was not run at by the rule."""
    return [t for t in CLAIM_TEMPERATURES if t != chosen[name]]


def variant_keys(config: dict[str, Any], chosen: dict[str, float]) -> list[dict[str, Any]]:
    """The labelled variants: the alternative readings (model 1), the zero start, the other temperature."""
    caps = config["caps"]
    readings, zero, temperature = config["readings"], config["zero_start"], config["temperature"]
    keys = _grid(LEARNERS, readings["seeds"], lambda name: [
        settings(reading, "proportional", level, "random", caps, hyper(name, chosen.get(name)))
        for reading in READINGS if reading != "literal" for level in readings["levels"]
    ])
    keys += _grid(LEARNERS, zero["seeds"], lambda name: [
        settings("literal", model, level, "zero", caps, hyper(name, chosen.get(name)))
        for model, levels in zero["levels"].items() for level in levels
    ])
    keys += _grid(BOLTZMANN_LEARNERS, temperature["seeds"], lambda name: [
        settings(reading, model, level, "random", caps, hyper(name, t))
        for (reading, model), levels in temperature["cells"].items() for level in levels
        for t in other_temperature(name, chosen)
    ])
    return sorted(keys, key=lambda k: k["seed"])


def deep_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    """SB3's baselines under the protocol they were run with (zero start, literal reading, their caps)."""
    deep = config["deep"]
    keys = []
    for name, grid in deep["runs"].items():
        cells = [{"noise_model": m, "noise_level": level, **deep["caps"]} for m in NOISE_MODELS for level in grid["levels"]]
        keys += make_grid([name], [DEEP_DOMAIN], grid["seeds"], cells)
    return sorted(keys, key=lambda k: k["seed"])


def fastest_median(primary: list[dict[str, Any]]) -> tuple[float, str] | None:
    """``(median, learner)``: the lowest median trials to criterion at zero noise over the (learner,
    model) cells of the primary grid whose median is known (not a censored bound); None if there is none."""
    cells: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for record in primary:
        env = record["key"]["settings"]["env"]
        if env["noise_level"] == 0.0:
            cells.setdefault((record["key"]["algorithm"], env["noise_model"]), []).append(record["result"])
    known = [(m.low, name) for (name, _), m in zip(cells, map(censored_median, cells.values())) if not m.censored]
    return min(known) if known else None


def continuation_keys(records: list[dict[str, Any]], fastest: float, continuation: dict[str, int]) -> list[dict[str, Any]]:
    """The key, at the continuation's step cap, of every run the step cap stopped with fewer than
    ``bound_factor * fastest`` trials: its lower bound is too low to test a ratio that large."""
    keys = []
    for record in records:
        result, key = record["result"], record["key"]
        if (result["stopped_by"] == "max_total_steps" and result["trials"] < continuation["bound_factor"] * fastest
                and key["settings"]["max_steps"] < continuation["max_steps"]):
            keys.append({**key, "settings": {**key["settings"], "max_steps": continuation["max_steps"]}})
    return keys


def without_step_cap(record: dict[str, Any]) -> str:
    """The run's id whatever its step cap: a continuation and its first leg share it."""
    key = record["key"]
    return run_id({**key, "settings": {**key["settings"], "max_steps": None}})


def latest(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Each run once, in order: where a run was continued to a larger step cap, the continuation."""
    longest: dict[str, dict[str, Any]] = {}
    for record in records:
        base = without_step_cap(record)
        if base not in longest or record["key"]["settings"]["max_steps"] > longest[base]["key"]["settings"]["max_steps"]:
            longest[base] = record
    return [r for r in records if longest[without_step_cap(r)] is r]


def with_continuations(config: dict[str, Any], primary, variants, run_keys) -> tuple[list, list]:
    """``(primary, variants)`` with their short step-capped runs continued (``config["continuation"]``):
    ``run_keys(file name, keys)`` runs (or, for a report, reads) the continuation keys. The fastest
    median is taken from the runs at the grid's own caps, so the set of continued runs is fixed by them."""
    continuation = config.get("continuation")
    found = fastest_median(primary) if continuation else None
    if found is None:
        return primary, variants
    fastest = found[0]
    return (latest([*primary, *run_keys("results.jsonl", continuation_keys(primary, fastest, continuation))]),
            latest([*variants, *run_keys("variants.jsonl", continuation_keys(variants, fastest, continuation))]))


def tuning_score(record: dict[str, Any]) -> float:
    """Trials to criterion, a censored run at its trials so far (lower is better)."""
    result = record["result"]
    return float(result["trials"] if result["censored"] else result["trials_to_criterion"])


def choose(tuning: list[dict[str, Any]]) -> tuple[dict[str, float], dict[str, dict[float, float]]]:
    """The exploration rule on the tuning runs: per learner the T of lowest median score."""
    return choose_temperatures(tuning, tuning_score, higher_is_better=False, statistic=np.median)

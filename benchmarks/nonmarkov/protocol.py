"""Experiment 2: the non-Markov decision problem (docs/experiments.md, section 2; the paper's Table 1).

Protocol: 10,000 trials per run (2 steps each), seeds 0-9, metric the average payoff per trial over
all trials, learning included. Tabular learners through SB3's ``learn()``: learning factor 0.5,
gamma 0.99, Boltzmann T = 1.0 for QL, P-Trace, Q-Trace and C-Trace; AHC with its own defaults.
SB3's DQN, PPO, A2C get the same budget of environment steps (``deep_baselines``). Reference points
by exact enumeration (``nonmarkov_reference``).

Writes ``results.jsonl`` (one line per run), ``report.md`` and ``payoff_curves.png``::

    python -m benchmarks.nonmarkov --scale quick     # 1,000 trials, seeds 0-1 (well under a minute)
    python -m benchmarks.nonmarkov --scale paper     # 10,000 trials, seeds 0-9
"""

from __future__ import annotations

from typing import Any

from benchmarks.common.deep_baselines import DEEP_ALGOS
from sb3_traces.registry import ALGOS
from sb3_traces.sweep import make_grid


ENV_ID = "NonMarkov-v0"


TRIAL_STEPS = 2


GAMMA = 0.99


TEMPERATURE = 1.0


TABULAR = ("ptrace", "qtrace", "ctrace", "qlearning", "ahc")


#: hyper-parameters of each tabular learner (part of the run key, so a change reruns it)
#: the initial value of the tables: ours, the paper gives none (0, as in its era's tabular learners)
Q_INIT = 0.0


_PAPER = {"learning_rate": 0.5, "gamma": GAMMA, "temperature": TEMPERATURE, "q_init": Q_INIT}


TABULAR_HYPER: dict[str, dict[str, Any]] = {"ptrace": _PAPER, "qtrace": _PAPER, "ctrace": _PAPER, "qlearning": _PAPER, "ahc": {}}


SCALES = {
    "quick": {"trials": 1_000, "seeds": range(2), "deep": ("dqn", "ppo")},
    "paper": {"trials": 10_000, "seeds": range(10), "deep": DEEP_ALGOS},
}


BLOCK = 100  # trials per point of the learning curve


def available_algorithms(names: tuple[str, ...]) -> tuple[list[str], list[str]]:
    """``(registered, missing)``: an algorithm not in ``ALGOS`` (yet) is reported, not faked."""
    return [n for n in names if n in ALGOS], [n for n in names if n not in ALGOS]


def make_keys(scale: str) -> tuple[list[dict[str, Any]], list[str]]:
    """The run keys of a scale and the algorithms left out because they are not registered."""
    config = SCALES[scale]
    tabular, missing = available_algorithms(TABULAR)
    keys = []
    for name in [*tabular, *config["deep"]]:
        hyper = TABULAR_HYPER.get(name, {"budget_rule": "deep_baselines"})
        keys += make_grid([name], [ENV_ID], config["seeds"], [{"trials": config["trials"], "hyper": hyper}])
    return keys, missing

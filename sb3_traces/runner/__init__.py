"""The compiled runner: a built-in environment and a tabular learner stepped together in one
compiled loop for a whole run (docs/design.md, "The compiled runner").

Contract (the experiments code against it):

- ``run_cartpole(algorithm, seed, noise_model, noise_level, sensor_noise=True, disturbance=True,
  learning_rate=0.5, gamma=None, temperature=None, max_trials=10_000, criterion=10_000,
  max_total_steps=50_000_000, ...) -> CartPoleRun`` learns the 162-box noisy cart-pole until one
  trial balances ``criterion`` steps (``trials_to_criterion``; None = censored).
- ``cartpole_robustness(run_or_table, algorithm, seed, noise..., restarts=20, criterion=10_000)
  -> int``: learning frozen, greedy policy, random small starts; restarts that balance.
- ``run_nonmarkov(algorithm, seed, trials=10_000, learning_rate=0.5, gamma=None, temperature=1.0)
  -> NonMarkovRun`` with the payoff of every trial (``mean_payoff``: the paper's Table 1 metric).
- No hexapod runner: at the paper's scale (5000 steps a run) the SB3 ``learn()`` path is fast enough.
- A new loop for any learner: write a loop factory and bind the learner into it with
  ``sb3_traces.compiled.binding.bind`` (as ``cartpole.py`` and ``nonmarkov.py`` do).

``algorithm`` is a name of ``sb3_traces.ALGOS`` or a tabular class. The loops are generic over
the learner: they call the class's compiled ``step_function`` and ``act_function`` (bound at
compile time, ``sb3_traces/compiled/binding.py``) on the table and learner state that the class
itself allocates. Same seed, same draws, same table as the SB3 ``learn()`` path.

Names are imported on first use, so importing one domain's runner loads nothing of the other.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "CartPoleRun": "sb3_traces.runner.cartpole",
    "cartpole_robustness": "sb3_traces.runner.cartpole",
    "run_cartpole": "sb3_traces.runner.cartpole",
    "NonMarkovRun": "sb3_traces.runner.nonmarkov",
    "run_nonmarkov": "sb3_traces.runner.nonmarkov",
    "LearnerSetup": "sb3_traces.runner.learner",
    "make_learner": "sb3_traces.runner.learner",
    "resolve_algorithm": "sb3_traces.runner.learner",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'sb3_traces.runner' has no attribute {name!r}")

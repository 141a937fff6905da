"""Hand-tuned default hyper-parameters of the tabular learners on this package's envs, for rl-zoo3.

rl-zoo3 reads ``hyperparams`` (env id -> keywords) from a module given as ``--conf-file``; there is
one module per algorithm (``sb3_traces.zoo.hyperparams.ctrace``, ``.qlearning``, ``.boxes``, ...),
each built here from three small tables so nothing is written twice:

- ``ALGORITHM_DEFAULTS``: each algorithm's policy and its own constants (the paper's beta = 0.5;
  pole.c's for AHC and BOXES);
- ``ENV_RUNS``: per env, the run length and the callbacks that put the domain's learning curve and
  the table on TensorBoard (:mod:`sb3_traces.callbacks`), for every algorithm (``ONLY_ON`` keeps
  BOXES to the pole-and-cart and AHC off the one-action random walk);
- ``BOLTZMANN``: per env, gamma and the temperature of the Boltzmann (Q-table) learners.

How the values were chosen (EXPERIMENTS.md where it gives them, short hand runs otherwise;
C-Trace, 2 seeds each, the last 10 episodes or windows):

- ``NonMarkov-v0``: T = 1.0 as the paper.
- ``Hexapod-v0``: gamma = 0.9 walks, gamma = 0.99 does not: at 8000 steps, 3900-4900 mickeys per
  100 steps with gamma 0.9 and T in {0.5, 2, 8}, 20-75 with gamma 0.99. T = 2 is the middle.
- ``NoisyCartPoleBoxes-v0`` (noise 0): T = 0.02 as EXPERIMENTS.md suggests; in 200,000 steps one
  seed reached the 10,000-step trial, the other averaged 7000-step trials; with T = 0.05 both
  stayed near 115-step trials.
- ``MountainCarTabular-v0``: T = 0.5 (episodes of 180-410 steps after 50,000 steps) beat T = 0.1
  (560-880).
- ``PuddleWorldGrid-v0``: T = 0.1 (returns -510 to -670 after 30,000 steps) against T = 0.5
  (-580 to -920); neither is converged at that length.
"""

from __future__ import annotations

import copy
from typing import Any

from sb3_traces.envs.registration import NAMESPACE

_CALLBACKS = "sb3_traces.callbacks"
_Q_HISTOGRAM = {f"{_CALLBACKS}.QTableHistogramCallback": {"every_n_steps": 2_000}}

_BOLTZMANN_LEARNER = {"policy": "TabularQPolicy", "learning_rate": 0.5, "gamma": 0.99, "temperature": 1.0}

#: algorithm -> its policy and constants (the keys rl-zoo3 passes to the constructor)
ALGORITHM_DEFAULTS: dict[str, dict[str, Any]] = {
    "qlearning": _BOLTZMANN_LEARNER,
    "ptrace": _BOLTZMANN_LEARNER,
    "qtrace": _BOLTZMANN_LEARNER,
    "ctrace": _BOLTZMANN_LEARNER,
    "sarsa_lambda": {**_BOLTZMANN_LEARNER, "lambda_": 0.9},
    "q_lambda": {**_BOLTZMANN_LEARNER, "lambda_": 0.9},
    "ahc": {"policy": "ActorCriticTablePolicy", "learning_rate": 0.5, "gamma": 0.95},
    "boxes": {"policy": "BoxesTablePolicy"},
    "boxes_sl": {"policy": "BoxesTablePolicy"},
}

#: env id -> run length and callbacks, for every algorithm ("default": rl-zoo3's fallback)
ENV_RUNS: dict[str, dict[str, Any]] = {
    "NonMarkov-v0": {"n_timesteps": 20_000, "callback": [f"{_CALLBACKS}.PayoffPerTrialCallback", _Q_HISTOGRAM]},
    "Hexapod-v0": {"n_timesteps": 20_000, "callback": [f"{_CALLBACKS}.MickeysCallback", _Q_HISTOGRAM]},
    # the real robot: the paper's run length (about 5000 steps, 30 minutes); pass the port with
    # --env-kwargs port:"'/dev/ttyACM0'" (and calibration:..., mouse:...)
    "HexapodSerial-v0": {"n_timesteps": 5_000, "callback": [f"{_CALLBACKS}.MickeysCallback", _Q_HISTOGRAM]},
    "NoisyCartPoleBoxes-v0": {"n_timesteps": 500_000, "callback": [f"{_CALLBACKS}.TrialLengthCallback", _Q_HISTOGRAM]},
    "PuddleWorldGrid-v0": {"n_timesteps": 50_000, "callback": [_Q_HISTOGRAM]},
    "MountainCarTabular-v0": {"n_timesteps": 100_000, "callback": [_Q_HISTOGRAM]},
    "RandomWalk21-v0": {"n_timesteps": 20_000, "callback": [_Q_HISTOGRAM]},
    "default": {"n_timesteps": 20_000, "callback": [_Q_HISTOGRAM]},
}

#: algorithm -> the only envs it has entries for; others: every env. BOXES learns from failure
#: signals alone, so the pole-and-cart (it refuses the non-Markov problem's mixed-sign payoffs);
#: AHC's actor needs two actions or more, which the one-action random walk (a prediction problem) lacks.
ONLY_ON: dict[str, tuple[str, ...]] = {
    "boxes": ("NoisyCartPoleBoxes-v0", "default"),
    "boxes_sl": ("NoisyCartPoleBoxes-v0", "default"),
    "ahc": tuple(env_id for env_id in ENV_RUNS if env_id != "RandomWalk21-v0"),
}

#: env id -> gamma and temperature of the Boltzmann learners (see the module docstring)
BOLTZMANN: dict[str, dict[str, Any]] = {
    "NonMarkov-v0": {"temperature": 1.0},
    "Hexapod-v0": {"temperature": 2.0, "gamma": 0.9},
    "HexapodSerial-v0": {"temperature": 2.0, "gamma": 0.9},  # as the simulator's (not tuned on a robot)
    "NoisyCartPoleBoxes-v0": {"temperature": 0.02},
    "PuddleWorldGrid-v0": {"temperature": 0.1},
    "MountainCarTabular-v0": {"temperature": 0.5},
}


class FreshCopies(dict):
    """A dict whose items are handed out as deep copies.

    rl-zoo3 edits the entry it reads in place (it deletes ``n_timesteps`` and ``callback``); a module
    is imported once per process, so without copies a second ``train`` in the same process (tests,
    notebooks, optuna) would find the entry already stripped.
    """

    def __getitem__(self, key: str) -> Any:
        return copy.deepcopy(super().__getitem__(key))

    def get(self, key: str, default: Any = None) -> Any:
        return self[key] if key in self else default


def _check_algorithm(algo: str) -> None:
    if algo not in ALGORITHM_DEFAULTS:
        raise ValueError(
            f"no shipped rl-zoo3 hyper-parameters for {algo!r}; known: {', '.join(sorted(ALGORITHM_DEFAULTS))} "
            "(for another algorithm pass your own --conf-file)"
        )


def for_algorithm(algo: str) -> FreshCopies:
    """The ``hyperparams`` table of ``algo`` (``"ctrace"``, ...): every env id, bare and namespaced
    (``"sb3_traces/Hexapod-v0"``), plus ``"default"``."""
    _check_algorithm(algo)
    defaults = ALGORITHM_DEFAULTS[algo]
    table = FreshCopies()
    for env_id, run in ENV_RUNS.items():
        if env_id not in ONLY_ON.get(algo, ENV_RUNS):
            continue
        exploration = BOLTZMANN.get(env_id, {}) if "temperature" in defaults else {}
        entry = {**defaults, **run, **exploration}
        table[env_id] = entry
        if env_id != "default":
            table[f"{NAMESPACE}/{env_id}"] = entry
    return table


def module_name(algo: str) -> str:
    """The ``--conf-file`` value for ``algo``, e.g. ``"sb3_traces.zoo.hyperparams.ctrace"``."""
    _check_algorithm(algo)
    return f"{__name__}.{algo}"

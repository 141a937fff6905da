"""Default hyper-parameters of the tabular learners on this package's envs, for rl-zoo3.

rl-zoo3 reads ``hyperparams`` (env id -> keywords) from a module given as ``--conf-file``; there is
one module per algorithm (``sb3_traces.zoo.hyperparams.ctrace``, ``.qlearning``, ``.boxes``, ...),
the tabular learners' each built here, so nothing is written twice (the deep trace learners
``ctrace_dqn`` and ``ptrace_dqn`` carry DQN's settings in their own modules):

- ``ALGORITHM_DEFAULTS``: each algorithm's policy (everything else is the class's own default:
  the scale-free exploration of the Q-table learners, the env's declared discount, pole.c's
  constants for AHC and BOXES);
- per env, from :mod:`sb3_traces.recommended`: the run length, the callback that puts the domain's
  learning curve on TensorBoard (:mod:`sb3_traces.callbacks`), the Q-table histograms, and any
  setting the env needs beyond the defaults (``ONLY_ON`` keeps BOXES to the pole-and-cart and AHC
  off the one-action random walk).
"""

from __future__ import annotations

import copy
from typing import Any

from sb3_traces.envs.registration import NAMESPACE
from sb3_traces.recommended import DEFAULT, RECOMMENDED, Recommendation

_CALLBACKS = "sb3_traces.callbacks"
_Q_HISTOGRAM = {f"{_CALLBACKS}.QTableHistogramCallback": {"every_n_steps": 2_000}}

#: algorithm -> its policy (the key rl-zoo3 passes to the constructor beside the env's settings)
ALGORITHM_DEFAULTS: dict[str, dict[str, Any]] = {
    "qlearning": {"policy": "TabularQPolicy"},
    "ptrace": {"policy": "TabularQPolicy"},
    "qtrace": {"policy": "TabularQPolicy"},
    "ctrace": {"policy": "TabularQPolicy"},
    "sarsa_lambda": {"policy": "TabularQPolicy"},
    "q_lambda": {"policy": "TabularQPolicy"},
    "ahc": {"policy": "ActorCriticTablePolicy"},
    "boxes": {"policy": "BoxesTablePolicy"},
    "boxes_sl": {"policy": "BoxesTablePolicy"},
}


def _run(recommendation: Recommendation) -> dict[str, Any]:
    """rl-zoo3's run keys for one env: its length, callbacks and settings."""
    callbacks: list[Any] = [f"{_CALLBACKS}.{recommendation.domain_callback}"] if recommendation.domain_callback else []
    return {"n_timesteps": recommendation.n_timesteps, "callback": [*callbacks, _Q_HISTOGRAM],
            **recommendation.hyperparams}


#: env id -> run length, callbacks and settings, for every algorithm ("default": rl-zoo3's fallback);
#: the Box-observation envs are for deep RL, not a table
ENV_RUNS: dict[str, dict[str, Any]] = {
    **{env_id: _run(r) for env_id, r in RECOMMENDED.items()
       if env_id not in ("NoisyCartPole-v0", "HexapodContinuous-v0", "HexapodPhysicsContinuous-v0", "PuddleWorld-v0")},
    "default": _run(DEFAULT),
}

#: algorithm -> the only envs it has entries for; others: every env. BOXES learns from failure
#: signals alone, so the pole-and-cart (it refuses the non-Markov problem's mixed-sign payoffs);
#: AHC's actor needs two actions or more, which the one-action random walk (a prediction problem) lacks.
ONLY_ON: dict[str, tuple[str, ...]] = {
    "boxes": ("NoisyCartPoleBoxes-v0", "default"),
    "boxes_sl": ("NoisyCartPoleBoxes-v0", "default"),
    "ahc": tuple(env_id for env_id in ENV_RUNS if env_id != "RandomWalk21-v0"),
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

    def values(self) -> list[Any]:
        return [self[key] for key in self]

    def items(self) -> list[tuple[str, Any]]:
        return [(key, self[key]) for key in self]


#: the deep trace learners, whose modules hold their own tables (DQN's settings; see ``ctrace_dqn``)
DEEP_MODULES = ("ctrace_dqn", "ptrace_dqn")


def _check_algorithm(algo: str, deep_too: bool = False) -> None:
    known = [*ALGORITHM_DEFAULTS, *(DEEP_MODULES if deep_too else ())]
    if algo not in known:
        raise ValueError(
            f"no shipped rl-zoo3 hyper-parameters for {algo!r}; known: {', '.join(sorted(known))} "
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
        entry = {**defaults, **run}
        table[env_id] = entry
        if env_id != "default":
            table[f"{NAMESPACE}/{env_id}"] = entry
    return table


def module_name(algo: str) -> str:
    """The ``--conf-file`` value for ``algo``, e.g. ``"sb3_traces.zoo.hyperparams.ctrace"``."""
    _check_algorithm(algo, deep_too=True)
    return f"{__name__}.{algo}"


def deep_settings(algo: str, env_id: str) -> tuple[int, dict[str, Any]]:
    """``(run length, constructor keywords)`` shipped for the deep trace learner ``algo`` on
    ``env_id``: its rl-zoo3 entry (``"default"`` for an env it has none for) without the policy and
    callbacks, so ``sb3-traces train`` runs what the zoo runs."""
    import importlib

    if algo not in DEEP_MODULES:
        raise ValueError(f"{algo!r} is not a deep trace learner; known: {', '.join(DEEP_MODULES)}")
    table = importlib.import_module(module_name(algo)).hyperparams
    entry = table.get(env_id) or table["default"]
    for key in ("policy", "callback"):
        entry.pop(key, None)
    return entry.pop("n_timesteps"), entry

"""Default hyper-parameters of this package's learners on its envs, for rl-zoo3.

rl-zoo3 reads ``hyperparams`` (env id -> keywords) from the module given as ``--conf-file``. Each of
``sb3_traces.registry.LEARNERS`` has one, ``sb3_traces.zoo.hyperparams.<name>`` (``.ctrace``,
``.qlearning``, ``.ctrace_dqn``, ...), made here from its class when this module is imported (put in
``sys.modules``, where ``importlib.import_module`` finds a module before it looks for a file):

- the policy: the first of the class's ``policy_aliases`` (``TabularQPolicy``,
  ``ActorCriticTablePolicy``, ``BoxesTablePolicy``; SB3's ``MlpPolicy`` for the deep learners);
- the tabular learners, per env from :mod:`sb3_traces.recommended`: the run length, the callback
  that puts the domain's learning curve on TensorBoard (:mod:`sb3_traces.callbacks`), the Q-table
  histograms, and any setting the env needs beyond the class's defaults (the scale-free
  exploration, the env's declared discount, pole.c's constants for AHC and BOXES);
- the deep trace learners: DQN's settings, from :mod:`sb3_traces.ctrace_dqn.zoo_settings`;
- a class's ``zoo_only_on`` keeps its table to those envs, its ``zoo_not_on`` leaves those out (the
  class says why).

Every table has each env id bare and namespaced (``"sb3_traces/Hexapod-v0"``), and ``"default"``.
"""

from __future__ import annotations

import copy
import sys
from types import ModuleType
from typing import Any

import gymnasium as gym

from sb3_traces.common.observation import TABULAR_FORMS
from sb3_traces.ctrace_dqn.zoo_settings import ENTRIES as DEEP_ENTRIES
from sb3_traces.envs.registration import NAMESPACE
from sb3_traces.recommended import DEFAULT, RECOMMENDED, Recommendation
from sb3_traces.registry import DEEP_TRACE_ALGOS, TABULAR_ALGOS

_CALLBACKS = "sb3_traces.callbacks"
_Q_HISTOGRAM = {f"{_CALLBACKS}.QTableHistogramCallback": {"every_n_steps": 2_000}}

#: this package's learners, each with a table here
OUR_ALGOS = {**TABULAR_ALGOS, **DEEP_TRACE_ALGOS}


def _run(recommendation: Recommendation) -> dict[str, Any]:
    """rl-zoo3's run keys for one env: its length, callbacks and settings."""
    callbacks: list[Any] = [f"{_CALLBACKS}.{recommendation.domain_callback}"] if recommendation.domain_callback else []
    return {"n_timesteps": recommendation.n_timesteps, "callback": [*callbacks, _Q_HISTOGRAM],
            **recommendation.hyperparams}


#: env id -> run length, callbacks and settings of the tabular learners ("default": rl-zoo3's
#: fallback); the Box-observation envs (``TABULAR_FORMS``) are for deep RL, not a table
TABULAR_RUNS: dict[str, dict[str, Any]] = {
    **{env_id: _run(r) for env_id, r in RECOMMENDED.items()
       if env_id not in TABULAR_FORMS},
    "default": _run(DEFAULT),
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


def _check_algorithm(algo: str) -> type:
    if algo not in OUR_ALGOS:
        raise ValueError(
            f"no shipped rl-zoo3 hyper-parameters for {algo!r}; known: {', '.join(sorted(OUR_ALGOS))} "
            "(for another algorithm pass your own --conf-file)"
        )
    return OUR_ALGOS[algo]


def _covers(cls: type, env_id: str) -> bool:
    """Whether the class's table has ``env_id`` (``"default"`` always)."""
    only_on = getattr(cls, "zoo_only_on", None)
    if env_id == "default":
        return True
    return (only_on is None or env_id in only_on) and env_id not in getattr(cls, "zoo_not_on", ())


def for_algorithm(algo: str) -> FreshCopies:
    """The ``hyperparams`` table of ``algo`` (``"ctrace"``, ...): every env id it covers, bare and
    namespaced (``"sb3_traces/Hexapod-v0"``), plus ``"default"``."""
    cls = _check_algorithm(algo)
    runs = TABULAR_RUNS if algo in TABULAR_ALGOS else DEEP_ENTRIES
    policy = next(iter(cls.policy_aliases))
    table = FreshCopies()
    for env_id, run in runs.items():
        if not _covers(cls, env_id):
            continue
        entry = {"policy": policy, **run}
        table[env_id] = entry
        if f"{NAMESPACE}/{env_id}" in gym.registry:  # one of this package's envs
            table[f"{NAMESPACE}/{env_id}"] = entry
    return table


def module_name(algo: str) -> str:
    """The ``--conf-file`` value for ``algo``, e.g. ``"sb3_traces.zoo.hyperparams.ctrace"``."""
    _check_algorithm(algo)
    return f"{__name__}.{algo}"


def deep_settings(algo: str, env_id: str) -> tuple[int, dict[str, Any]]:
    """``(run length, constructor keywords)`` shipped for the deep trace learner ``algo`` on
    ``env_id``: its rl-zoo3 entry (``"default"`` for an env it has none for) without the policy and
    callbacks, so ``sb3-traces train`` runs what the zoo runs."""
    if algo not in DEEP_TRACE_ALGOS:
        raise ValueError(f"{algo!r} is not a deep trace learner; known: {', '.join(DEEP_TRACE_ALGOS)}")
    table = for_algorithm(algo)
    entry = table.get(env_id) or table["default"]
    for key in ("policy", "callback"):
        entry.pop(key, None)
    return entry.pop("n_timesteps"), entry


def _conf_module(algo: str) -> ModuleType:
    module = ModuleType(module_name(algo), f"rl-zoo3 hyper-parameters of ``{algo}`` (``--conf-file {module_name(algo)}``).")
    module.hyperparams = for_algorithm(algo)
    return module


for _algo in OUR_ALGOS:
    sys.modules.setdefault(module_name(_algo), _conf_module(_algo))

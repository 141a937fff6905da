"""Optuna search spaces of the tabular learners, in rl-zoo3's sampler/converter form.

rl-zoo3 calls ``HYPERPARAMS_SAMPLER[algo](trial, n_actions, n_envs, additional_args)`` for each
trial (``-optimize``) and ``HYPERPARAMS_CONVERTER[algo](trial.params)`` to turn a stored trial back
into constructor keywords (``--trial-id``). The arguments after ``trial`` size networks and buffers
in rl-zoo3; a table has neither, so they are unused here.

A learner's sampler is read off its class (:func:`sampler_for`): every constructor keyword of
:data:`SEARCH_SPACE` that the class takes and uses (not one of its ``ignored_parameters``), sampled in
the order listed there. What is searched (the parameters: docs/algorithms.md):

- beta (``learning_rate``) in [0.05, 1], log scale, and gamma, sampled as ``1 - gamma`` in
  [1e-4, 0.2], log scale (as rl-zoo3 does for its own algorithms);
- the automatic temperature's ``relative_temperature`` in [0.005, 1], log scale (T as a fraction of
  the table's mean action gap, so one range serves every reward scale: an absolute T would need
  0.02 on the cart-pole and tens on the hexapod);
- SARSA(lambda)'s and Q(lambda)'s lambda (``lambda_``) in [0, 0.99];
- AHC's actor alpha in [10, 10,000] (pole.c: 1000), log scale, and both trace decays in [0, 0.99];
- BOXES' statistics decay ``dk`` in [0.9, 1] and its ``k`` in [1, 100], log scale.
"""

from __future__ import annotations

from typing import Any, Callable

from sb3_traces.common.docstrings import constructor_parameters
from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.registry import TABULAR_ALGOS

DECAY_RANGE = (0.0, 0.99)

#: constructor keyword -> (low, high, log scale), in the order a trial samples them; ``gamma`` is
#: sampled as ``one_minus_gamma`` over this range
SEARCH_SPACE: dict[str, tuple[float, float, bool]] = {
    "gamma": (1e-4, 0.2, True),
    "learning_rate": (0.05, 1.0, True),
    "relative_temperature": (0.005, 1.0, True),
    "lambda_": (*DECAY_RANGE, False),
    "actor_learning_rate": (10.0, 10_000.0, True),
    "actor_trace_decay": (*DECAY_RANGE, False),
    "critic_trace_decay": (*DECAY_RANGE, False),
    "dk": (0.9, 1.0, False),
    "k": (1.0, 100.0, True),
}


def searched_parameters(cls: type) -> list[str]:
    """The keywords of :data:`SEARCH_SPACE` that ``cls`` takes and uses, in the space's order."""
    taken = set(constructor_parameters(cls, TabularAlgorithm.__init__)) - set(cls.ignored_parameters)
    return [name for name in SEARCH_SPACE if name in taken]


def sampler_for(cls: type) -> Callable[..., dict[str, Any]]:
    """rl-zoo3's sampler for the learner ``cls``: one trial's constructor keywords."""
    names = searched_parameters(cls)

    def sample(trial: Any, n_actions: int = 0, n_envs: int = 1, additional_args: Any = None) -> dict[str, Any]:
        params: dict[str, Any] = {}
        for name in names:
            low, high, log = SEARCH_SPACE[name]
            if name == "gamma":
                params["one_minus_gamma"] = trial.suggest_float("one_minus_gamma", low, high, log=log)
                trial.set_user_attr("gamma", 1.0 - params["one_minus_gamma"])
            else:
                params[name] = trial.suggest_float(name, low, high, log=log)
        return convert_tabular_params(params)

    sample.__doc__ = f"{', '.join(names)} of {cls.__name__} (``sb3_traces.zoo.samplers.SEARCH_SPACE``)."
    return sample


def convert_tabular_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """Turn sampled values (``one_minus_gamma``) into constructor keywords (``gamma``)."""
    hyperparams = dict(sampled_params)
    if "one_minus_gamma" in hyperparams:
        hyperparams["gamma"] = 1.0 - hyperparams.pop("one_minus_gamma")
    return hyperparams


#: rl-zoo3 algorithm name -> its sampler
SAMPLERS: dict[str, Callable[..., dict[str, Any]]] = {name: sampler_for(cls) for name, cls in TABULAR_ALGOS.items()}

"""Optuna search spaces of the tabular learners, in rl-zoo3's sampler/converter form.

rl-zoo3 calls ``HYPERPARAMS_SAMPLER[algo](trial, n_actions, n_envs, additional_args)`` for each
trial (``-optimize``) and ``HYPERPARAMS_CONVERTER[algo](trial.params)`` to turn a stored trial back
into constructor keywords (``--trial-id``). The arguments after ``trial`` size networks and buffers
in rl-zoo3; a table has neither, so they are unused here.

What is searched (every range on a log scale unless said otherwise; the parameters: docs/algorithms.md):

- every learner with a learning rate: beta (``learning_rate``) in [0.05, 1], and gamma, sampled as
  ``1 - gamma`` in [1e-4, 0.2] (as rl-zoo3 does for its own algorithms);
- Boltzmann learners (Q-learning, P-, Q-, C-Trace, SARSA(lambda), Q(lambda)): the automatic
  temperature's ``relative_temperature`` in [0.005, 1] (T as a fraction of the table's mean action
  gap, so one range serves every reward scale: an absolute T would need 0.02 on the cart-pole and
  tens on the hexapod); SARSA(lambda) and Q(lambda) also lambda (``lambda_``, linear in [0, 0.99]);
- AHC: the actor's alpha in [10, 10,000] (pole.c: 1000) and both trace decays (linear, [0, 0.99]);
- BOXES (no learning rate or discount): the decay ``dk`` in [0.9, 1] (linear) and ``k`` in [1, 100].
"""

from __future__ import annotations

from typing import Any, Callable

LEARNING_RATE_RANGE = (0.05, 1.0)
ONE_MINUS_GAMMA_RANGE = (1e-4, 0.2)
RELATIVE_TEMPERATURE_RANGE = (0.005, 1.0)
DECAY_RANGE = (0.0, 0.99)


def _sample_beta_gamma(trial: Any) -> dict[str, Any]:
    one_minus_gamma = trial.suggest_float("one_minus_gamma", *ONE_MINUS_GAMMA_RANGE, log=True)
    trial.set_user_attr("gamma", 1.0 - one_minus_gamma)
    return {
        "learning_rate": trial.suggest_float("learning_rate", *LEARNING_RATE_RANGE, log=True),
        "one_minus_gamma": one_minus_gamma,
    }


def sample_boltzmann_params(trial: Any, n_actions: int = 0, n_envs: int = 1, additional_args: Any = None) -> dict[str, Any]:
    """beta, gamma and the relative temperature of a Boltzmann Q-table learner (Q-learning, P-, Q-, C-Trace)."""
    params = _sample_beta_gamma(trial)
    params["relative_temperature"] = trial.suggest_float("relative_temperature", *RELATIVE_TEMPERATURE_RANGE, log=True)
    return convert_tabular_params(params)


def sample_lambda_params(trial: Any, n_actions: int = 0, n_envs: int = 1, additional_args: Any = None) -> dict[str, Any]:
    """beta, gamma, the relative temperature and lambda of SARSA(lambda) and Q(lambda)."""
    params = sample_boltzmann_params(trial)
    params["lambda_"] = trial.suggest_float("lambda_", *DECAY_RANGE)
    return params


def sample_ahc_params(trial: Any, n_actions: int = 0, n_envs: int = 1, additional_args: Any = None) -> dict[str, Any]:
    """The critic's beta and gamma, the actor's alpha, and both trace decays of AHC."""
    params = _sample_beta_gamma(trial)
    params["actor_learning_rate"] = trial.suggest_float("actor_learning_rate", 10.0, 10_000.0, log=True)
    params["actor_trace_decay"] = trial.suggest_float("actor_trace_decay", *DECAY_RANGE)
    params["critic_trace_decay"] = trial.suggest_float("critic_trace_decay", *DECAY_RANGE)
    return convert_tabular_params(params)


def sample_boxes_params(trial: Any, n_actions: int = 0, n_envs: int = 1, additional_args: Any = None) -> dict[str, Any]:
    """BOXES' statistics decay ``dk`` and its confidence constant ``k``."""
    return {"dk": trial.suggest_float("dk", 0.9, 1.0), "k": trial.suggest_float("k", 1.0, 100.0, log=True)}


def convert_tabular_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """Turn sampled values (``one_minus_gamma``) into constructor keywords (``gamma``)."""
    hyperparams = dict(sampled_params)
    if "one_minus_gamma" in hyperparams:
        hyperparams["gamma"] = 1.0 - hyperparams.pop("one_minus_gamma")
    return hyperparams


#: rl-zoo3 algorithm name -> its sampler
SAMPLERS: dict[str, Callable[..., dict[str, Any]]] = {
    "qlearning": sample_boltzmann_params,
    "ptrace": sample_boltzmann_params,
    "qtrace": sample_boltzmann_params,
    "ctrace": sample_boltzmann_params,
    "sarsa_lambda": sample_lambda_params,
    "q_lambda": sample_lambda_params,
    "ahc": sample_ahc_params,
    "boxes": sample_boxes_params,
    "boxes_sl": sample_boxes_params,
}

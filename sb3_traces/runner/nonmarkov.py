"""The compiled non-Markov runner (docs/experiments.md, section 2): a learner and ``NonMarkov-v0``
stepped together for a whole run of trials, returning the payoff of every trial.

Same draws as the SB3 path, so the same table as ``Algo("NonMarkov-v0", seed=seed).learn(2 *
trials)`` (every trial is 2 steps): one uniform per step from the model's learner generator, and
per trial the start state A or B from ``numpy.random.default_rng(seed)`` as ``NonMarkovEnv.reset``
draws it (``integers(0, 2)``). The dynamics is ``sb3_traces.envs.nonmarkov.nonmarkov_step``.
numba's ``Generator.integers`` allocates a little on every call: one allocation per trial, the
loop's only one. Rewards are rounded to float32 and back, as SB3's VecEnv reward buffer does (-0.1 becomes
-0.10000000149...), so the two paths agree to the bit.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sb3_traces.common.traces import CONTINUING, TERMINATED
from sb3_traces.compiled.behaviour import Behaviour
from sb3_traces.compiled.binding import bind
from sb3_traces.envs.nonmarkov import nonmarkov_step
from sb3_traces.runner.learner import copy_table, make_learner

NONMARKOV_ENV_ID = "NonMarkov-v0"
#: steps of every trial: A or B, then C or D, which ends it
TRIAL_STEPS = 2


def nonmarkov_loop(learner_step, learner_act):
    """The whole-run loop for one learner (its compiled ``step_function`` and ``act_function``)."""

    def run_trials(table, learner_state, mode, temperature, epsilon, beta, gamma, learner_rng, env_rng, payoffs):
        """Run ``payoffs.shape[0]`` trials; ``payoffs[i]`` = the reward sum of trial ``i``.
        Returns ``(updates, non_policy_actions)``."""
        behaviour = Behaviour(mode, temperature, epsilon)
        updates = 0
        non_policy = 0
        for trial in range(payoffs.shape[0]):
            s = env_rng.integers(0, 2)
            previous = s
            payoff = 0.0
            terminated = False
            for _ in range(TRIAL_STEPS):
                a, is_policy = learner_act(table, s, mode, temperature, epsilon, learner_rng.random())
                if not is_policy:
                    non_policy += 1
                s_next, reward, terminated = nonmarkov_step(previous, s, a)
                r = np.float64(np.float32(reward))  # SB3's VecEnvs hold rewards as float32 (-0.1 rounded)
                previous = s
                outcome = TERMINATED if terminated else CONTINUING
                updates += learner_step(
                    table, learner_state, 0, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour
                )
                payoff += r
                s = s_next
                if terminated:
                    break
            if not terminated:
                raise RuntimeError("a NonMarkov-v0 trial did not end after its two steps (nonmarkov_step changed?)")
            payoffs[trial] = payoff
        return updates, non_policy

    return run_trials


@dataclass
class NonMarkovRun:
    """One run on the non-Markov problem.

    :param algorithm: the algorithm's class name
    :param seed: the run's seed
    :param payoffs: the payoff of every trial (learning included)
    :param table: the learnt table (a copy of the model's ``learning_table``)
    :param updates: table entries updated
    :param non_policy_actions: exploratory (non-policy) actions taken
    :param settings: learning parameters
    """

    algorithm: str
    seed: int
    payoffs: np.ndarray = field(repr=False)
    table: Any = field(repr=False)
    updates: int
    non_policy_actions: int
    settings: dict[str, Any]

    @property
    def mean_payoff(self) -> float:
        """Average payoff per trial over all trials (the paper's Table 1 metric)."""
        return float(self.payoffs.mean())

    def summary(self) -> dict[str, Any]:
        """JSON-friendly metrics (no arrays)."""
        return {
            "algorithm": self.algorithm, "seed": self.seed, "trials": int(self.payoffs.shape[0]),
            "mean_payoff": self.mean_payoff, "updates": self.updates, "non_policy_actions": self.non_policy_actions,
            **self.settings,
        }


def run_nonmarkov(
    algorithm: Any,
    seed: int,
    trials: int = 10_000,
    learning_rate: float = 0.5,
    gamma: float | None = None,
    temperature: float | None = 1.0,
    **algorithm_kwargs: Any,
) -> NonMarkovRun:
    """Learn the non-Markov problem for ``trials`` trials in one compiled loop.

    :param algorithm: a name of ``sb3_traces.ALGOS`` or a tabular algorithm class
    :param seed: seed of every draw (learner and env)
    :param trials: number of trials (2 steps each)
    :param learning_rate: beta, a constant
    :param gamma: discount (None: the class default)
    :param temperature: Boltzmann temperature (the paper's T = 1.0; None: the class default)
    :param algorithm_kwargs: further constructor arguments of the algorithm
    """
    if int(trials) < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    setup = make_learner(
        algorithm, NONMARKOV_ENV_ID, seed, learning_rate=learning_rate, gamma=gamma, temperature=temperature,
        **algorithm_kwargs,
    )
    loop = bind(nonmarkov_loop, learner_step=setup.step_function, learner_act=setup.act_function)
    payoffs = np.zeros(int(trials))
    updates, non_policy = loop(
        setup.table, setup.learner_state, int(setup.mode), setup.temperature, setup.epsilon, setup.beta, setup.gamma,
        setup.learner_rng, np.random.default_rng(seed), payoffs,
    )
    settings = dict(learning_rate=setup.beta, gamma=setup.gamma, temperature=setup.temperature, trials=int(trials))
    return NonMarkovRun(
        algorithm=setup.name, seed=seed, payoffs=payoffs, table=copy_table(setup.table), updates=int(updates),
        non_policy_actions=int(non_policy), settings=settings,
    )

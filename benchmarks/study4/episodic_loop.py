"""One compiled loop for a whole study run: a tabular learner and a study domain stepped together
for a fixed number of episodes, recording each episode's return, length and (for the chain) the
RMS error of the value estimate after it.

The loop is written once, as the loop factory :func:`episodic_loop_factory` of four names:
``learner_step`` / ``learner_act`` (the algorithm's ``step_function`` / ``act_function``) and
``env_reset`` / ``env_step`` (a domain's pair from ``env_functions.py``), all bound by
``sb3_traces.compiled.binding.bind``. It follows the SB3 ``learn()`` loop of
``TabularAlgorithm._run`` step for step: one learner uniform per action, outcome TERMINATED at a
termination, else TRUNCATED when the episode reaches ``max_episode_steps`` (the registered
``TimeLimit``), the learner's step with the next state, and a reset after each episode
(DummyVecEnv's auto-reset), so the same seed gives the same table.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from sb3_traces.common.traces import CONTINUING, TERMINATED, TRUNCATED
from sb3_traces.compiled.behaviour import Behaviour
from sb3_traces.compiled.binding import bind


def episodic_loop_factory(learner_step, learner_act, env_reset, env_step):
    """The study's episode loop for one learner and one domain (see the module docstring)."""

    def run_episodes(
        table, learner_state, env_state, env_params, mode, temperature, epsilon, beta, gamma,
        max_episode_steps, learner_rng, env_rng, reference, returns, lengths, errors,
    ):
        """Run ``returns.shape[0]`` episodes; fill ``returns``, ``lengths`` and, when ``reference``
        has one entry per table row, ``errors[i]`` = RMS over rows 1..n-2 of ``table[:, 0] -
        reference`` after episode i (the chain's non-terminal states). Returns the table entries
        updated."""
        behaviour = Behaviour(mode, temperature, epsilon)
        score = reference.shape[0] == table.shape[0]
        updates = 0
        s = env_reset(env_state, env_params, env_rng)
        for episode in range(returns.shape[0]):
            total = 0.0
            t = 0
            outcome = CONTINUING
            while outcome == CONTINUING:
                a, is_policy = learner_act(table, s, mode, temperature, epsilon, learner_rng.random())
                s_next, r, terminated = env_step(env_state, a, env_params, env_rng)
                t += 1
                total += r
                if terminated:
                    outcome = TERMINATED
                elif t >= max_episode_steps:
                    outcome = TRUNCATED
                updates += learner_step(
                    table, learner_state, 0, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour
                )
                s = s_next
            returns[episode] = total
            lengths[episode] = t
            if score:
                squared = 0.0
                for i in range(1, table.shape[0] - 1):
                    squared += (table[i, 0] - reference[i]) ** 2
                errors[episode] = math.sqrt(squared / (table.shape[0] - 2))
            s = env_reset(env_state, env_params, env_rng)
        return updates

    return run_episodes


def episodic_loop(reset: Callable, step: Callable, step_function: Callable, act_function: Callable) -> Callable:
    """The compiled loop for one domain (``reset``, ``step``) and one learner; cached on disk."""
    return bind(episodic_loop_factory, learner_step=step_function, learner_act=act_function,
                env_reset=reset, env_step=step)


def empty_reference() -> np.ndarray:
    """The ``reference`` of a domain scored by return only (no RMS error)."""
    return np.zeros(0)

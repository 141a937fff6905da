"""The compiled half of ``TabularAlgorithm.learn()``: what one step of the SB3 loop hands to numba.

A :class:`LearnLoop` holds, for one ``learn()`` call, everything the compiled batch functions read
and write (the table, the learner state, the learner's generator, the current states, the chosen
actions and their policy flags, the log counters). Handing numba one such object costs one pointer
read; handing it the pieces costs one conversion per array (~45 ns each, ~0.5 us for a trace set
of nine arrays) on every call, twice a step.

Per step the SB3 loop makes two calls:

- the loop of :func:`act_batch` (bound per ``act_function``): one uniform per env from the
  learner's generator (``Generator.random``, the draws ``rng.random(n_envs)`` would give), the
  class's act function on ``states``, into ``actions`` and ``policy_flags``;
- the loop of :func:`step_batch` (bound per ``step_function``): checks the step (finite rewards,
  states in range), then the class's step function for env 0, 1, ... in order, with the behaviour
  policy that chose the actions, then ``states <- new_states``.

Both are bound with :func:`sb3_traces.compiled.binding.bind` and cached on disk.
"""

from __future__ import annotations

from typing import Callable

import numba
import numpy as np
from numba.core import types
from numba.experimental import structref

from sb3_traces.compiled.behaviour import Behaviour
from sb3_traces.compiled.binding import bind

#: what :func:`step_batch` returns instead of an update count when the step's data is invalid
INVALID_STEP = -1
#: entries of ``LearnLoop.stats``: counters since the last log dump (the first LOG_COUNTERS), then
#: the same three counts since the exploration monitor's window began (``exploration_monitor.py``)
NON_POLICY, ACTIONS, UPDATES, ACTIVE_SUM, WINDOW_NON_POLICY, WINDOW_ACTIONS, WINDOW_UPDATES = range(7)
LOG_COUNTERS, N_COUNTERS = 4, 7


@structref.register
class LearnLoopType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class LearnLoop(structref.StructRefProxy):
    """What the compiled calls of one ``learn()`` read and write (see the module docstring).

    :param table: the policy's ``learning_table``
    :param learner_state: the algorithm's learner state
    :param rng: the learner's generator (driven in place, as numpy would)
    :param states: the current table rows, one per env (copied)
    :param stats: the counters (float64[N_COUNTERS]: non-policy actions, actions, updates, active pairs
        since the last log dump; non-policy actions, actions, updates since the monitor's window began)
    :param n_states: rows of the table (the range check of the next states)
    :param mode: the exploration mode
    :param gamma: the discount factor
    """

    def __new__(cls, table, learner_state, rng, states, stats, n_states, mode, gamma):
        n_envs = states.shape[0]
        return _new_learn_loop(
            table, learner_state, rng, np.array(states, dtype=np.int64), np.zeros(n_envs, dtype=np.int64),
            np.zeros(n_envs, dtype=np.bool_), stats, int(n_states), int(mode), float(gamma),
        )

    @property
    def states(self) -> np.ndarray:
        return _loop_states(self)

    @property
    def actions(self) -> np.ndarray:
        return _loop_actions(self)

    @property
    def policy_flags(self) -> np.ndarray:
        return _loop_policy_flags(self)


_FIELDS = ["table", "learner_state", "rng", "states", "actions", "policy_flags", "stats", "n_states", "mode", "gamma"]
structref.define_constructor(LearnLoop, LearnLoopType, _FIELDS)
structref.define_boxing(LearnLoopType, LearnLoop)


@numba.njit(cache=True)
def _new_learn_loop(table, learner_state, rng, states, actions, policy_flags, stats, n_states, mode, gamma):
    return LearnLoop(table, learner_state, rng, states, actions, policy_flags, stats, n_states, mode, gamma)


@numba.njit(cache=True)
def _loop_states(loop):
    return loop.states


@numba.njit(cache=True)
def _loop_actions(loop):
    return loop.actions


@numba.njit(cache=True)
def _loop_policy_flags(loop):
    return loop.policy_flags


def act_batch(learner_act):
    """The loop ``actions[i], policy_flags[i] = learner_act(table, states[i], mode, T, epsilon, u_i)``
    for every env ``i``, ``u_i`` the next uniform of the learner's generator.

    :param learner_act: the class's compiled ``act_function``
    """

    def act_envs(loop, temperature, epsilon):
        table, states, actions, policy_flags, rng = loop.table, loop.states, loop.actions, loop.policy_flags, loop.rng
        mode = loop.mode
        for i in range(states.shape[0]):
            actions[i], policy_flags[i] = learner_act(table, states[i], mode, temperature, epsilon, rng.random())

    return act_envs


def step_batch(learner_step, learner_active_pairs):
    """The loop running ``learner_step`` for env 0, 1, ... in order (one learner state per env, one
    shared table), then ``states <- new_states`` (the rows the next actions are chosen in).

    It first checks the whole step (finite rewards, next states in ``[0, n_states)``) and returns
    ``INVALID_STEP`` without touching anything if it is wrong; else the table entries updated.

    :param learner_step: the class's compiled ``step_function``
    :param learner_active_pairs: compiled ``(learner_state, e) -> float``, the active pairs of env
        ``e`` after its step (the log's mean trace length; ``no_active_pairs`` for a learner without traces)
    """

    def step_envs(loop, rewards, outcomes, next_states, new_states, beta, temperature, epsilon):
        n_states = loop.n_states
        for e in range(next_states.shape[0]):
            if not np.isfinite(rewards[e]) or not (0 <= next_states[e] < n_states):
                return INVALID_STEP
        table, learner_state, states, actions, policy_flags = (
            loop.table, loop.learner_state, loop.states, loop.actions, loop.policy_flags
        )
        gamma = loop.gamma
        behaviour = Behaviour(loop.mode, temperature, epsilon)
        updates = 0
        non_policy = 0
        active = 0.0
        for e in range(states.shape[0]):
            updates += learner_step(
                table, learner_state, e, states[e], actions[e], policy_flags[e], np.float64(rewards[e]), outcomes[e],
                next_states[e], beta, gamma, behaviour,
            )
            if not policy_flags[e]:
                non_policy += 1
            active += learner_active_pairs(learner_state, e)
        for e in range(states.shape[0]):
            states[e] = new_states[e]
        stats = loop.stats
        stats[NON_POLICY] += non_policy
        stats[ACTIONS] += states.shape[0]
        stats[UPDATES] += updates
        stats[ACTIVE_SUM] += active
        stats[WINDOW_NON_POLICY] += non_policy
        stats[WINDOW_ACTIONS] += states.shape[0]
        stats[WINDOW_UPDATES] += updates
        return updates

    return step_envs


@numba.njit(cache=True, _nrt=False)
def no_active_pairs(learner_state, e):
    """``learner_active_pairs`` of a learner without trace sets: nothing to count."""
    return 0.0


def compiled_act_batch(act_function: Callable, loop: LearnLoop) -> Callable:
    """Entry point of :func:`act_batch` bound to ``act_function``, for ``loop``'s types.

    Calling the entry point skips numba's per-call typing of the arguments: the caller keeps the
    types fixed.
    """
    act = bind(act_batch, learner_act=act_function)
    return act.compile((numba.typeof(loop), numba.float64, numba.float64))


def compiled_step_batch(
    step_function: Callable, active_pairs: Callable, loop: LearnLoop, rewards, outcomes, next_states, new_states
) -> Callable:
    """Entry point of :func:`step_batch` bound to ``step_function`` and ``active_pairs``, for these
    argument types (as above)."""
    step = bind(step_batch, learner_step=step_function, learner_active_pairs=active_pairs)
    types_ = (numba.typeof(loop), *(numba.typeof(value) for value in (rewards, outcomes, next_states, new_states)))
    return step.compile((*types_, numba.float64, numba.float64, numba.float64))

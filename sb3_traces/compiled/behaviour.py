"""The behaviour policy, as the step contract hands it to a learner.

Every tabular learner's compiled ``step(table, state, e, s, a, is_policy, r, outcome, s_next, beta,
gamma, behaviour)`` receives the policy that chose ``a``: its exploration ``mode`` (the constants of
``common/action_selection.py``) and that mode's parameters, exactly as the learner's
``act(table, s, mode, temperature, epsilon, u)`` was called. A learner whose target needs the
behaviour policy (Expected SARSA's expectation over the next action, tree backup's weights)
reads it here; the others ignore it.
"""

from __future__ import annotations

from typing import NamedTuple


class Behaviour(NamedTuple):
    """The exploration that chose the step's action (a numba-compatible named tuple)."""

    #: BOLTZMANN, EPSILON_GREEDY or GREEDY (``common/action_selection.py``)
    mode: int
    #: the Boltzmann temperature T (read in BOLTZMANN mode)
    temperature: float
    #: the exploration probability (read in EPSILON_GREEDY mode)
    epsilon: float

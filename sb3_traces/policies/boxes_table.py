"""The BOXES policy: life and usage statistics per box and action (Michie & Chambers 1968), and
the decision each box holds while the cart stays in it.

A box decides its action once, on entry, and holds it for the whole visit (each box's "demon"
decides when the state enters it). The values change only at the end of a trial, so only a tie
(a box never tried) could change the action inside a visit; the held decision keeps the tie-break
drawn on entry. ``held[s]`` is the action box ``s`` holds, -1 when none: ``boxes_act`` sets it on
entry (when it breaks a tie), and the learner's step releases it when the state leaves the box or
the trial ends (``common/box_visits.py``). **Interpretation:** with several envs sharing one table, a
box's held tie-break is shared by the envs in it and released when any of them leaves.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any, ClassVar

import numba
import numpy as np
import torch as th
from gymnasium import spaces

from sb3_traces.common.action_selection import GREEDY
from sb3_traces.common.memory import check_allocation
from sb3_traces.policies.table_policy import TablePolicy

BoxesTable = namedtuple("BoxesTable", "life usage totals constants held")
BoxesTable.__doc__ = (
    "Numpy views of life L and usage U (n_states, n_actions), the global totals [GL, GU], the "
    "constants [dk, K, C0, C1], and the action each box holds for the current visit (-1: none)."
)
DK, K, C0, C1 = range(4)


@numba.njit(cache=True, _nrt=False)
def boxes_value(table, s, b):
    """``(L + K target) / (U + K)`` with ``target = C0 + C1 GL / GU`` (``C0`` before any trial)."""
    constants, totals = table.constants, table.totals
    target = constants[C0]
    if totals[1] > 0.0:
        target += constants[C1] * totals[0] / totals[1]
    return (table.life[s, b] + constants[K] * target) / (table.usage[s, b] + constants[K])


@numba.njit(cache=True, _nrt=False)
def boxes_act(table, s, mode, temperature, epsilon, u):
    """BOXES' ``act_function``: the action of largest value in box ``s``, always a policy action.

    **Interpretation:** a tie (e.g. a box never tried) is broken on entry by ``u``, uniformly among
    the tied actions, and the choice is held until the state leaves the box (``held``), so a box
    decides once per visit; GREEDY mode (``deterministic=True``) takes the first tied action and
    holds nothing. ``temperature`` and ``epsilon`` are unused: BOXES explores only through the
    optimism of untried actions (value = target).
    """
    n_actions = table.life.shape[1]
    best = boxes_value(table, s, 0)
    first = 0
    n_best = 1
    for b in range(1, n_actions):
        value = boxes_value(table, s, b)
        if value > best:
            best, first, n_best = value, b, 1
        elif value == best:
            n_best += 1
    if n_best == 1 or mode == GREEDY:
        return first, True
    held = table.held[s]
    if held >= 0 and boxes_value(table, s, held) == best:
        return held, True
    pick = min(int(u * n_best), n_best - 1)
    for b in range(n_actions):
        if boxes_value(table, s, b) == best:
            if pick == 0:
                table.held[s] = b
                return b, True
            pick -= 1
    return first, True  # unreachable


class BoxesTablePolicy(TablePolicy):
    """Policy of BOXES: life ``L`` and usage ``U`` per (box, action) and the global totals
    ``[GL, GU]``, torch parameters (saved by SB3); ``learning_table`` is their live numpy views with
    the constants. ``q_table`` is the value ``(L + K target) / (U + K)`` it acts greedily on.

    :param observation_space: Discrete or MultiDiscrete observation space (the boxes)
    :param action_space: Discrete action space
    :param lr_schedule: unused (kept for SB3's policy signature)
    :param dk: the forgetting factor applied to every statistic at each trial end
    :param k: the weight K of the global target in a box's value
    :param c0: the target's offset C0
    :param c1: the target's weight C1 of the mean trial length GL / GU
    :param seed: seed of the generator used by ``predict(..., deterministic=False)`` (ties)
    """

    act_function: ClassVar = boxes_act

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Any = None,
        dk: float = 0.99,
        k: float = 20.0,
        c0: float = 0.0,
        c1: float = 1.0,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, seed=seed)
        shape = (self.encoder.n_states, self.n_actions)
        check_allocation(2 * int(np.prod(shape)) * 8, f"BOXES statistics of {shape[0]:,} boxes x {shape[1]} actions")
        self.life = th.nn.Parameter(th.zeros(shape, dtype=th.float64), requires_grad=False)
        self.usage = th.nn.Parameter(th.zeros(shape, dtype=th.float64), requires_grad=False)
        self.totals = th.nn.Parameter(th.zeros(2, dtype=th.float64), requires_grad=False)
        self.dk, self.k, self.c0, self.c1 = float(dk), float(k), float(c0), float(c1)
        self._constants = np.array([self.dk, self.k, self.c0, self.c1])
        self._held = np.full(shape[0], -1, dtype=np.int64)

    def release_decisions(self) -> None:
        """Every box holds no decision (a new run of trials starts; not saved with the model)."""
        self._held.fill(-1)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(dk=self.dk, k=self.k, c0=self.c0, c1=self.c1)
        return data

    @property
    def learning_table(self) -> BoxesTable:
        """``(L, U, [GL, GU], [dk, K, C0, C1], held)``, the first three sharing memory with the parameters."""
        return BoxesTable(
            self.life.data.numpy(), self.usage.data.numpy(), self.totals.data.numpy(), self._constants, self._held
        )

    def act(self, states: np.ndarray, deterministic: bool, uniforms: np.ndarray | None = None):
        """As :meth:`TablePolicy.act`, and without touching the decisions held by the learning run:
        ``predict`` evaluates, it does not enter boxes."""
        held = self._held.copy()
        try:
            return super().act(states, deterministic, uniforms)
        finally:
            self._held[:] = held

    @property
    def q_table(self) -> np.ndarray:
        """The values ``(L + K target) / (U + K)`` (n_states, n_actions), a fresh array."""
        table = self.learning_table
        gl, gu = table.totals
        target = self.c0 + (self.c1 * gl / gu if gu > 0 else 0.0)
        return (table.life + self.k * target) / (table.usage + self.k)

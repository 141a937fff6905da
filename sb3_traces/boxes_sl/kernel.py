"""Sammut & Law's BOXES as one compiled step function (a documented reading; docs/algorithms.md).

The paper's BOXES was Sammut & Law's variant ("simpler, and fewer trials to learn" than Michie &
Chambers'; Law's 1992 thesis, Sammut 1994, "Recent progress with BOXES"). Neither text is at hand;
this follows their public descriptions, and every detail they leave open is marked as ours:

- **Per-step statistics.** Every step in box ``s`` with action ``a`` adds 1 to the trial's count
  n(s, a) and the step's time t (steps since the trial began) to its time sum (the classic counts
  entries, not steps).
- **Only the boxes entered forget.** At a failure after T_f steps, for every box entered in the
  trial (both its actions) ``L <- dk L, U <- dk U``, then for every pair used
  ``L += n T_f - sum t``, ``U += n``; boxes not entered keep their statistics (the classic ages
  every box at every failure). The global ``GL <- dk GL + T_f, GU <- dk GU + 1`` as the classic.
- **Decisions.** **Interpretation:** the value is the classic's ``(L + K target) / (U + K)``, target
  ``C0 + C1 GL / GU`` (the descriptions give no other); the higher value wins, ties at random, and a
  box decides once on entry (``policies/boxes_table.py``), as the classic here.
- **Random starts.** Trials start from a random position: that is the environment's (``start_state=
  "random"`` of the cart-pole envs), not the learner's.
- **Truncation (interpretation):** a trial cut by a time limit did not fail: no update, as the
  classic's.

The reward check is the classic's (``boxes/kernel.py``): BOXES learns from trial length only.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from sb3_traces.boxes.kernel import boxes_add_trial, boxes_check_reward, boxes_end_trial
from sb3_traces.common.box_visits import boxes_release
from sb3_traces.common.eligibility_traces import eligibility_list
from sb3_traces.common.memory import check_allocation
from sb3_traces.common.traces import CONTINUING, TERMINATED
from sb3_traces.policies.boxes_table import DK

SammutLawState = namedtuple(
    "SammutLawState",
    "n_decisions time_sum listed active n_active clock last_pair step_reward step_reward_seen box_forgot",
)
SammutLawState.__doc__ = (
    "Per-env memory of the current trial: steps per pair (count, sum of times), the list of pairs used, "
    "the trial clock, the per-step reward seen, and which boxes already forgot at this failure."
)


def allocate_sammut_law_state(n_envs: int, n_states: int, n_actions: int) -> SammutLawState:
    """An empty trial record for ``n_envs`` environments (MemoryError, with the size, if it would not fit)."""
    n_pairs = n_states * n_actions
    check_allocation(n_envs * (n_pairs * 25 + n_states), f"BOXES trial records of {n_envs} env(s) x {n_pairs:,} pairs")
    return SammutLawState(
        n_decisions=np.zeros((n_envs, n_pairs)),
        time_sum=np.zeros((n_envs, n_pairs)),
        listed=np.zeros((n_envs, n_pairs), dtype=np.bool_),
        active=np.zeros((n_envs, n_pairs), dtype=np.int64),
        n_active=np.zeros(n_envs, dtype=np.int64),
        clock=np.zeros(n_envs, dtype=np.int64),
        last_pair=np.full(n_envs, -1, dtype=np.int64),
        step_reward=np.zeros(n_envs),
        step_reward_seen=np.zeros(n_envs, dtype=np.bool_),
        box_forgot=np.zeros((n_envs, n_states), dtype=np.bool_),
    )


@numba.njit(cache=True, _nrt=False)
def sammut_law_learn_from_failure(table, tr, e):
    """The end-of-trial update after a failure at ``T_f = clock``; returns the pairs updated."""
    dk = table.constants[DK]
    life, usage = table.life, table.usage
    n_actions = life.shape[1]
    for i in range(tr.n_active[e]):  # every box entered forgets, once
        s = tr.active[e, i] // n_actions
        if not tr.box_forgot[e, s]:
            tr.box_forgot[e, s] = True
            for b in range(n_actions):
                life[s, b] *= dk
                usage[s, b] *= dk
    for i in range(tr.n_active[e]):
        tr.box_forgot[e, tr.active[e, i] // n_actions] = False
    return boxes_add_trial(table, tr, e)


@numba.njit(cache=True, _nrt=False)
def sammut_law_step(table, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """One environment step in env ``e`` (``is_policy``, ``beta``, ``gamma`` are unused).

    Returns the number of (box, action) statistics updated with a trial's steps.
    """
    boxes_check_reward(tr, e, r, outcome)
    pair = s * table.life.shape[1] + a
    eligibility_list(tr, e, pair)
    tr.n_decisions[e, pair] += 1.0
    tr.time_sum[e, pair] += tr.clock[e]
    tr.last_pair[e] = pair
    tr.clock[e] += 1
    updates = 0
    if outcome == TERMINATED:
        updates = sammut_law_learn_from_failure(table, tr, e)
    if outcome != CONTINUING:
        boxes_end_trial(tr, e)
    boxes_release(table, s, outcome, s_next)
    return updates

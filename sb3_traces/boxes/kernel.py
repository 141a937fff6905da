"""BOXES (Michie & Chambers 1968) as one compiled step function (docs/algorithms.md, "Baselines").

During a trial each env records, per (box, action), its decisions: their number n and the sum of
their times t_i (steps since the trial began). A decision is made on entering a box (the classic's
"demon" of the box chooses on entry) and held for the visit (``policies/boxes_table.py``), so it is
counted once per entry; the step releases the held decision when the state leaves the box.
At a failure (``terminated``) after T_f steps, for every box and action::

    L <- dk L + sum_i (T_f - t_i),  U <- dk U + n     (n = 0 for the ones not used: decay only)
    GL <- dk GL + T_f,  GU <- dk GU + 1               (target = C0 + C1 GL / GU, in the policy)

**Interpretation:** every statistic ages by dk at each failure, whether its box was visited or not.
With several envs, each env's failures update the one shared table.
**Truncation (interpretation):** a trial cut by a time limit did not fail, so its length is not a
life: its records are dropped with no update, as the classic ends learning when a trial balances.

BOXES learns from trial length, not from rewards; the rewards are only checked to make sense for it
(a failure-avoidance task): a fixed reward >= 0 before the end of a trial (0 as pole.c, or +1 per
step as gymnasium's CartPole) and a final reward not above it. Anything else raises ValueError.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from sb3_traces.common.box_visits import boxes_release
from sb3_traces.common.eligibility_traces import eligibility_list
from sb3_traces.common.memory import check_allocation
from sb3_traces.common.traces import CONTINUING, TERMINATED
from sb3_traces.policies.boxes_table import DK

BoxesState = namedtuple(
    "BoxesState", "n_decisions time_sum listed active n_active clock last_pair step_reward step_reward_seen"
)
BoxesState.__doc__ = (
    "Per-env BOXES memory of the current trial: decisions per pair (count, sum of times), the list of "
    "pairs decided on, the trial clock, the last pair decided on, and the per-step reward seen."
)

_WHICH_ALGORITHMS = " QLearning, PTrace, QTrace, CTrace, AHC, SarsaLambda or QLambda learn from such rewards."
NEGATIVE_STEP_REWARD = (
    "BOXES learns to make trials last, but this environment gave a negative reward before the end of a "
    "trial, so a longer trial is worse (e.g. a cost per step to a goal). BOXES needs a failure-avoidance "
    "task: r = 0 (or a fixed positive reward) per step and the failure as termination." + _WHICH_ALGORITHMS
)
VARYING_STEP_REWARD = (
    "BOXES learns from trial length only, but this environment's rewards before the end of a trial vary, so "
    "the length is not what they reward." + _WHICH_ALGORITHMS
)
SUCCESS_TERMINAL_REWARD = (
    "BOXES treats termination as failure, but this environment ended a trial with a reward above its "
    "per-step reward: a success signal (or mixed-sign outcomes), which BOXES cannot learn from." + _WHICH_ALGORITHMS
)


def allocate_boxes_state(n_envs: int, n_pairs: int) -> BoxesState:
    """An empty BOXES trial record for ``n_envs`` environments over ``n_pairs`` (box, action) pairs
    (MemoryError, with the size, if it would not fit)."""
    check_allocation(n_envs * n_pairs * 25, f"BOXES trial records of {n_envs} env(s) x {n_pairs:,} pairs")
    return BoxesState(
        n_decisions=np.zeros((n_envs, n_pairs)),
        time_sum=np.zeros((n_envs, n_pairs)),
        listed=np.zeros((n_envs, n_pairs), dtype=np.bool_),
        active=np.zeros((n_envs, n_pairs), dtype=np.int64),
        n_active=np.zeros(n_envs, dtype=np.int64),
        clock=np.zeros(n_envs, dtype=np.int64),
        last_pair=np.full(n_envs, -1, dtype=np.int64),
        step_reward=np.zeros(n_envs),
        step_reward_seen=np.zeros(n_envs, dtype=np.bool_),
    )


@numba.njit(cache=True, _nrt=False)
def boxes_check_reward(tr, e, r, outcome):
    """Raise ValueError if the reward of this step makes trial length a meaningless objective."""
    if outcome == TERMINATED:
        level = tr.step_reward[e] if tr.step_reward_seen[e] else 0.0
        if r > level:
            raise ValueError(SUCCESS_TERMINAL_REWARD)
        return
    if r < 0.0:
        raise ValueError(NEGATIVE_STEP_REWARD)
    if not tr.step_reward_seen[e]:
        tr.step_reward[e] = r
        tr.step_reward_seen[e] = True
    elif r != tr.step_reward[e]:
        raise ValueError(VARYING_STEP_REWARD)


@numba.njit(cache=True, _nrt=False)
def boxes_end_trial(tr, e):
    """Forget the trial's decisions and restart its clock."""
    for i in range(tr.n_active[e]):
        pair = tr.active[e, i]
        tr.n_decisions[e, pair] = 0.0
        tr.time_sum[e, pair] = 0.0
        tr.listed[e, pair] = False
    tr.n_active[e] = 0
    tr.clock[e] = 0
    tr.last_pair[e] = -1


@numba.njit(cache=True, _nrt=False)
def boxes_add_trial(table, tr, e):
    """Credit the failed trial (length ``T_f = clock``) to every (box, action) used in it, each
    decision at time ``t`` adding ``T_f - t`` to life and 1 to usage, and fold the trial into the
    global totals; returns the pairs updated. Forgetting is the caller's (the readings differ)."""
    dk = table.constants[DK]
    life, usage, totals = table.life, table.usage, table.totals
    n_actions = life.shape[1]
    trial_length = float(tr.clock[e])
    for i in range(tr.n_active[e]):
        pair = tr.active[e, i]
        s = pair // n_actions
        a = pair - s * n_actions
        life[s, a] += tr.n_decisions[e, pair] * trial_length - tr.time_sum[e, pair]
        usage[s, a] += tr.n_decisions[e, pair]
    totals[0] = dk * totals[0] + trial_length
    totals[1] = dk * totals[1] + 1.0
    return tr.n_active[e]


@numba.njit(cache=True, _nrt=False)
def boxes_learn_from_failure(table, tr, e):
    """The end-of-trial update after a failure at trial length ``T_f = clock``: every statistic
    forgets by ``dk``, then the trial is added; returns pairs updated."""
    dk = table.constants[DK]
    life, usage = table.life, table.usage
    life *= dk
    usage *= dk
    return boxes_add_trial(table, tr, e)


@numba.njit(cache=True, _nrt=False)
def boxes_step(table, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
    """One environment step of BOXES in env ``e`` (``is_policy``, ``beta``, ``gamma`` are unused).

    Returns the number of (box, action) statistics updated with a trial's decisions.
    """
    boxes_check_reward(tr, e, r, outcome)
    pair = s * table.life.shape[1] + a
    if pair != tr.last_pair[e]:  # entering a box: a decision at t = clock
        eligibility_list(tr, e, pair)
        tr.n_decisions[e, pair] += 1.0
        tr.time_sum[e, pair] += tr.clock[e]
        tr.last_pair[e] = pair
    tr.clock[e] += 1
    updates = 0
    if outcome == TERMINATED:
        updates = boxes_learn_from_failure(table, tr, e)
    if outcome != CONTINUING:
        boxes_end_trial(tr, e)
    boxes_release(table, s, outcome, s_next)
    return updates

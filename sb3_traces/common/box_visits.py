"""A BOXES box decides its action once per visit (Michie & Chambers 1968): the decision it holds
(``held``, set by the policy's ``boxes_act`` when it breaks a tie on entry) is released by the
learner's step when the visit ends. Shared by BOXES and Sammut & Law's BOXES."""

from __future__ import annotations

import numba

from sb3_traces.common.traces import CONTINUING


@numba.njit(cache=True, _nrt=False)
def boxes_release(table, s, outcome, s_next):
    """The visit to box ``s`` ends when the next state is another box or the trial ends: release
    its held decision (the next entry decides afresh)."""
    if s_next != s or outcome != CONTINUING:
        table.held[s] = -1

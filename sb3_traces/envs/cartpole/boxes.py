"""The 162 BOXES of Michie & Chambers as in Sutton's pole.c ``get_box`` (domain 1).

Ranges: x at -0.8, 0.8 m; x_dot at -0.5, 0.5 m/s; theta at -6, -1, 0, 1, 6 degrees; theta_dot at
-50, 50 deg/s, with pole.c's own literals for the angles. Box = x_range + 3 * x_dot_range
+ 9 * theta_range + 54 * theta_dot_range, as pole.c numbers them.

Signatures (numba ``@njit``)::

    cartpole_box(state: float64[4]) -> int           # 0..161, or -1 in the failure region (pole.c)
    cartpole_box_unchecked(state: float64[4]) -> int  # 0..161 always: pole.c without the -1

pole.c returns -1 once the state has failed; the gymnasium env instead terminates and gives
``cartpole_box_unchecked`` of the failed state: the outermost box on the side it failed.
"""

from __future__ import annotations

import numba

N_BOXES = 162
# pole.c's literals
ONE_DEGREE = 0.0174532
SIX_DEGREES = 0.1047192
TWELVE_DEGREES = 0.2094384
FIFTY_DEGREES = 0.87266


@numba.njit(cache=True, _nrt=False)
def cartpole_box_unchecked(state):
    """pole.c ``get_box`` without its failure test: always a box in 0..161."""
    x, x_dot, theta, theta_dot = state[0], state[1], state[2], state[3]
    if x < -0.8:
        box = 0
    elif x < 0.8:
        box = 1
    else:
        box = 2
    if x_dot < -0.5:
        pass
    elif x_dot < 0.5:
        box += 3
    else:
        box += 6
    if theta < -SIX_DEGREES:
        pass
    elif theta < -ONE_DEGREE:
        box += 9
    elif theta < 0.0:
        box += 18
    elif theta < ONE_DEGREE:
        box += 27
    elif theta < SIX_DEGREES:
        box += 36
    else:
        box += 45
    if theta_dot < -FIFTY_DEGREES:
        pass
    elif theta_dot < FIFTY_DEGREES:
        box += 54
    else:
        box += 108
    return box


@numba.njit(cache=True, _nrt=False)
def cartpole_box(state):
    """pole.c ``get_box``: -1 if ``|x| > 2.4`` or ``|theta| > 12`` degrees, else 0..161."""
    if state[0] < -2.4 or state[0] > 2.4 or state[2] < -TWELVE_DEGREES or state[2] > TWELVE_DEGREES:
        return -1
    return cartpole_box_unchecked(state)

"""A uniform grid over a 2-D box, as a compiled state encoder for the study's tabular variants.

The tabular learners need a ``Discrete`` observation; the study's two continuous domains
(puddle-world, mountain-car) give a 2-D point. ``grid_index_2d`` maps the point to the index of its
cell in an ``n0 x n1`` grid of equal cells over ``[low0, high0] x [low1, high1]``, row-major in the
first variable: ``index = cell0 * n1 + cell1``. Points on or past an edge go to the edge cell, so
every point has a cell. Being compiled and pure, the same encoder serves the gymnasium env and a
compiled sweep runner (docs/design.md, "One implementation of each rule"); it bins exactly as the
package's general Python wrapper ``sb3_traces.envs.DiscretizeObservation`` does (tested), which is
not callable from compiled code. The study envs encode their float64 state, whereas that wrapper
put in front of a Box env would see the float32 observation; the two can differ for a point within
float32 rounding of a cell edge.

Signatures::

    grid_cell(value, low, high, n) -> int            # 0 .. n-1
    grid_index_2d(v0, v1, low0, high0, n0, low1, high1, n1) -> int   # 0 .. n0*n1-1
    check_bins(bins) -> tuple[int, int]              # validates a user's ``bins`` argument
"""

from __future__ import annotations

import math

import numba


@numba.njit(cache=True)
def grid_cell(value: float, low: float, high: float, n: int) -> int:
    """Cell of ``value`` among ``n`` equal cells of ``[low, high]``, clipped to ``[0, n-1]``.

    The inner edges are ``k * step + low`` with ``step = (high - low) / n``, computed as
    ``numpy.linspace`` does, and a value on an edge belongs to the cell above it, so the result
    equals ``sb3_traces.envs.DiscretizeObservation``'s bin exactly (tested), not just up to rounding.

    :param value: the coordinate
    :param low: lower edge of the gridded range
    :param high: upper edge of the gridded range (``high > low``)
    :param n: number of cells
    :return: the cell index
    """
    step = (high - low) / n
    cell = int(math.floor((value - low) / step))
    cell = min(max(cell, 0), n - 1)
    while cell < n - 1 and value >= (cell + 1) * step + low:
        cell += 1
    while cell > 0 and value < cell * step + low:
        cell -= 1
    return cell


@numba.njit(cache=True)
def grid_index_2d(
    v0: float, v1: float, low0: float, high0: float, n0: int, low1: float, high1: float, n1: int
) -> int:
    """Flat index ``cell0 * n1 + cell1`` of the point ``(v0, v1)`` in an ``n0 x n1`` grid.

    :return: an index in ``0 .. n0 * n1 - 1``
    """
    return grid_cell(v0, low0, high0, n0) * n1 + grid_cell(v1, low1, high1, n1)


def check_bins(bins: object) -> tuple[int, int]:
    """Return ``bins`` as two positive ints, or raise a ValueError/TypeError naming the fix.

    :param bins: cells per dimension, e.g. ``(20, 20)``
    """
    try:
        n0, n1 = bins  # type: ignore[misc]
    except (TypeError, ValueError):
        raise TypeError(f"bins must be a pair of positive ints such as (20, 20), got {bins!r}") from None
    for n in (n0, n1):
        if isinstance(n, bool) or not hasattr(n, "__index__"):
            raise TypeError(f"bins must be a pair of positive ints such as (20, 20), got {bins!r}")
        if int(n) < 1:
            raise ValueError(f"bins must be a pair of positive ints such as (20, 20), got {bins!r}")
    return int(n0), int(n1)

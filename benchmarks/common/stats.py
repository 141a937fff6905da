"""Confidence intervals for the reports: Student-t 95 % intervals of a mean, Welch differences,
Wilson shares, order-statistic ranks of a median (no scipy needed).

``t_quantile`` inverts the t CDF by bisection; the CDF integrates the t density with Simpson's
rule on the finite substitution x = tan(u). Checked against tables (t_{0.975, 9} = 2.262157).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np


def t_cdf(x: float, df: int) -> float:
    """P(T <= x) for Student's t with ``df`` degrees of freedom."""
    if df < 1:
        raise ValueError(f"degrees of freedom must be >= 1, got {df}")
    log_norm = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)

    def density_in_u(u: float) -> float:  # t density at tan(u), times dx/du
        t = math.tan(u)
        return math.exp(log_norm - (df + 1) / 2 * math.log1p(t * t / df)) / math.cos(u) ** 2

    upper = math.atan(x)
    n = 2000  # even number of Simpson intervals over [0, atan(x)]
    h = upper / n
    total = density_in_u(0.0) + density_in_u(upper)
    total += sum((4 if i % 2 else 2) * density_in_u(i * h) for i in range(1, n))
    return 0.5 + total * h / 3


@lru_cache(maxsize=None)
def t_quantile(p: float, df: int) -> float:
    """The ``p`` quantile of Student's t (0.5 < p < 1), by bisection on :func:`t_cdf` (cached)."""
    if not 0.5 < p < 1.0:
        raise ValueError(f"p must be in (0.5, 1), got {p}")
    low, high = 0.0, 1.0
    while t_cdf(high, df) < p:
        high *= 2.0
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if t_cdf(middle, df) < p else (low, middle)
    return 0.5 * (low + high)


def mean_ci(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float]:
    """``(mean, half_width)`` of the two-sided Student-t interval; half-width NaN for one value."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        raise ValueError("mean_ci needs at least one value")
    mean = float(data.mean())
    if data.size == 1:
        return mean, float("nan")
    sem = float(data.std(ddof=1)) / math.sqrt(data.size)
    return mean, t_quantile(0.5 + confidence / 2, data.size - 1) * sem


def format_ci(values: Sequence[float], digits: int = 3, within: tuple[float, float] | None = None) -> str:
    """``"mean ± half-width"`` for a Markdown table.

    :param within: the range the quantity cannot leave (e.g. a payoff's); an interval reaching past it
        is shown clipped to it, ``"mean [low to high]"``, since no value outside can be meant
    """
    mean, half = mean_ci(values)
    if math.isnan(half):
        return f"{mean:.{digits}f}"
    if within is not None and (mean - half < within[0] or mean + half > within[1]):
        low, high = max(mean - half, within[0]), min(mean + half, within[1])
        return f"{mean:.{digits}f} [{low:.{digits}f} to {high:.{digits}f}]"
    return f"{mean:.{digits}f} ± {half:.{digits}f}"


def proportion_ci(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson's 95 % score interval ``(low, high)`` for a share of ``successes`` in ``n`` runs."""
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f"proportion_ci needs 0 <= successes <= n and n >= 1, got {successes} of {n}")
    share = successes / n
    centre = (share + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(share * (1 - share) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def difference_ci(a: Sequence[float], b: Sequence[float], confidence: float = 0.95) -> tuple[float, float]:
    """``(mean(a) - mean(b), half_width)`` of Welch's t interval (unequal variances; Welch-
    Satterthwaite degrees of freedom, rounded down). Half-width NaN with fewer than 2 values each."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    difference = float(x.mean() - y.mean())
    if x.size < 2 or y.size < 2:
        return difference, float("nan")
    vx, vy = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    if vx + vy == 0.0:
        return difference, 0.0
    df = (vx + vy) ** 2 / (vx**2 / (x.size - 1) + vy**2 / (y.size - 1))
    return difference, t_quantile(0.5 + confidence / 2, max(1, int(df))) * math.sqrt(vx + vy)


def order_statistic_rank(n: int, tail: float = 0.025) -> int:
    """The largest ``j`` (1-based) with ``P(Binomial(n, 1/2) < j) <= tail``: the 95 % interval of a
    median is ``x_(j) .. x_(n+1-j)`` (j = 6 of 20, 2 of 10); 0 when n is too small for one."""
    cumulative, j = 0.0, 0
    for k in range(n + 1):
        cumulative += math.comb(n, k) / 2.0**n
        if cumulative > tail:
            break
        j = k + 1
    return j


def significant(x: float) -> str:
    """Three significant digits, thousands separated, never in exponent form (1,990; 4.56; 0.00123)."""
    if x == 0.0 or not math.isfinite(x):
        return f"{x:g}"
    digits = 2 - math.floor(math.log10(abs(x)))
    return f"{round(x, digits):,.{max(digits, 0)}f}"

"""Learning times with censoring: medians as bounds, their order-statistic intervals, ratios.

A censored run stopped at a cap before any trial balanced the criterion; its learning time is
only known to exceed the trials it ran (a lower bound). A cell's median is then bracketed: with
every censored run at its lower bound (``low``) and at +infinity (``high``); the two agree when no
censored run falls at or below the middle. Its 95 % interval comes from order statistics (the
distribution-free interval of a median: ``x_(j) .. x_(n+1-j)`` with the binomial's 2.5 % tail), the
lower end from the lower bounds, the upper end infinite when it falls on a censored run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from benchmarks.common.stats import order_statistic_rank, significant


def lower_bounds(results: Iterable[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    """``(trials, censored)``: trials to criterion, or the trials a censored run ran (its lower bound)."""
    results = list(results)
    censored = np.array([bool(r["censored"]) for r in results])
    trials = np.array([float(r["trials"] if r["censored"] else r["trials_to_criterion"]) for r in results])
    return trials, censored


@dataclass(frozen=True)
class CensoredMedian:
    """A cell's median learning time under censoring (module docstring).

    :param low: median with censored runs at their lower bounds
    :param high: median with censored runs at +inf (inf when half or more are censored)
    :param ci_low: lower end of the 95 % interval (order statistics of the lower bounds)
    :param ci_high: upper end (inf when it falls on a censored run or n is too small)
    :param n: runs
    :param n_censored: censored runs
    :param caps: the caps that ended the censored runs (``stopped_by`` values)
    """

    low: float
    high: float
    ci_low: float
    ci_high: float
    n: int
    n_censored: int
    caps: tuple[str, ...] = ()

    @property
    def exact(self) -> bool:
        return self.low == self.high

    @property
    def censored(self) -> bool:
        """The median itself is unknown: only a lower bound."""
        return math.isinf(self.high)

    def text(self, interval: bool = True) -> str:
        """``"412 [300-520]"``, ``"≥ 167,000"`` (censored median), ``"412-530"`` (bracketed), with the
        censored share."""
        if self.censored:
            core = f"≥ {self.low:,.0f}"
        elif self.exact:
            core = f"{self.low:,.0f}"
        else:
            core = f"{self.low:,.0f}-{self.high:,.0f}"
        if interval and not self.censored and self.n >= 6:
            high = "∞" if math.isinf(self.ci_high) else f"{self.ci_high:,.0f}"
            core += f" [{self.ci_low:,.0f}-{high}]"
        return core + (f" ({self.n_censored}/{self.n} c)" if self.n_censored else "")


def censored_median(results: Iterable[dict[str, Any]]) -> CensoredMedian:
    """The median learning time of ``results`` (records' ``result`` dicts) with its bounds and interval."""
    results = list(results)
    if not results:
        raise ValueError("censored_median needs at least one run")
    trials, censored = lower_bounds(results)
    upper = np.where(censored, np.inf, trials)
    n = len(trials)
    j = order_statistic_rank(n)
    low_sorted, high_sorted = np.sort(trials), np.sort(upper)
    ci_low = float(low_sorted[j - 1]) if j else 0.0
    ci_high = float(high_sorted[n - j]) if j else math.inf
    caps = tuple(sorted({r["stopped_by"] for r in results if r["censored"] and "stopped_by" in r}))
    return CensoredMedian(float(np.median(trials)), float(np.median(upper)), ci_low, ci_high, n, int(censored.sum()), caps)


@dataclass(frozen=True)
class Ratio:
    """A ratio of two medians, bracketed: ``low`` <= ratio <= ``high`` (0 and inf: unbounded on that
    side), and a conservative 95 % range ``[ci_low, ci_high]`` from the two medians' intervals."""

    low: float
    high: float
    ci_low: float
    ci_high: float

    def text(self) -> str:
        if self.low == 0.0 and math.isinf(self.high):
            return "unknown (both censored)"
        if self.low == 0.0:
            return f"≤ {significant(self.high)}x"
        if math.isinf(self.high):
            return f"≥ {significant(self.low)}x"
        core = f"{significant(self.low)}x" if self.low == self.high else f"{significant(self.low)}-{significant(self.high)}x"
        high = "∞" if math.isinf(self.ci_high) else significant(self.ci_high)
        return f"{core} [{significant(self.ci_low)}-{high}]"


def _over(a: float, b: float) -> float:
    """``a / b`` with ``b = 0`` or ``a = inf`` giving inf."""
    return math.inf if b == 0.0 or math.isinf(a) else a / b


def ratio(a: CensoredMedian, b: CensoredMedian) -> Ratio:
    """``median(a) / median(b)``: ``[a.low / b.high, a.high / b.low]``; unbounded below when b's
    median is censored (it may be anything above its bound), above when a's is."""
    low = 0.0 if b.censored else a.low / b.high
    ci_low = 0.0 if math.isinf(b.ci_high) else a.ci_low / b.ci_high
    return Ratio(low, _over(a.high, b.low), ci_low, _over(a.ci_high, b.ci_low))


def quartile_ratio(results: Iterable[dict[str, Any]]) -> float:
    """Upper over lower quartile of the learning times (censored runs at +inf): the spread over seeds."""
    trials, censored = lower_bounds(results)
    upper = np.where(censored, np.inf, trials)
    q1, q3 = np.quantile(upper, [0.25, 0.75], method="lower")  # no interpolation towards a censored +inf
    return math.inf if math.isinf(q3) or q1 <= 0 else float(q3 / q1)

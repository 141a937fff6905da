"""The one verdict rule of every experiment's claims, applied by :func:`judge`.

A claim is about one quantity (a difference of means, a ratio of medians, a share, a spread) and
says on which side of a threshold it lies, or that it lies inside a band. Its verdict comes from
the 95 % interval of that quantity over the runs, never from a point estimate:

- **agrees**: the interval lies wholly on the claimed side (inside the claimed band);
- **disagrees**: the interval lies wholly on the other side (outside the band);
- **not separable**: the interval reaches both sides: these runs cannot tell the two apart;
- **cannot be judged**: the runs cannot decide at all: every run censored, nothing learnt, too few
  seeds for an interval. The caller says why; an interval open at both ends says it by itself.

Intervals (:class:`Interval`) are built here too, so that every report draws them the same way:

- :func:`mean_interval`: Student-t interval of a mean;
- :func:`difference_interval`: Welch's interval of ``mean(a) - mean(b)``;
- :func:`median_interval`: distribution-free order-statistic interval of a median; a censored run
  (known only to exceed its value) enters as its lower bound at the lower end and as +infinity at the
  upper end, so the upper end is left open (``inf``) where a censored run enters it;
- :func:`ratio_interval`: ``median(a) / median(b)`` from the two medians' order-statistic
  intervals, each at level ``sqrt(0.95)`` so that both hold together with 95 % (independent runs);
  a bound is left open (0 or ``inf``) where a censored run enters it.

Counting: a claim judged on the same runs twice is one piece of evidence. :func:`evidence_key`
names a set of runs by their results, and :func:`tally` counts verdicts per distinct set
(``"2 of 5 distinct run sets agree"``), so that a table of rows sharing runs is not read as more
evidence than it holds.

Use::

    from benchmarks.common.verdicts import judge, difference_interval
    diff = difference_interval(ctrace_scores, qlearning_scores)
    judge(diff, above=0.0)                       # claim: C-Trace scores higher
    judge(ratio_interval(ql, boxes), above=316, below=3162)    # claim: a ratio in a band
    judge(diff, above=0.0, cannot="every run censored")         # the runs cannot decide

Only numpy and :mod:`benchmarks.common.stats` are imported.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.common.stats import difference_ci, mean_ci, order_statistic_rank, significant

AGREES = "agrees"
DISAGREES = "disagrees"
NOT_SEPARABLE = "not separable"
CANNOT_BE_JUDGED = "cannot be judged"
#: every verdict, in the order reports list them
VERDICTS = (AGREES, DISAGREES, NOT_SEPARABLE, CANNOT_BE_JUDGED)
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """A 95 % interval ``[low, high]`` of a quantity with its point ``estimate``.

    ``low = -inf`` (or 0 for a ratio) and ``high = inf`` mean "open on that side". ``undecided``
    names why the runs give no interval at all (e.g. ``"too few seeds"``); :func:`judge` then says
    "cannot be judged".
    """

    estimate: float
    low: float
    high: float
    undecided: str = ""

    def text(self, digits: int | None = None, unit: str = "") -> str:
        """``"1.23 [0.5-2.4]"`` (``digits`` decimals, or three significant digits when None);
        ``"≥ 5"`` / ``"≤ 0.2"`` for a half-open interval around an estimate that is itself a bound."""
        def show(x: float) -> str:
            if math.isinf(x):
                return "∞" if x > 0 else "-∞"
            return significant(x) if digits is None else f"{x:,.{digits}f}"

        if self.undecided:
            return f"{show(self.estimate)}{unit} (no interval: {self.undecided})"
        return f"{show(self.estimate)}{unit} [{show(self.low)} to {show(self.high)}]"

    @property
    def open_both_ends(self) -> bool:
        return self.low in (-math.inf, 0.0) and math.isinf(self.high) and self.high > 0


def mean_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> Interval:
    """Student-t interval of the mean of ``values`` (one value: no interval, "too few seeds")."""
    mean, half = mean_ci(values, confidence)
    if math.isnan(half):
        return Interval(mean, -math.inf, math.inf, "too few seeds")
    return Interval(mean, mean - half, mean + half)


def difference_interval(a: Sequence[float], b: Sequence[float], confidence: float = CONFIDENCE) -> Interval:
    """Welch's interval of ``mean(a) - mean(b)`` (fewer than 2 values on a side: "too few seeds")."""
    if len(a) == 0 or len(b) == 0:
        raise ValueError("difference_interval needs at least one value on each side")
    difference, half = difference_ci(a, b, confidence)
    if math.isnan(half):
        return Interval(difference, -math.inf, math.inf, "too few seeds")
    return Interval(difference, difference - half, difference + half)


def median_interval(values: Sequence[float], censored: Sequence[bool] | None = None,
                    confidence: float = CONFIDENCE) -> Interval:
    """Order-statistic interval ``x_(j) .. x_(n+1-j)`` of the median of ``values``.

    :param values: one value per run; for a censored run its lower bound (e.g. the trials it ran)
    :param censored: per run, True when its value is only a lower bound; such a run counts as its
        bound at the lower end and as +inf at the upper end (the upper end is ``inf`` when it falls
        on one). The estimate is the median with censored runs at their bounds (a lower bound
        itself when half the runs or more are censored).
    :returns: ``undecided`` = "too few seeds" with fewer than 6 runs (no order statistic reaches
        95 %); with every run censored the interval is ``[lower bound, inf]``, still a bound
    """
    x = np.asarray(values, dtype=float)
    flags = np.zeros(x.size, dtype=bool) if censored is None else np.asarray(censored, dtype=bool)
    if x.size == 0 or flags.size != x.size:
        raise ValueError(f"median_interval needs one censored flag per value, got {x.size} values, {flags.size} flags")
    estimate = float(np.median(x))
    j = order_statistic_rank(x.size, (1.0 - confidence) / 2)
    if j == 0:
        return Interval(estimate, 0.0, math.inf, "too few seeds")
    upper = np.sort(np.where(flags, math.inf, x))
    return Interval(estimate, float(np.sort(x)[j - 1]), float(upper[x.size - j]))


def ratio_interval(a: Sequence[float], b: Sequence[float], a_censored: Sequence[bool] | None = None,
                   b_censored: Sequence[bool] | None = None, confidence: float = CONFIDENCE) -> Interval:
    """Interval of ``median(a) / median(b)`` for positive values (e.g. learning times), censoring respected.

    Each median's order-statistic interval is taken at level ``sqrt(confidence)``; when both hold
    (probability ``confidence`` for independent runs) the ratio lies in ``[a.low / b.high,
    a.high / b.low]``. The lower end is 0 (open) when b's upper end falls on a censored run, the
    upper end ``inf`` (open) when a's does. Every run of both sides censored: "cannot be judged".
    """
    level = math.sqrt(confidence)
    ma, mb = median_interval(a, a_censored, level), median_interval(b, b_censored, level)
    estimate = ma.estimate / mb.estimate if mb.estimate > 0 else math.inf
    if _all_censored(a_censored) and _all_censored(b_censored):
        return Interval(estimate, 0.0, math.inf, "every run censored on both sides")
    if "too few seeds" in (ma.undecided, mb.undecided):
        return Interval(estimate, 0.0, math.inf, "too few seeds")
    low = 0.0 if math.isinf(mb.high) else ma.low / mb.high
    high = math.inf if math.isinf(ma.high) or mb.low <= 0 else ma.high / mb.low
    return Interval(estimate, low, high)


def _all_censored(flags: Sequence[bool] | None) -> bool:
    return flags is not None and len(flags) > 0 and bool(np.all(flags))


@dataclass(frozen=True)
class Verdict:
    """A claim's verdict (one of :data:`VERDICTS`) and the interval (or reason) it rests on."""

    verdict: str
    interval: Interval | None = None
    reason: str = ""

    def __str__(self) -> str:
        return self.verdict if not self.reason else f"{self.verdict} ({self.reason})"


def judge(interval: Interval | None, above: float | None = None, below: float | None = None,
          cannot: str | None = None) -> Verdict:
    """The verdict on a claim about the quantity whose 95 % interval is ``interval``.

    :param above: the claim says the quantity is above this (e.g. ``0`` for "a beats b", ``1`` for a
        ratio "a slower than b")
    :param below: the claim says it is below this; with ``above`` too, the claim is the band
        ``above < quantity < below`` (agrees when the interval lies inside it, disagrees when the
        interval misses it wholly)
    :param cannot: why the runs cannot decide (all censored, nothing learnt, too few seeds); given,
        the verdict is "cannot be judged" whatever the interval
    """
    if above is None and below is None:
        raise ValueError("judge needs the claimed side: above=..., below=... or both (a band)")
    if above is not None and below is not None and not above < below:
        raise ValueError(f"a band needs above < below, got above={above}, below={below}")
    if cannot:
        return Verdict(CANNOT_BE_JUDGED, interval, cannot)
    if interval is None:
        return Verdict(CANNOT_BE_JUDGED, None, "no runs")
    if interval.undecided:
        return Verdict(CANNOT_BE_JUDGED, interval, interval.undecided)
    if interval.open_both_ends:
        return Verdict(CANNOT_BE_JUDGED, interval, "the interval is open at both ends")
    low, high = interval.low, interval.high
    if above is not None and below is not None:
        if above < low and high < below:
            return Verdict(AGREES, interval)
        if high < above or low > below:
            return Verdict(DISAGREES, interval)
        return Verdict(NOT_SEPARABLE, interval)
    if above is not None:
        return Verdict(AGREES if low > above else DISAGREES if high < above else NOT_SEPARABLE, interval)
    return Verdict(AGREES if high < below else DISAGREES if low > below else NOT_SEPARABLE, interval)


def evidence_key(results: Iterable[Any]) -> str:
    """A name for a set of runs by their results (order ignored): equal runs, equal keys."""
    rows = sorted(json.dumps(r, sort_keys=True, default=str) for r in results)
    return hashlib.sha256("\n".join(rows).encode()).hexdigest()[:16]


def tally(judged: Iterable[tuple[str, str, str]]) -> dict[str, int]:
    """Verdicts counted once per distinct (claim, evidence) pair.

    :param judged: ``(claim, evidence_key, verdict)`` per table row; rows with the same claim and
        evidence must carry the same verdict (the rule is a function of the runs)
    :returns: ``{verdict: count}`` for every verdict in :data:`VERDICTS`, plus ``"distinct"``
    """
    seen: dict[tuple[str, str], str] = {}
    for claim, key, verdict in judged:
        if verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {verdict!r}; expected one of {VERDICTS}")
        if seen.setdefault((claim, key), verdict) != verdict:
            raise ValueError(f"claim {claim!r} got two verdicts on the same runs: {seen[(claim, key)]!r}, {verdict!r}")
    counts = {v: sum(1 for x in seen.values() if x == v) for v in VERDICTS}
    return {**counts, "distinct": len(seen)}


def tally_text(counts: dict[str, int]) -> str:
    """``"3 of 12 distinct run sets agree, 2 disagree, 5 not separable, 2 cannot be judged"``."""
    parts = [f"{counts[AGREES]} of {counts['distinct']} distinct (claim, runs) pairs agree"]
    parts += [f"{counts[v]} {'disagree' if v == DISAGREES else v}" for v in VERDICTS[1:] if counts[v]]
    return ", ".join(parts)

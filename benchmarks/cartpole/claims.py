"""The paper's five claims for the noisy pole-and-cart, each measured and judged by the one
verdict rule (``benchmarks/common/verdicts.py``) per reading of the noise, noise model and temperature.

The claims (Pendrith & Ryan 1996, Sec. 5): (1) as noise rises 1-step QL's learning time is hit
hardest: at 8 % about three orders of magnitude slower than BOXES and two orders slower than the
others; (2) at 0 % the learning times of all are comparable; (3) the actual-return learners
(BOXES, P-Trace, Q-Trace) are more stable as noise rises, AHC has good medians but is sensitive
to initial conditions; (4) QL, Q-Trace and P-Trace have similar robustness, 10.1-11.9 at low
noise, falling to 0.4-1.1 (model 1) and 2.7-4.2 (model 2) at 8 %; BOXES is the least robust below
5 %, AHC lies between; (5) the two noise models give similar results.

Each claim is about a quantity with a 95 % interval: a ratio of median learning times
(order-statistic intervals, open where a censored run enters them, each median at the joint level
of the medians the ratio reads), a difference of mean robustness (Welch), a mean robustness
(Student t). The words are the paper's, the thresholds that make them quantities are ours:
"comparable" = the largest median within 10x the smallest; "about three (two) orders of magnitude"
= a ratio within half an order of 1,000 (100), i.e. 316-3,162 (32-316); "similar robustness" =
every pairwise difference of mean robustness within +-2 (of 20 restarts); "in the paper's range" =
the mean inside it; "similar results" of the two models = every learner's median within a factor
of 3 at every common level; "good medians" = below all but at most one other learner's at every
level; "sensitive to initial conditions" = the widest spread over seeds (upper over lower quartile)
at every level. A claim of several parts agrees when every part does (``verdicts.combine``). "BOXES"
in the claims is Sammut & Law's (the paper's); the classic is reported beside it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from benchmarks.cartpole.analysis import CensoredMedian, censored_median, lower_bounds, quartile_ratio
from benchmarks.cartpole.protocol import BOLTZMANN_LEARNERS, OWN_EXPLORATION, RESTARTS
from benchmarks.common.verdicts import (
    AGREES,
    DISAGREES,
    NOT_SEPARABLE,
    Interval,
    Verdict,
    combine,
    difference_interval,
    joint_level,
    judge,
    mean_interval,
    median_interval,
    product_interval,
    quantile_interval,
)

PAPER_BOXES = "boxes_sl"
#: the learners of the paper's claims ("the others" of claim 1: all but QL and BOXES)
PAPER_LEARNERS = ("boxes_sl", "ahc", "qlearning", "ptrace", "qtrace", "ctrace")
OTHERS = ("ahc", "ptrace", "qtrace", "ctrace")
ACTUAL_RETURN = ("boxes_sl", "ptrace", "qtrace")
SIMILAR_ROBUSTNESS = ("qlearning", "qtrace", "ptrace")
PAPER_ROBUSTNESS = {"low noise": (10.1, 11.9), "proportional": (0.4, 1.1), "normalised": (2.7, 4.2)}
COMPARABLE_FACTOR = 10.0
THREE_ORDERS = (10**2.5, 10**3.5)
TWO_ORDERS = (10**1.5, 10**2.5)
SIMILAR_MODELS_FACTOR = 3.0
SIMILAR_ROBUSTNESS_MARGIN = 2.0  # "similar robustness": means within 2 of 20 restarts
TOP_LEVEL = 0.08
LOW_NOISE = 0.01  # "low noise": levels up to 1 %
BOXES_BELOW = 0.05  # "least robust below 5 %"
NAMES = {"boxes_sl": "BOXES (S&L)", "boxes": "classic BOXES", "ahc": "AHC", "qlearning": "QL", "ptrace": "P-Trace",
         "qtrace": "Q-Trace", "ctrace": "C-Trace"}


def display(name: str) -> str:
    return NAMES.get(name, name)


@dataclass
class Condition:
    """The runs of one reading, start state and noise model: results per (learner, T) and level.

    :param temperatures: the T each Boltzmann learner is read at (its chosen T, or a variant's)
    """

    reading: str
    start_state: str
    model: str
    cells: dict[tuple[str, float | None], dict[float, list[dict[str, Any]]]]
    temperatures: dict[str, float] = field(default_factory=dict)

    def key(self, name: str) -> tuple[str, float | None]:
        return (name, None) if name in OWN_EXPLORATION else (name, self.temperatures[name])

    def results(self, name: str, level: float) -> list[dict[str, Any]]:
        return self.cells.get(self.key(name), {}).get(level, [])

    def median(self, name: str, level: float) -> CensoredMedian | None:
        results = self.results(name, level)
        return censored_median(results) if results else None

    def levels(self, name: str | None = None) -> list[float]:
        if name is not None:
            return sorted(self.cells.get(self.key(name), {}))
        return sorted({level for by_level in self.cells.values() for level in by_level})

    def has(self, names, levels) -> bool:
        return all(self.results(n, level) for n in names for level in levels)

    def robustness(self, name: str, levels) -> list[float]:
        return [float(r["robustness"]) for level in levels for r in self.results(name, level)]

    def at(self, temperatures: dict[str, float]) -> "Condition":
        """The same runs read with other temperatures for the Boltzmann learners."""
        return Condition(self.reading, self.start_state, self.model, self.cells, {**self.temperatures, **temperatures})

    @property
    def label(self) -> str:
        model = {"proportional": "model 1", "normalised": "model 2"}[self.model]
        start = "" if self.start_state == "random" else f", {self.start_state} start"
        return f"{self.reading}, {model}{start}"


def conditions(records: list[dict[str, Any]], chosen: dict[str, float]) -> dict[tuple[str, str, str], Condition]:
    """Group tabular records by (reading, start state, model); the learners at their chosen T. Each
    result keeps its run's seed (``"seed"``), so that equal runs under two labels are seen as one."""
    grouped: dict[tuple[str, str, str], Condition] = {}
    for record in records:
        s = record["key"]["settings"]
        env = s["env"]
        where = (s["reading"], env["start_state"], env["noise_model"])
        name = record["key"]["algorithm"]
        learner = (name, None) if name in OWN_EXPLORATION else (name, float(s["hyper"]["temperature"]))
        condition = grouped.setdefault(where, Condition(*where, {}, dict(chosen)))
        result = {**record["result"], "seed": record["key"]["seed"]}
        condition.cells.setdefault(learner, {}).setdefault(float(env["noise_level"]), []).append(result)
    return grouped


#: result fields that differ between two computations of the same run (timings)
TIMINGS = ("cpu_s", "elapsed_s")


def fingerprints(results: list[dict[str, Any]]) -> frozenset[str]:
    """The runs of ``results`` as canonical strings, timings left out: equal runs, equal strings."""
    return frozenset(json.dumps({k: v for k, v in r.items() if k not in TIMINGS}, sort_keys=True) for r in results)


@dataclass
class Claim:
    """One row of the claims table: the verdict (``verdicts.judge``) and the runs it rests on."""

    claim: str
    condition: str
    measured: str
    outcome: Verdict
    runs: frozenset[str] = frozenset()

    @property
    def verdict(self) -> str:
        return self.outcome.verdict

    def row(self) -> list[str]:
        return [self.claim, self.condition, self.measured, str(self.outcome)]


def _runs(condition: Condition, names, levels) -> frozenset[str]:
    return fingerprints([r for n in names for level in levels for r in condition.results(n, level)])


def _median(condition: Condition, name: str, level: float, confidence: float) -> Interval:
    """The interval of a cell's median learning time (censored runs at their bound, open above)."""
    trials, censored = lower_bounds(condition.results(name, level))
    return median_interval(trials, censored, confidence)


def _all_censored(condition: Condition, names, level: float) -> bool:
    return all(r["censored"] for n in names for r in condition.results(n, level))


def _times(r: Interval) -> str:
    return r.text(unit="x")


def _slowdown_over(condition: Condition, a: str, b: str, level: float) -> Interval:
    """``(a's median at level / at 0 %) / (b's median at level / at 0 %)``: four medians, jointly 95 %."""
    c = joint_level(4)
    return product_interval([_median(condition, a, level, c), _median(condition, b, 0.0, c)],
                            [_median(condition, a, 0.0, c), _median(condition, b, level, c)])


def _median_ratio(condition: Condition, a: str, b: str, level: float) -> Interval:
    c = joint_level(2)
    return product_interval([_median(condition, a, level, c)], [_median(condition, b, level, c)])


def _last_level_all_known(condition: Condition, names) -> float | None:
    known = [level for level in condition.levels() if level > 0
             and all((m := condition.median(n, level)) is not None and not m.censored for n in names)]
    return max(known) if known else None


def hit_hardest(condition: Condition) -> Claim | None:
    """(1a) As noise rises QL's learning time grows the most: QL's slowdown (median at 8 % over
    median at 0 %) over each other learner's, above 1."""
    names = [n for n in PAPER_LEARNERS if condition.levels(n)]
    if "qlearning" not in names or not condition.has(names, [0.0, TOP_LEVEL]):
        return None
    claim = "(1) as noise rises 1-step QL is hit hardest (its slowdown 0 → 8 % over each other's, above 1)"
    others = [n for n in names if n != "qlearning"]

    def over(level: float) -> dict[str, Interval]:
        return {n: _slowdown_over(condition, "qlearning", n, level) for n in others}

    at_top = over(TOP_LEVEL)
    measured = "QL's slowdown over: " + "; ".join(f"{display(n)}'s {_times(r)}" for n, r in at_top.items())
    last = _last_level_all_known(condition, names)
    if last is not None and last < TOP_LEVEL:
        measured += (f". At {last:.1%}, the last level where every median is known (not judged): "
                     + "; ".join(f"{display(n)}'s {_times(r)}" for n, r in over(last).items()))
    runs = _runs(condition, names, [0.0, TOP_LEVEL])
    if _all_censored(condition, names, TOP_LEVEL):
        return Claim(claim, condition.label, measured, judge(None, above=1.0, cannot="every run censored at 8 %"), runs)
    return Claim(claim, condition.label, measured, combine([judge(r, above=1.0) for r in at_top.values()]), runs)


def orders_at_top(condition: Condition) -> Claim | None:
    """(1b) At 8 % QL is ~1,000x slower than BOXES and ~100x slower than the others."""
    names = [PAPER_BOXES, "qlearning", *OTHERS]
    if not condition.has(names, [TOP_LEVEL]):
        return None
    claim = "(1) at 8 % QL is ~3 orders of magnitude slower than BOXES (316-3,162x), ~2 than the others (32-316x)"
    medians = {n: condition.median(n, TOP_LEVEL) for n in names}
    to_boxes = _median_ratio(condition, "qlearning", PAPER_BOXES, TOP_LEVEL)
    to_others = {n: _median_ratio(condition, "qlearning", n, TOP_LEVEL) for n in OTHERS}
    measured = (f"medians: " + ", ".join(f"{display(n)} {medians[n].text(interval=False)}" for n in names)
                + f". QL / BOXES {_times(to_boxes)}; " + "; ".join(f"QL / {display(n)} {_times(r)}" for n, r in to_others.items()))
    runs = _runs(condition, names, [TOP_LEVEL])
    if _all_censored(condition, names, TOP_LEVEL):
        return Claim(claim, condition.label, measured, judge(None, above=1.0, cannot="every run censored at 8 %"), runs)
    parts = [judge(to_boxes, above=THREE_ORDERS[0], below=THREE_ORDERS[1])]
    parts += [judge(r, above=TWO_ORDERS[0], below=TWO_ORDERS[1]) for r in to_others.values()]
    return Claim(claim, condition.label, measured, combine(parts), runs)


def comparable_at_zero(condition: Condition) -> Claim | None:
    """(2) At 0 % the learning times of all are comparable: the largest median over the smallest
    (every median at the joint level of all of them) below 10."""
    names = [n for n in PAPER_LEARNERS if condition.results(n, 0.0)]
    if len(names) < len(PAPER_LEARNERS):
        return None
    medians = {n: condition.median(n, 0.0) for n in names}
    level = joint_level(len(names))
    intervals = [_median(condition, n, 0.0, level) for n in names]
    estimate = max(m.low for m in medians.values()) / min(m.low for m in medians.values())
    low = max(1.0, max(i.low for i in intervals) / min(i.high for i in intervals))
    high = math.inf if any(i.low <= 0 for i in intervals) else max(i.high for i in intervals) / min(i.low for i in intervals)
    spread = Interval(estimate, low, high)
    measured = ", ".join(f"{display(n)} {m.text()}" for n, m in medians.items())
    classic = condition.median("boxes", 0.0)
    if classic is not None:
        measured += f" (classic BOXES {classic.text()})"
    measured += f"; largest / smallest median {_times(spread)}"
    return Claim("(2) at 0 % the learning times of all are comparable (largest / smallest median below 10)",
                 condition.label, measured, judge(spread, below=COMPARABLE_FACTOR), _runs(condition, names, [0.0]))


def actual_return_stable(condition: Condition) -> Claim | None:
    """(3a) BOXES, P-Trace and Q-Trace slow down less with noise than the 1-step TD learners (QL, AHC)."""
    names = [*ACTUAL_RETURN, "qlearning", "ahc"]
    if not condition.has(names, [0.0, TOP_LEVEL]):
        return None
    claim = ("(3) the actual-return learners (BOXES, P-Trace, Q-Trace) are more stable as noise rises "
             "(slowdown 0 → 8 % over QL's and over AHC's, below 1)")
    pairs = {(a, b): _slowdown_over(condition, a, b, TOP_LEVEL) for a in ACTUAL_RETURN for b in ("qlearning", "ahc")}
    measured = "slowdown over: " + "; ".join(f"{display(a)} / {display(b)} {_times(r)}" for (a, b), r in pairs.items())
    runs = _runs(condition, names, [0.0, TOP_LEVEL])
    if _all_censored(condition, names, TOP_LEVEL):
        return Claim(claim, condition.label, measured, judge(None, below=1.0, cannot="every run censored at 8 %"), runs)
    return Claim(claim, condition.label, measured, combine([judge(r, below=1.0) for r in pairs.values()]), runs)


def _spread(condition: Condition, name: str, level: float, confidence: float) -> Interval:
    """Upper over lower quartile of the learning times (censored runs open above), jointly ``confidence``."""
    trials, censored = lower_bounds(condition.results(name, level))
    each = 1.0 - (1.0 - confidence) / 2  # two quartiles of one sample: Bonferroni
    return product_interval([quantile_interval(trials, 0.75, censored, each)],
                            [quantile_interval(trials, 0.25, censored, each)])


def ahc_sensitive(condition: Condition) -> Claim | None:
    """(3b) AHC has good medians (below all but at most one other learner's) but the widest spread
    over seeds (upper / lower quartile), at every level where every learner's median is known."""
    names = [n for n in PAPER_LEARNERS if condition.levels(n)]
    if "ahc" not in names:
        return None
    others = [n for n in names if n != "ahc"]
    levels = [level for level in condition.levels("ahc") if condition.has(names, [level])
              and not any(condition.median(n, level).censored for n in names)]
    good, wide = [], []
    for level in levels:
        ratios = [_median_ratio(condition, "ahc", n, level) for n in others]
        below = sum(r.high < 1.0 and not r.undecided for r in ratios)
        above = sum(r.low > 1.0 and not r.undecided for r in ratios)
        outcome = AGREES if below >= len(others) - 1 else DISAGREES if above >= 2 else NOT_SEPARABLE
        good.append(Verdict(outcome))
        c = joint_level(2)
        wide.append(combine([judge(product_interval([_spread(condition, "ahc", level, c)],
                                                    [_spread(condition, n, level, c)]), above=1.0) for n in others]))
    spreads = {n: [quartile_ratio(condition.results(n, level)) for level in levels] for n in names}
    typical = {n: float(np.exp(np.mean(np.log(v)))) if (v := [x for x in s if math.isfinite(x)]) else math.inf
               for n, s in spreads.items()}

    def count(parts: list[Verdict]) -> str:
        return ", ".join(f"{sum(p.verdict == v for p in parts)} {v}" for v in (AGREES, DISAGREES, NOT_SEPARABLE)
                         if any(p.verdict == v for p in parts))

    claim = "(3) AHC has good medians but is sensitive to initial conditions (widest spread over seeds)"
    if not levels:
        return Claim(claim, condition.label, "no level where every learner's median is known",
                     judge(None, above=1.0, cannot="no level where every median is known"), _runs(condition, names, []))
    measured = (f"good medians, per level ({len(levels)}): {count(good)}; widest spread, per level: {count(wide)}. "
                "Spread over seeds (upper / lower quartile, geometric mean over levels): "
                + ", ".join(f"{display(n)} {typical[n]:.2g}" for n in names))
    return Claim(claim, condition.label, measured, combine(good + wide), _runs(condition, names, levels))


def _robustness(values: list[float]) -> Interval:
    """Mean robustness, its interval cut to the 0-20 a mean of restarts can take."""
    return mean_interval(values).clipped(0.0, RESTARTS)


def _robustness_difference(a: list[float], b: list[float]) -> Interval:
    return difference_interval(a, b).clipped(-RESTARTS, RESTARTS)


def _mean_text(values: list[float]) -> str:
    return _robustness(values).text(digits=1) if len(values) > 1 else f"{np.mean(values):.1f}"


def _nothing_learnt(condition: Condition, names, levels) -> bool:
    """Every run censored (each scores 0 robustness): no learner learnt anything to be robust with."""
    return all(_all_censored(condition, names, level) for level in levels)


def robustness_range(condition: Condition, where: str) -> Claim | None:
    """(4) QL, Q-Trace, P-Trace: similar robustness (every pairwise difference of means within
    ``SIMILAR_ROBUSTNESS_MARGIN``), each mean in the paper's range, at low noise / at 8 %."""
    levels = [level for level in condition.levels() if level <= LOW_NOISE] if where == "low noise" else [TOP_LEVEL]
    if not levels or not condition.has(SIMILAR_ROBUSTNESS, levels):
        return None
    paper = PAPER_ROBUSTNESS["low noise" if where == "low noise" else condition.model]
    values = {n: condition.robustness(n, levels) for n in SIMILAR_ROBUSTNESS}
    shown = "0-1 %" if where == "low noise" else "8 %"
    margin = SIMILAR_ROBUSTNESS_MARGIN
    differences = {(a, b): _robustness_difference(values[a], values[b])
                   for i, a in enumerate(SIMILAR_ROBUSTNESS) for b in SIMILAR_ROBUSTNESS[i + 1:]}
    measured = (f"mean robustness (of 20) at {shown}: " + ", ".join(f"{display(n)} {_mean_text(v)}" for n, v in values.items())
                + f"; paper {paper[0]}-{paper[1]}; differences: "
                + ", ".join(f"{display(a)} − {display(b)} {d.text(digits=1)}" for (a, b), d in differences.items()))
    claim = f"(4) QL, Q-Trace, P-Trace have similar robustness (within ±{margin:g}), {paper[0]}-{paper[1]} at {where}"
    runs = _runs(condition, SIMILAR_ROBUSTNESS, levels)
    if _nothing_learnt(condition, SIMILAR_ROBUSTNESS, levels):
        return Claim(claim, condition.label, measured, judge(None, above=0.0, cannot="nothing learnt: every run censored"), runs)
    parts = [judge(d, above=-margin, below=margin) for d in differences.values()]
    parts += [judge(_robustness(v), above=paper[0], below=paper[1]) for v in values.values()]
    return Claim(claim, condition.label, measured, combine(parts), runs)


def boxes_least_robust(condition: Condition) -> list[Claim]:
    """(4) BOXES is the least robust below 5 % (its mean minus each other's, below 0); AHC lies
    between BOXES and QL, Q-Trace, P-Trace (above BOXES', below each of the three)."""
    names = [n for n in (*PAPER_LEARNERS, "boxes") if condition.levels(n)]
    levels = [level for level in condition.levels() if level < BOXES_BELOW]
    if not set(PAPER_LEARNERS) <= set(names) or not levels or not condition.has(names, levels):
        return []
    values = {n: condition.robustness(n, levels) for n in names}
    shown = f"mean robustness below 5 % ({len(levels)} levels): " + ", ".join(
        f"{display(n)} {_mean_text(v)}" for n, v in values.items())
    others = [n for n in PAPER_LEARNERS if n != PAPER_BOXES]
    boxes_minus = {n: _robustness_difference(values[PAPER_BOXES], values[n]) for n in others}
    least = combine([judge(d, below=0.0) for d in boxes_minus.values()])
    ahc_minus = {n: _robustness_difference(values["ahc"], values[n]) for n in (PAPER_BOXES, *SIMILAR_ROBUSTNESS)}
    between = combine([judge(ahc_minus[PAPER_BOXES], above=0.0),
                       *[judge(ahc_minus[n], below=0.0) for n in SIMILAR_ROBUSTNESS]])
    runs = _runs(condition, PAPER_LEARNERS, levels)
    return [Claim("(4) BOXES is the least robust below 5 % (its mean robustness minus each other's, below 0)",
                  condition.label, shown + "; BOXES − " + ", ".join(
                      f"{display(n)} {d.text(digits=1)}" for n, d in boxes_minus.items()), least, runs),
            Claim("(4) AHC's robustness lies between BOXES' and QL / Q-Trace / P-Trace's (below 5 %)", condition.label,
                  "AHC − " + ", ".join(f"{display(n)} {d.text(digits=1)}" for n, d in ahc_minus.items()), between, runs)]


def models_similar(model_1: Condition, model_2: Condition) -> Claim | None:
    """(5) The two noise models give similar results: every median within 3x at every common level."""
    names = [n for n in PAPER_LEARNERS if model_1.levels(n) and model_2.levels(n)]
    common = sorted(set(model_1.levels()) & set(model_2.levels()) - {0.0})
    if not names or not common:
        return None
    c = joint_level(2)
    parts, apart, open_cells = [], [], 0
    for n in names:
        for level in common:
            if not model_1.results(n, level) or not model_2.results(n, level):
                continue
            r = product_interval([_median(model_1, n, level, c)], [_median(model_2, n, level, c)])
            verdict = judge(r, above=1 / SIMILAR_MODELS_FACTOR, below=SIMILAR_MODELS_FACTOR)
            parts.append(verdict)
            if verdict.verdict == DISAGREES:
                apart.append(f"{display(n)} {level:.1%} {_times(r)}")
            elif verdict.verdict != AGREES:
                open_cells += 1
    agree = sum(p.verdict == AGREES for p in parts)
    measured = (f"model 1 / model 2 median per (learner, level), {len(parts)} cells: {agree} within 3x, "
                f"{len(apart)} outside, {open_cells} not separable or open"
                + (f"; outside: {', '.join(apart[:6])}{', ...' if len(apart) > 6 else ''}" if apart else ""))
    label = model_1.label.replace(", model 1", "")
    runs = _runs(model_1, names, common) | _runs(model_2, names, common)
    return Claim("(5) the two noise models give similar results (every median within 3x at every common level)",
                 f"{label}, model 1 vs 2", measured, combine(parts), runs)


def claims_of(condition: Condition) -> list[Claim]:
    """Every claim that ``condition``'s levels can test."""
    found = [hit_hardest(condition), orders_at_top(condition), comparable_at_zero(condition),
             actual_return_stable(condition), ahc_sensitive(condition),
             robustness_range(condition, "low noise"), robustness_range(condition, "8 %"), *boxes_least_robust(condition)]
    return [c for c in found if c is not None]


def temperature_claims(condition: Condition, temperatures: tuple[float, ...]) -> list[Claim]:
    """Claim (1) with every Boltzmann learner at each T (where the runs exist at 0 % and 8 %)."""
    found = []
    for t in temperatures:
        at_t = condition.at({n: t for n in BOLTZMANN_LEARNERS})
        for claim in (hit_hardest(at_t), orders_at_top(at_t)):
            if claim is not None:
                claim.condition += f", every Boltzmann learner at T = {t:g}"
                found.append(claim)
    return found

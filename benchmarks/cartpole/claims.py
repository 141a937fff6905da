"""The paper's five claims for the noisy pole-and-cart, each measured and given a verdict
(agrees / partly / not reproduced) per reading of the noise, noise model and temperature.

The claims (Pendrith & Ryan 1996, Sec. 5): (1) as noise rises 1-step QL's learning time is hit
hardest: at 8 % about three orders of magnitude slower than BOXES and two orders slower than the
others; (2) at 0 % the learning times of all are comparable; (3) the actual-return learners
(BOXES, P-Trace, Q-Trace) are more stable as noise rises, AHC has good medians but is sensitive
to initial conditions; (4) QL, Q-Trace and P-Trace have similar robustness, 10.1-11.9 at low
noise, falling to 0.4-1.1 (model 1) and 2.7-4.2 (model 2) at 8 %; BOXES is the least robust below
5 %, AHC lies between; (5) the two noise models give similar results.

The paper's words are qualitative; the thresholds that turn them into verdicts are ours, stated
here and in the report: "comparable" = medians within a factor of 10; "about three (two) orders
of magnitude" = a ratio within half an order of 1,000 (100), i.e. 316-3,162 (32-316), a censored
ratio counting when its lower bound reaches the band; "similar robustness" = 95 % intervals that
overlap, "in the paper's range" = an interval that meets it; "similar results" of the two models
= every learner's median within a factor of 3 at every common level. "BOXES" in the claims is
Sammut & Law's (the paper's); the classic is reported beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from benchmarks.cartpole.analysis import CensoredMedian, Ratio, censored_median, quartile_ratio, ratio
from benchmarks.cartpole.protocol import BOLTZMANN_LEARNERS, OWN_EXPLORATION
from benchmarks.common.stats import mean_ci

AGREES, PARTLY, NOT_REPRODUCED = "agrees", "partly", "not reproduced"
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
    """Group tabular records by (reading, start state, model); the learners at their chosen T."""
    grouped: dict[tuple[str, str, str], Condition] = {}
    for record in records:
        s = record["key"]["settings"]
        env = s["env"]
        where = (s["reading"], env["start_state"], env["noise_model"])
        name = record["key"]["algorithm"]
        learner = (name, None) if name in OWN_EXPLORATION else (name, float(s["hyper"]["temperature"]))
        condition = grouped.setdefault(where, Condition(*where, {}, dict(chosen)))
        condition.cells.setdefault(learner, {}).setdefault(float(env["noise_level"]), []).append(record["result"])
    return grouped


@dataclass
class Claim:
    """One row of the claims table."""

    claim: str
    condition: str
    measured: str
    verdict: str

    def row(self) -> list[str]:
        return [self.claim, self.condition, self.measured, self.verdict]


def _slowdown(condition: Condition, name: str, level: float) -> Ratio:
    return ratio(condition.median(name, level), condition.median(name, 0.0))


def _band(r: Ratio, band: tuple[float, float]) -> bool:
    """The ratio lies in the band, or is a lower bound that reaches it."""
    return r.low >= band[0] and (r.high <= band[1] or math.isinf(r.high))


def _last_level_all_known(condition: Condition, names) -> float | None:
    known = [level for level in condition.levels() if level > 0
             and all((m := condition.median(n, level)) is not None and not m.censored for n in names)]
    return max(known) if known else None


def hit_hardest(condition: Condition) -> Claim | None:
    """(1a) As noise rises QL's learning time grows the most (median at 8 % over median at 0 %)."""
    names = [n for n in PAPER_LEARNERS if condition.levels(n)]
    if "qlearning" not in names or not condition.has(names, [0.0, TOP_LEVEL]):
        return None
    claim = "(1) as noise rises 1-step QL is hit hardest (median at 8 % / at 0 %)"
    slow = {n: _slowdown(condition, n, TOP_LEVEL) for n in names}
    measured = "; ".join(f"{display(n)} {slow[n].text()}" for n in names)
    last = _last_level_all_known(condition, names)
    if last is not None and last < TOP_LEVEL:
        measured += f". At {last:.1%}, the last level where every median is known: " + "; ".join(
            f"{display(n)} {_slowdown(condition, n, last).text()}" for n in names)
    if all(condition.median(n, TOP_LEVEL).censored for n in names):
        return Claim(claim, condition.label, f"no learner's median reaches the criterion at 8 %. {measured}", NOT_REPRODUCED)
    others = [slow[n] for n in names if n != "qlearning"]
    ql = slow["qlearning"]
    if ql.low > max(o.high for o in others):
        verdict = AGREES
    elif ql.low >= max(o.low for o in others) and ql.high > max(o.low for o in others):
        verdict = PARTLY
    else:
        verdict = NOT_REPRODUCED
    return Claim(claim, condition.label, measured, verdict)


def orders_at_top(condition: Condition) -> Claim | None:
    """(1b) At 8 % QL is ~1,000x slower than BOXES and ~100x slower than the others."""
    names = [PAPER_BOXES, "qlearning", *OTHERS]
    if not condition.has(names, [TOP_LEVEL]):
        return None
    claim = "(1) at 8 % QL is ~3 orders of magnitude slower than BOXES, ~2 than the others (ratio of medians)"
    medians = {n: condition.median(n, TOP_LEVEL) for n in names}
    to_boxes = ratio(medians["qlearning"], medians[PAPER_BOXES])
    to_others = {n: ratio(medians["qlearning"], medians[n]) for n in OTHERS}
    measured = (f"medians: " + ", ".join(f"{display(n)} {medians[n].text(interval=False)}" for n in names)
                + f". QL / BOXES {to_boxes.text()}; " + "; ".join(f"QL / {display(n)} {r.text()}" for n, r in to_others.items()))
    if all(m.censored for m in medians.values()):
        return Claim(claim, condition.label, f"no learner learns at 8 %: {measured}", NOT_REPRODUCED)
    if _band(to_boxes, THREE_ORDERS) and all(_band(r, TWO_ORDERS) for r in to_others.values()):
        verdict = AGREES
    elif to_boxes.low >= 10.0 and all(r.low > 1.0 for r in to_others.values()):
        verdict = PARTLY
    else:
        verdict = NOT_REPRODUCED
    return Claim(claim, condition.label, measured, verdict)


def comparable_at_zero(condition: Condition) -> Claim | None:
    """(2) At 0 % the learning times of all are comparable (medians within a factor of 10)."""
    names = [n for n in PAPER_LEARNERS if condition.results(n, 0.0)]
    if len(names) < len(PAPER_LEARNERS):
        return None
    medians = {n: condition.median(n, 0.0) for n in names}
    largest, smallest = max(m.high for m in medians.values()), min(m.low for m in medians.values())
    spread = largest / smallest
    measured = ", ".join(f"{display(n)} {m.text()}" for n, m in medians.items())
    classic = condition.median("boxes", 0.0)
    if classic is not None:
        measured += f" (classic BOXES {classic.text()})"
    measured += "; a median is censored" if math.isinf(largest) else f"; largest / smallest median {spread:,.3g}x"
    verdict = AGREES if spread <= COMPARABLE_FACTOR else PARTLY if spread <= 3 * COMPARABLE_FACTOR else NOT_REPRODUCED
    return Claim("(2) at 0 % the learning times of all are comparable (within 10x)", condition.label, measured, verdict)


def actual_return_stable(condition: Condition) -> Claim | None:
    """(3a) BOXES, P-Trace and Q-Trace slow down less with noise than the 1-step TD learners (QL, AHC)."""
    names = [*ACTUAL_RETURN, "qlearning", "ahc"]
    if not condition.has(names, [0.0, TOP_LEVEL]):
        return None
    slow = {n: _slowdown(condition, n, TOP_LEVEL) for n in names}
    measured = "slowdown 0 → 8 %: " + "; ".join(f"{display(n)} {slow[n].text()}" for n in names)
    if all(condition.median(n, TOP_LEVEL).censored for n in names):
        return Claim("(3) the actual-return learners (BOXES, P-Trace, Q-Trace) are more stable as noise rises",
                     condition.label, f"no learner learns at 8 %. {measured}", NOT_REPRODUCED)
    below_ql = [slow[n].high < slow["qlearning"].low for n in ACTUAL_RETURN]
    below_both = [b and slow[n].high < slow["ahc"].low for n, b in zip(ACTUAL_RETURN, below_ql)]
    verdict = AGREES if all(below_both) else PARTLY if all(below_ql) or sum(below_both) >= 2 else NOT_REPRODUCED
    return Claim("(3) the actual-return learners (BOXES, P-Trace, Q-Trace) are more stable as noise rises "
                 "(slow down less than QL and AHC)", condition.label, measured, verdict)


def ahc_sensitive(condition: Condition) -> Claim | None:
    """(3b) AHC has good medians (lowest or second lowest) but a wide spread over seeds."""
    names = [n for n in PAPER_LEARNERS if condition.levels(n)]
    if "ahc" not in names:
        return None
    levels = [level for level in condition.levels("ahc") if condition.has(names, [level])]
    ranks, spreads = [], {n: [] for n in names}
    for level in levels:
        lows = {n: condition.median(n, level).low for n in names}
        ranks.append(1 + sum(lows[n] < lows["ahc"] for n in names if n != "ahc"))
        for n in names:
            spreads[n].append(quartile_ratio(condition.results(n, level)))
    good = sum(r <= 2 for r in ranks)
    finite = {n: [v for v in s if math.isfinite(v)] for n, s in spreads.items()}
    typical = {n: float(np.exp(np.mean(np.log(v)))) if v else math.inf for n, v in finite.items()}
    widest = max(typical, key=typical.get)
    measured = (f"AHC's median is among the 2 lowest at {good} of {len(levels)} levels; spread over seeds "
                f"(upper / lower quartile, geometric mean over levels): "
                + ", ".join(f"{display(n)} {typical[n]:.2g}" for n in names))
    good_medians, sensitive = good >= len(levels) / 2, widest == "ahc"
    verdict = AGREES if good_medians and sensitive else PARTLY if good_medians or sensitive else NOT_REPRODUCED
    return Claim("(3) AHC has good medians but is sensitive to initial conditions (widest spread over seeds)",
                 condition.label, measured, verdict)


def _ci_text(values: list[float]) -> str:
    mean, half = mean_ci(values)
    return f"{mean:.1f} ± {half:.1f}" if math.isfinite(half) else f"{mean:.1f}"


def _interval(values: list[float]) -> tuple[float, float]:
    mean, half = mean_ci(values)
    half = half if math.isfinite(half) else 0.0
    return mean - half, mean + half


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def robustness_range(condition: Condition, where: str) -> Claim | None:
    """(4) QL, Q-Trace, P-Trace: similar robustness, in the paper's range at low noise / at 8 %."""
    levels = [level for level in condition.levels() if level <= LOW_NOISE] if where == "low noise" else [TOP_LEVEL]
    if not levels or not condition.has(SIMILAR_ROBUSTNESS, levels):
        return None
    paper = PAPER_ROBUSTNESS["low noise" if where == "low noise" else condition.model]
    values = {n: condition.robustness(n, levels) for n in SIMILAR_ROBUSTNESS}
    intervals = {n: _interval(v) for n, v in values.items()}
    similar = all(_overlap(intervals[a], intervals[b]) for a in values for b in values)
    in_range = all(_overlap(i, paper) for i in intervals.values())
    shown = "0-1 %" if where == "low noise" else "8 %"
    measured = (f"mean robustness (of 20) at {shown}: " + ", ".join(f"{display(n)} {_ci_text(v)}" for n, v in values.items())
                + f"; paper {paper[0]}-{paper[1]}")
    verdict = AGREES if similar and in_range else PARTLY if similar or in_range else NOT_REPRODUCED
    return Claim(f"(4) QL, Q-Trace, P-Trace have similar robustness, {paper[0]}-{paper[1]} at {where}",
                 condition.label, measured, verdict)


def boxes_least_robust(condition: Condition) -> list[Claim]:
    """(4) BOXES is the least robust below 5 %; AHC lies between BOXES and QL, Q-Trace, P-Trace."""
    names = [n for n in (*PAPER_LEARNERS, "boxes") if condition.levels(n)]
    levels = [level for level in condition.levels() if level < BOXES_BELOW]
    if not set(PAPER_LEARNERS) <= set(names) or not levels or not condition.has(names, levels):
        return []
    means = {n: float(np.mean(condition.robustness(n, levels))) for n in names}
    shown = f"mean robustness below 5 % ({len(levels)} levels): " + ", ".join(
        f"{display(n)} {_ci_text(condition.robustness(n, levels))}" for n in names)
    paper_names = [n for n in names if n != "boxes"]
    order = sorted(paper_names, key=means.get)
    least = AGREES if order[0] == PAPER_BOXES else PARTLY if order[1] == PAPER_BOXES else NOT_REPRODUCED
    three = min(means[n] for n in SIMILAR_ROBUSTNESS)
    above_boxes, below_three = means["ahc"] > means[PAPER_BOXES], means["ahc"] < three
    between = AGREES if above_boxes and below_three else PARTLY if above_boxes or below_three else NOT_REPRODUCED
    return [Claim("(4) BOXES is the least robust below 5 %", condition.label, shown, least),
            Claim("(4) AHC's robustness lies between BOXES' and QL / Q-Trace / P-Trace's (below 5 %)", condition.label,
                  f"AHC {means['ahc']:.1f}, BOXES {means[PAPER_BOXES]:.1f}, lowest of the three {three:.1f}", between)]


def models_similar(model_1: Condition, model_2: Condition) -> Claim | None:
    """(5) The two noise models give similar results: every median within 3x at every common level."""
    names = [n for n in PAPER_LEARNERS if model_1.levels(n) and model_2.levels(n)]
    common = sorted(set(model_1.levels()) & set(model_2.levels()) - {0.0})
    if not names or not common:
        return None
    worst, one_sided = 1.0, []
    for n in names:
        for level in common:
            a, b = model_1.median(n, level), model_2.median(n, level)
            if a is None or b is None or (a.censored and b.censored):
                continue
            if a.censored or b.censored:
                one_sided.append(f"{display(n)} {level:.1%}")
            else:
                worst = max(worst, a.high / b.low, b.high / a.low)
    measured = f"largest factor between the models' medians where both are known: {worst:.3g}x"
    if TOP_LEVEL in common:
        learn = {label: sum(not c.median(n, TOP_LEVEL).censored for n in names)
                 for label, c in (("model 1", model_1), ("model 2", model_2))}
        measured = (f"learners whose median is known at 8 %: model 1 {learn['model 1']}/{len(names)}, model 2 "
                    f"{learn['model 2']}/{len(names)}; {measured}")
    if one_sided:
        measured += (f"; median censored in one model only: {len(one_sided)} (learner, level) cells "
                     f"({', '.join(one_sided[:6])}{', ...' if len(one_sided) > 6 else ''})")
    verdict = (AGREES if worst <= SIMILAR_MODELS_FACTOR and not one_sided
               else PARTLY if worst <= 10 and len(one_sided) <= len(names) else NOT_REPRODUCED)
    label = model_1.label.replace(", model 1", "")
    return Claim("(5) the two noise models give similar results (medians within 3x)", f"{label}, model 1 vs 2", measured, verdict)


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

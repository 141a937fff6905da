"""From the sweep's records to the study's numbers: per-cell means with 95 % Student-t intervals,
SARSA(lambda)'s best lambda per domain, each curve's peak and its sensitivity to the step size,
and C-Trace minus tuned SARSA(lambda) differences with bootstrap intervals.

Definitions (all on "performance" ``P``: the score, negated for the chain's RMS error so that
higher is better everywhere):

- ``m(v, alpha)``: mean of ``P`` over seeds for variant ``v`` (C-Trace, or SARSA at one lambda).
- Domain range ``R``: max minus min of ``m`` over the cells of C-Trace and replacing-trace
  SARSA(lambda) (point estimates), the yardstick that makes losses comparable within a domain. The
  accumulating-trace supplement is measured with the same ``R`` (its ``L`` can exceed 1 where it
  diverges) but does not define it, so it cannot move the main comparison.
- Peak of ``v``: ``max_alpha m(v, alpha)``, the learning speed at the best step size (the score is
  the area under the learning curve).
- Sensitivity of ``v`` (**the study's measure**): the mean normalised loss over the step-size grid,
  ``L(v) = mean_alpha (peak(v) - m(v, alpha)) / R``: 0 if every step size is as good as the best,
  up to 1. Since the grid is log-uniform, it is the average loss per decade of step size.
- Tolerant range: the share of the grid within ``TOLERANCE`` (10 %) of ``R`` of the peak, and the
  same in decades (points times the grid spacing).
- Near-best range: the share of the grid within ``TOLERANCE`` of ``R`` of the domain's best cell
  (of C-Trace or replacing-trace SARSA(lambda)): how many step sizes give near-best performance. Unlike ``L`` it does not call a
  uniformly poor learner insensitive.
- Tuned SARSA(lambda): the lambda with the highest peak in the domain, among the replacing-trace
  runs (the accumulating-trace runs are a supplement, shown but not tuned over).
- Intervals of peaks, sensitivities and differences: percentile bootstrap over seeds (the seeds are
  resampled jointly for every cell of a domain, since cells share seeds), ``R`` held at its point
  estimate, ``BOOTSTRAP`` resamples from a fixed generator (reproducible).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from benchmarks.common.stats import mean_ci
from benchmarks.study4.domains import DOMAINS, Domain

TOLERANCE = 0.10
BOOTSTRAP = 2000
CONFIDENCE = 0.95
CTRACE = "C-Trace"


ACCUMULATING = ", accumulating"


def variant_name(key: dict[str, Any]) -> str:
    """``"C-Trace"``, ``"SARSA(λ=0.9)"`` (replacing traces) or ``"SARSA(λ=0.9, accumulating)"``."""
    if key["algorithm"] == "ctrace":
        return CTRACE
    suffix = ACCUMULATING if key["settings"].get("trace") == "accumulating" else ""
    return f"SARSA(λ={key['settings']['lambda']:g}{suffix})"


@dataclass
class VariantSummary:
    """One variant (C-Trace, or SARSA(lambda) at one lambda) on one domain.

    :param name: the variant's name
    :param step_sizes: the grid
    :param means: mean score per step size (the domain's own score, not negated)
    :param half_widths: 95 % Student-t half-widths of ``means``
    :param curves: mean learning curve (block means of the score, not negated) per step size
    :param diverged: runs with a non-finite table per step size
    :param best_step_size: the step size of the peak
    :param peak: the peak score, with its bootstrap interval ``peak_ci``
    :param sensitivity: ``L(v)`` with its bootstrap interval ``sensitivity_ci``
    :param tolerant_share: share of the grid within ``TOLERANCE`` of the peak
    :param tolerant_decades: the same in decades of step size
    :param near_best_share: share of the grid within ``TOLERANCE`` of the domain's best cell
    """

    name: str
    step_sizes: np.ndarray
    means: np.ndarray
    half_widths: np.ndarray
    curves: list
    diverged: np.ndarray
    best_step_size: float
    peak: float
    peak_ci: tuple[float, float]
    sensitivity: float
    sensitivity_ci: tuple[float, float]
    tolerant_share: float
    tolerant_share_ci: tuple[float, float]
    tolerant_decades: float
    near_best_share: float


@dataclass
class DomainSummary:
    """The study on one domain: every variant, the tuned lambda, and C-Trace minus tuned SARSA.

    ``peak_difference`` and ``sensitivity_difference`` are C-Trace's minus tuned SARSA(lambda)'s,
    in performance units (so > 0 means C-Trace is better for the peak, and more sensitive for
    ``L``), with bootstrap intervals.
    """

    domain: Domain
    seeds: int
    value_range: float
    variants: dict[str, VariantSummary]
    tuned: str
    peak_difference: float
    peak_difference_ci: tuple[float, float]
    sensitivity_difference: float
    sensitivity_difference_ci: tuple[float, float]
    notes: list[str] = field(default_factory=list)


def performance_tensor(records: Sequence[dict], domain: Domain) -> tuple[list[str], np.ndarray, np.ndarray, dict]:
    """``(variants, step_sizes, P[variant, step, seed], curves)`` of one domain's records.

    A run without a finite score (a diverged table) counts as the worst finite performance of
    the domain, so divergence is penalised rather than dropped.
    """
    rows = [r for r in records if r["key"]["domain"] == domain.name]
    if not rows:
        raise ValueError(f"no records for domain {domain.name!r}: run the sweep first")
    variants = sorted({variant_name(r["key"]) for r in rows}, key=lambda v: (v != CTRACE, v))
    steps = sorted({r["key"]["settings"]["step_size"] for r in rows})
    seeds = sorted({r["key"]["seed"] for r in rows})
    sign = 1.0 if domain.higher_is_better else -1.0
    perf = np.full((len(variants), len(steps), len(seeds)), np.nan)
    curves: dict[tuple[int, int], list] = {}
    for r in rows:
        i, j, k = variants.index(variant_name(r["key"])), steps.index(r["key"]["settings"]["step_size"]), seeds.index(r["key"]["seed"])
        score = r["result"]["score"]
        perf[i, j, k] = sign * score if score is not None and math.isfinite(score) else np.nan
        if r["result"]["curve"] is not None:
            curves.setdefault((i, j), []).append(r["result"]["curve"])
    if np.isnan(perf).all():
        raise ValueError(f"domain {domain.name!r} has no finite score")
    perf = np.where(np.isnan(perf), np.nanmin(perf), perf)
    return variants, np.asarray(steps), perf, curves


def peak_and_loss(means: np.ndarray, value_range: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per variant (rows of ``means[variant, step]``): peak, mean normalised loss ``L``, tolerant share."""
    peaks = means.max(axis=1)
    losses = (peaks[:, None] - means) / value_range
    return peaks, losses.mean(axis=1), (losses <= TOLERANCE + 1e-12).mean(axis=1)


def percentile_interval(samples: np.ndarray) -> tuple[float, float]:
    """The central ``CONFIDENCE`` percentile interval of bootstrap ``samples``."""
    tail = 100 * (1 - CONFIDENCE) / 2
    return float(np.percentile(samples, tail)), float(np.percentile(samples, 100 - tail))


def summarise_domain(records: Sequence[dict], domain: Domain, bootstrap: int = BOOTSTRAP, seed: int = 0) -> DomainSummary:
    """Everything the report says about one domain (see the module docstring)."""
    variants, steps, perf, curves = performance_tensor(records, domain)
    n_seeds = perf.shape[2]
    means = perf.mean(axis=2)
    sarsa = [i for i, v in enumerate(variants) if v != CTRACE and ACCUMULATING not in v]
    if CTRACE not in variants or not sarsa:
        raise ValueError(f"domain {domain.name!r} needs C-Trace and SARSA(lambda) records")
    compared = means[[variants.index(CTRACE), *sarsa]]
    value_range = float(compared.max() - compared.min()) or 1.0
    peaks, losses, shares = peak_and_loss(means, value_range)
    c = variants.index(CTRACE)
    t = max(sarsa, key=lambda i: peaks[i])
    rng = np.random.default_rng(seed)
    boot_peaks = np.empty((bootstrap, len(variants)))
    boot_losses = np.empty((bootstrap, len(variants)))
    boot_shares = np.empty((bootstrap, len(variants)))
    for b in range(bootstrap):
        sample = perf[:, :, rng.integers(0, n_seeds, n_seeds)].mean(axis=2)
        boot_peaks[b], boot_losses[b], boot_shares[b] = peak_and_loss(sample, value_range)
    sign = 1.0 if domain.higher_is_better else -1.0
    spacing = float(np.diff(np.log10(steps)).mean()) if len(steps) > 1 else 0.0
    summaries = {}
    for i, name in enumerate(variants):
        half = np.array([mean_ci(perf[i, j], CONFIDENCE)[1] for j in range(len(steps))])
        low, high = percentile_interval(sign * boot_peaks[:, i])
        summaries[name] = VariantSummary(
            name=name,
            step_sizes=steps,
            means=sign * means[i],
            half_widths=half,
            curves=[np.mean(curves[(i, j)], axis=0).tolist() if (i, j) in curves else [] for j in range(len(steps))],
            diverged=np.array([
                sum(1 for r in records if r["key"]["domain"] == domain.name and variant_name(r["key"]) == name
                    and r["key"]["settings"]["step_size"] == a and r["result"]["diverged"])
                for a in steps
            ]),
            best_step_size=float(steps[int(np.argmax(means[i]))]),
            peak=float(sign * peaks[i]),
            peak_ci=(min(low, high), max(low, high)),
            sensitivity=float(losses[i]),
            sensitivity_ci=percentile_interval(boot_losses[:, i]),
            tolerant_share=float(shares[i]),
            tolerant_share_ci=percentile_interval(boot_shares[:, i]),
            tolerant_decades=float(round(shares[i] * len(steps)) * spacing),
            near_best_share=float(((compared.max() - means[i]) / value_range <= TOLERANCE + 1e-12).mean()),
        )
    return DomainSummary(
        domain=domain,
        seeds=n_seeds,
        value_range=value_range,
        variants=summaries,
        tuned=variants[t],
        peak_difference=float(peaks[c] - peaks[t]),
        peak_difference_ci=percentile_interval(boot_peaks[:, c] - boot_peaks[:, t]),
        sensitivity_difference=float(losses[c] - losses[t]),
        sensitivity_difference_ci=percentile_interval(boot_losses[:, c] - boot_losses[:, t]),
    )


def summarise(records: Sequence[dict], bootstrap: int = BOOTSTRAP) -> dict[str, DomainSummary]:
    """:func:`summarise_domain` for every domain present in ``records``, in ``DOMAINS`` order."""
    present = {r["key"]["domain"] for r in records}
    return {name: summarise_domain(records, d, bootstrap) for name, d in DOMAINS.items() if name in present}


def verdicts(summary: DomainSummary) -> dict[str, str]:
    """Plain-language findings on the paper's two claims for one domain.

    - speed: "similar" when the 95 % interval of the peak difference contains 0 or the difference
      is under ``TOLERANCE`` of the domain range; otherwise which algorithm is faster;
    - sensitivity: "C-Trace much less sensitive" when the whole interval of the difference of ``L``
      lies below ``-TOLERANCE`` (C-Trace loses at least 10 % of the range less per step size);
      "C-Trace less sensitive" / "SARSA(λ) less sensitive" when it excludes 0; else "no clear
      difference".
    """
    low, high = summary.peak_difference_ci
    small = abs(summary.peak_difference) < TOLERANCE * summary.value_range
    if (low <= 0.0 <= high) or small:
        speed = "similar"
    else:
        speed = "C-Trace faster" if summary.peak_difference > 0 else f"{summary.tuned} faster"
    low, high = summary.sensitivity_difference_ci
    if high < -TOLERANCE:
        sensitivity = "C-Trace much less sensitive"
    elif high < 0.0:
        sensitivity = "C-Trace less sensitive"
    elif low > 0.0:
        sensitivity = f"{summary.tuned} less sensitive"
    else:
        sensitivity = "no clear difference"
    return {"speed": speed, "sensitivity": sensitivity}

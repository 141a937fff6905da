"""The cart-pole claims' verdicts (the one rule of ``benchmarks/common/verdicts.py``) on made-up
runs whose answers are known by construction."""

from __future__ import annotations

import pytest

from benchmarks.cartpole.claims import (
    AGREES,
    DISAGREES,
    NOT_SEPARABLE,
    ahc_sensitive,
    boxes_least_robust,
    comparable_at_zero,
    conditions,
    hit_hardest,
    models_similar,
    orders_at_top,
    robustness_range,
)
from benchmarks.cartpole.report import claims_tally, judged_once
from benchmarks.common.verdicts import CANNOT_BE_JUDGED

CHOSEN = {"qlearning": 0.005, "ptrace": 0.001, "qtrace": 0.001, "ctrace": 0.002}
LEARNERS = ("boxes_sl", "boxes", "ahc", "qlearning", "ptrace", "qtrace", "ctrace")


def _records(trials: dict, model="proportional", seeds=10, robustness=10):
    """``trials[name][level]``: the learning time of every seed, or ``("censored", n)`` for runs cut
    after n trials."""
    records = []
    for name, by_level in trials.items():
        temperature = 1.0 if name in ("boxes_sl", "boxes", "ahc") else CHOSEN[name]
        for level, value in by_level.items():
            for seed in range(seeds):
                censored = isinstance(value, tuple)
                result = {"censored": censored, "trials_to_criterion": None if censored else value + seed,
                          "trials": value[1] if censored else value + seed, "robustness": 0 if censored else robustness,
                          "stopped_by": "max_total_steps" if censored else "criterion"}
                env = {"noise_model": model, "noise_level": level, "start_state": "random"}
                key = {"algorithm": name, "seed": seed,
                       "settings": {"reading": "literal", "env": env, "hyper": {"temperature": temperature}}}
                records.append({"key": key, "result": result})
    return records


def _condition(trials, **kwargs):
    return next(iter(conditions(_records(trials, **kwargs), CHOSEN).values()))


def _paper_pattern(ql_at_top):
    """BOXES 1,000 trials at 8 %, the others 10,000, QL as given; all ~100 at 0 %."""
    trials = {n: {0.0: 100, 0.08: 10_000} for n in LEARNERS}
    trials["boxes_sl"][0.08] = 1_000
    trials["qlearning"][0.08] = ql_at_top
    return trials


def test_the_papers_orders_of_magnitude_agree_and_a_censored_bound_is_not_separable():
    assert orders_at_top(_condition(_paper_pattern(1_000_000))).verdict == AGREES  # 1,000x and 100x
    censored = orders_at_top(_condition(_paper_pattern(("censored", 2_000_000))))
    # QL / BOXES is at least 1,982x and open above: inside the band or above it, the runs cannot say
    assert censored.verdict == NOT_SEPARABLE and "QL / BOXES 1,990x [1,980 to ∞]" in censored.measured


def test_a_ratio_outside_the_band_disagrees():
    assert orders_at_top(_condition(_paper_pattern(50_000))).verdict == DISAGREES  # 50x BOXES, 5x the others
    assert orders_at_top(_condition(_paper_pattern(500))).verdict == DISAGREES


def test_nobody_learning_at_8_percent_cannot_be_judged():
    trials = {n: {0.0: 100, 0.08: ("censored", 200_000)} for n in LEARNERS}
    for claim in (orders_at_top(_condition(trials)), hit_hardest(_condition(trials))):
        assert claim.verdict == CANNOT_BE_JUDGED and claim.outcome.reason == "every run censored at 8 %"


def test_hit_hardest_needs_the_largest_slowdown():
    assert hit_hardest(_condition(_paper_pattern(1_000_000))).verdict == AGREES  # 10,000x against 100x
    slow_ahc = _paper_pattern(1_000_000)
    slow_ahc["ahc"][0.08] = 5_000_000
    assert hit_hardest(_condition(slow_ahc)).verdict == DISAGREES  # AHC slows down 5x more


@pytest.mark.parametrize("largest, verdict", [(900, AGREES), (2_500, DISAGREES), (5_000, DISAGREES)])
def test_comparable_at_zero_is_within_a_factor_of_ten(largest, verdict):
    trials = {n: {0.0: 100} for n in LEARNERS}
    trials["ahc"][0.0] = largest - 9  # seeds add 0-9
    claim = comparable_at_zero(_condition(trials))
    assert claim.verdict == verdict


def test_comparable_at_zero_is_not_separable_when_the_intervals_straddle_ten():
    trials = {n: {0.0: 100} for n in LEARNERS}
    trials["ahc"][0.0] = 1_000  # 1,000-1,009 over 100-109: the interval of the spread runs from 9.2 to 10.1
    assert comparable_at_zero(_condition(trials)).verdict == NOT_SEPARABLE


def test_the_two_models_agree_when_their_runs_do():
    trials = _paper_pattern(1_000_000)
    one, two = _condition(trials), _condition(trials, model="normalised")
    assert models_similar(one, two).verdict == AGREES
    censored_in_one = {n: dict(levels) for n, levels in trials.items()}
    censored_in_one["qtrace"][0.08] = ("censored", 10**8)
    assert models_similar(_condition(censored_in_one), two).verdict == DISAGREES  # at least 10,000x apart


def test_robustness_in_the_papers_range():
    trials = {n: {0.0: 100, 0.01: 100, 0.08: 1_000} for n in LEARNERS}
    assert robustness_range(_condition(trials, robustness=11), "low noise").verdict == AGREES
    assert robustness_range(_condition(trials, robustness=3), "low noise").verdict == DISAGREES  # similar, out of range
    nothing = {n: {0.0: 100, 0.01: 100, 0.08: ("censored", 10**6)} for n in LEARNERS}
    claim = robustness_range(_condition(nothing), "8 %")
    assert claim.verdict == CANNOT_BE_JUDGED and "nothing learnt" in claim.outcome.reason


def test_boxes_least_robust_needs_its_interval_below_each_other():
    trials = {n: {0.0: 100, 0.01: 100} for n in LEARNERS}
    records = _records(trials, robustness=10)
    for record in records:  # BOXES scores 1-3 by seed, the others 8-12: clearly least
        seed = record["key"]["seed"]
        record["result"]["robustness"] = 1 + seed % 3 if record["key"]["algorithm"] == "boxes_sl" else 8 + seed % 5
    least, _ = boxes_least_robust(next(iter(conditions(records, CHOSEN).values())))
    assert least.verdict == AGREES
    for record in records:  # QL now scores as BOXES does: not separable from it
        if record["key"]["algorithm"] == "qlearning":
            record["result"]["robustness"] = 1 + (record["key"]["seed"] + 1) % 3
    least, _ = boxes_least_robust(next(iter(conditions(records, CHOSEN).values())))
    assert least.verdict == NOT_SEPARABLE


def test_ahc_sensitivity_with_ten_seeds_cannot_be_judged():
    # ten runs give no 98.7 % order-statistic interval of a quartile
    claim = ahc_sensitive(_condition({n: {0.0: 100} for n in LEARNERS}))
    assert claim.verdict == CANNOT_BE_JUDGED and claim.outcome.reason == "too few seeds"


def test_a_claim_is_counted_once_per_set_of_runs():
    trials = {n: {0.0: 100} for n in LEARNERS}
    one, two = _condition(trials), _condition(trials, model="normalised")  # the same runs at 0 %
    rows = judged_once([comparable_at_zero(one), comparable_at_zero(two)])
    assert len(rows) == 1
    assert claims_tally(rows) == "1 of 1 distinct (claim, runs) pairs agree"


def test_ahc_sensitivity_with_no_level_fully_known_cannot_be_judged():
    trials = {n: {0.0: 100} for n in LEARNERS}
    trials["ptrace"][0.0] = ("censored", 10**6)  # P-Trace's median unknown at the only level
    claim = ahc_sensitive(_condition(trials))
    assert claim.verdict == CANNOT_BE_JUDGED and claim.outcome.reason == "no level where every median is known"

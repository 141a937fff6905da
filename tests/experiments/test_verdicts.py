"""The one verdict rule on hand-made records: one test per case (agrees, disagrees, not separable,
cannot be judged, a ratio of censored medians) and the count of distinct evidence."""

from __future__ import annotations

import math

import pytest

from benchmarks.common.stats import t_quantile
from benchmarks.common.verdicts import (
    AGREES,
    CANNOT_BE_JUDGED,
    DISAGREES,
    NOT_SEPARABLE,
    Interval,
    combine,
    difference_interval,
    evidence_key,
    joint_level,
    judge,
    mean_interval,
    median_interval,
    product_interval,
    quantile_interval,
    ratio_interval,
    tally,
    tally_text,
)


def test_agrees_when_the_whole_interval_is_on_the_claimed_side():
    # a = 10, 11, 12 and b = 1, 2, 3: difference 9, Welch half-width t(0.975, 4) * sqrt(2/3)
    diff = difference_interval([10.0, 11.0, 12.0], [1.0, 2.0, 3.0])
    assert diff.estimate == 9.0
    assert diff.high - diff.estimate == pytest.approx(t_quantile(0.975, 4) * math.sqrt(2 / 3))
    assert judge(diff, above=0.0).verdict == AGREES
    assert judge(Interval(5.0, 4.0, 6.0), above=3.0, below=7.0).verdict == AGREES  # inside a band


def test_disagrees_when_the_whole_interval_is_on_the_other_side():
    diff = difference_interval([1.0, 2.0, 3.0], [10.0, 11.0, 12.0])
    assert judge(diff, above=0.0).verdict == DISAGREES
    assert judge(diff, below=0.0).verdict == AGREES
    assert judge(Interval(50.0, 40.0, 60.0), above=3.0, below=7.0).verdict == DISAGREES  # misses the band


def test_not_separable_when_the_interval_reaches_both_sides():
    # BOXES - QL = -0.53 +- 0.66 is a point estimate on the claimed side and an interval across 0
    assert judge(Interval(-0.53, -0.53 - 0.66, -0.53 + 0.66), below=0.0).verdict == NOT_SEPARABLE
    diff = difference_interval([1.0, 3.0, 5.0], [2.0, 3.0, 4.0])
    assert judge(diff, above=0.0).verdict == NOT_SEPARABLE
    assert judge(Interval(5.0, 2.0, 6.0), above=3.0, below=7.0).verdict == NOT_SEPARABLE  # half in the band


def test_cannot_be_judged_when_the_runs_cannot_decide():
    # every run scored 0 (nothing learnt): the interval [0, 0] is on no side, the caller says why
    scores = [0.0] * 10
    verdict = judge(difference_interval(scores, scores), above=0.0, below=1.0, cannot="nothing learnt")
    assert (verdict.verdict, verdict.reason) == (CANNOT_BE_JUDGED, "nothing learnt")
    assert str(verdict) == "cannot be judged (nothing learnt)"
    # one seed: no interval
    assert judge(mean_interval([3.0]), above=0.0).verdict == CANNOT_BE_JUDGED
    assert judge(difference_interval([3.0], [1.0, 2.0]), above=0.0).reason == "too few seeds"
    # five runs: no order-statistic interval of a median reaches 95 %
    assert judge(median_interval([1.0, 2.0, 3.0, 4.0, 5.0]), above=0.0).reason == "too few seeds"
    assert judge(None, above=0.0).verdict == CANNOT_BE_JUDGED
    with pytest.raises(ValueError, match="claimed side"):
        judge(Interval(1.0, 0.0, 2.0))


def test_a_median_interval_leaves_its_upper_end_open_where_a_censored_run_enters_it():
    values = [float(v) for v in range(1, 11)]  # 10 runs: the interval is x_(2) .. x_(9)
    assert (median_interval(values).low, median_interval(values).high) == (2.0, 9.0)
    censored = [False] * 8 + [True, True]  # runs 9 and 10 stopped at a cap
    interval = median_interval(values, censored)
    assert (interval.low, interval.high) == (2.0, math.inf)
    assert judge(interval, above=1.5).verdict == AGREES  # a lower bound still decides "above"
    assert judge(interval, below=5.0).verdict == NOT_SEPARABLE


def test_ratio_of_censored_medians_respects_censoring():
    fast = [float(v) for v in range(100, 120)]  # 20 runs, all learnt
    slow = [float(v) for v in range(10_000, 10_020)]
    slow_censored = [True] * 12 + [False] * 8  # most runs stopped at their cap
    # each median at level sqrt(0.95): rank 5 of 20, so x_(5) .. x_(16)
    ratio = ratio_interval(slow, fast, slow_censored, None)
    assert ratio.low == pytest.approx(10_004 / 115)
    assert math.isinf(ratio.high)
    assert judge(ratio, above=10.0).verdict == AGREES  # slower by at least 87x, with 95 %
    assert judge(ratio, above=316.0, below=3162.0).verdict == NOT_SEPARABLE  # the band stays open above
    inverse = ratio_interval(fast, slow, None, slow_censored)
    assert inverse.low == 0.0 and inverse.high == pytest.approx(115 / 10_004)
    assert judge(inverse, below=0.1).verdict == AGREES
    both = ratio_interval(slow, slow, [True] * 20, [True] * 20)
    assert judge(both, above=1.0).verdict == CANNOT_BE_JUDGED
    assert judge(both, above=1.0).reason == "every run censored on both sides"


def test_tally_counts_each_claim_once_per_distinct_set_of_runs():
    runs_at_zero = [{"trials_to_criterion": 300, "censored": False, "seed": s} for s in range(3)]
    same_runs_again = list(reversed(runs_at_zero))  # model 1 and model 2 at 0 %: the same runs
    other_runs = [{"trials_to_criterion": 900, "censored": False, "seed": s} for s in range(3)]
    assert evidence_key(runs_at_zero) == evidence_key(same_runs_again) != evidence_key(other_runs)
    rows = [("comparable at 0 %", evidence_key(runs_at_zero), AGREES),
            ("comparable at 0 %", evidence_key(same_runs_again), AGREES),
            ("comparable at 0 %", evidence_key(other_runs), NOT_SEPARABLE),
            ("hit hardest", evidence_key(runs_at_zero), CANNOT_BE_JUDGED)]
    counts = tally(rows)
    assert counts == {AGREES: 1, DISAGREES: 0, NOT_SEPARABLE: 1, CANNOT_BE_JUDGED: 1, "distinct": 3}
    assert tally_text(counts) == "1 of 3 distinct (claim, runs) pairs agree, 1 not separable, 1 cannot be judged"
    with pytest.raises(ValueError, match="two verdicts on the same runs"):
        tally([*rows, ("comparable at 0 %", evidence_key(other_runs), AGREES)])


def test_a_claim_of_several_parts_agrees_only_when_every_part_agrees():
    agree, split = judge(Interval(2.0, 1.5, 2.5), above=1.0), judge(Interval(1.0, 0.5, 1.5), above=1.0)
    against, unknown = judge(Interval(0.5, 0.2, 0.8), above=1.0), judge(None, above=1.0)
    assert combine([agree, agree]).verdict == AGREES
    assert combine([agree, split]).verdict == NOT_SEPARABLE
    assert combine([agree, split, unknown]).verdict == CANNOT_BE_JUDGED
    assert combine([split, unknown, against]).verdict == DISAGREES
    assert combine([]).verdict == CANNOT_BE_JUDGED


def test_a_product_of_intervals_holds_jointly_and_keeps_open_ends_open():
    assert joint_level(4) == pytest.approx(0.95 ** 0.25)
    slow, fast = Interval(100.0, 50.0, 200.0), Interval(10.0, 5.0, 20.0)
    ratio = product_interval([slow], [fast])
    assert (ratio.estimate, ratio.low, ratio.high) == (10.0, 2.5, 40.0)
    open_above = product_interval([Interval(100.0, 50.0, math.inf)], [fast])
    assert (open_above.low, open_above.high) == (2.5, math.inf)
    open_below = product_interval([fast], [Interval(100.0, 50.0, math.inf)])
    assert (open_below.low, open_below.high) == (0.0, 0.4)
    assert judge(product_interval([fast], [Interval(1.0, 0.0, math.inf)]), above=1.0).verdict == CANNOT_BE_JUDGED


def test_quantile_interval_by_hand():
    values = [float(v) for v in range(1, 21)]
    # the median at 95 %: ranks 6 and 15 of 20, as median_interval
    middle = quantile_interval(values, 0.5)
    assert (middle.low, middle.high) == (median_interval(values).low, median_interval(values).high) == (6.0, 15.0)
    # the upper quartile: P(Bin(20, 0.75) < l) <= 0.025 gives l = 11; P(B >= u) <= 0.025 gives u = 19
    upper = quantile_interval(values, 0.75)
    assert (upper.low, upper.high) == (11.0, 19.0)
    assert quantile_interval(values, 0.75, [False] * 18 + [True, True]).high == math.inf
    assert quantile_interval([1.0, 2.0, 3.0], 0.25).undecided == "too few seeds"


def test_an_interval_past_what_the_quantity_can_take_is_cut_to_it():
    # two seeds' mean robustness, 3.5 of 20 restarts with a Student-t half-width of 44.5
    wide = mean_interval([0.0, 7.0])
    assert wide.low < 0.0 and wide.high > 20.0
    cut = wide.clipped(0.0, 20.0)
    assert (cut.estimate, cut.low, cut.high) == (3.5, 0.0, 20.0)
    assert judge(cut, above=10.1, below=11.9).verdict == NOT_SEPARABLE
    assert mean_interval([3.0]).clipped(0.0, 20.0).undecided == "too few seeds"

"""Known answers of the experiments' analysis: CIs, the exploration rule, the non-Markov reference
points (by hand from the reward table), censoring."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.cartpole.analysis import censored_median, ratio
from benchmarks.cartpole.exploration_rule import choose_temperatures
from benchmarks.common.stats import mean_ci, order_statistic_rank, proportion_ci, t_quantile
from benchmarks.nonmarkov.reference import (
    best_memoryless_payoff,
    deterministic,
    memoryless_payoff,
    optimal_payoff,
    random_payoff,
    reference_points,
    td_fixed_point,
)


@pytest.mark.parametrize("df, expected", [(1, 12.706205), (4, 2.776445), (9, 2.262157), (19, 2.093024), (100, 1.983972)])
def test_t_quantiles_match_the_tables(df, expected):
    assert t_quantile(0.975, df) == pytest.approx(expected, abs=1e-5)


def test_mean_ci_by_hand():
    mean, half = mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    assert mean == 3.0
    assert half == pytest.approx(2.776445 * math.sqrt(2.5) / math.sqrt(5), abs=1e-5)
    assert math.isnan(mean_ci([7.0])[1])
    with pytest.raises(ValueError, match="at least one"):
        mean_ci([])


def test_wilson_intervals_match_the_tables():
    # Wilson's score interval at 95 %: 1 of 3 -> 6.1-79.2 %, 5 of 10 -> 23.7-76.3 %, 0 of 10 -> 0-27.8 %
    for (k, n), (low, high) in {(1, 3): (0.0615, 0.7923), (5, 10): (0.2366, 0.7634), (0, 10): (0.0, 0.2775)}.items():
        assert proportion_ci(k, n) == pytest.approx((low, high), abs=1e-4)
    with pytest.raises(ValueError, match="0 <= successes <= n"):
        proportion_ci(4, 3)


def test_random_payoff_by_hand():
    # from A: C (1 + 0)/2, D (-2 - 0.1)/2; from B: C (-2 + 0)/2, D (1 - 0.1)/2; each branch 1/2
    by_hand = 0.5 * (0.5 * 0.5 + 0.5 * -1.05) + 0.5 * (0.5 * -1.0 + 0.5 * 0.45)
    assert random_payoff() == pytest.approx(by_hand) == pytest.approx(-0.275)


def test_optimum_needs_no_memory_but_td_settles_on_zero():
    assert optimal_payoff() == pytest.approx(1.0)
    assert best_memoryless_payoff() == (pytest.approx(1.0), (0, 1, 0, 0))
    q = td_fixed_point(temperature=1.0, gamma=0.99)
    np.testing.assert_allclose(q[2], [-0.5, 0.0])  # C: (1 - 2) / 2 and 0
    np.testing.assert_allclose(q[3], [-0.5, -0.1])  # D: (-2 + 1) / 2 and -0.1
    np.testing.assert_allclose(q[0], q[1])  # A and B are indistinguishable to TD
    refs = reference_points()
    assert refs["td_greedy_policy"] == "0011" and refs["td_greedy"] == pytest.approx(0.0)
    assert refs["ptrace_good_greedy"] == pytest.approx(1.0)
    assert refs["td_behaviour"] < refs["ptrace_good_behaviour"]
    assert memoryless_payoff(deterministic((1, 0, 1, 1))) == pytest.approx(-0.05)  # A->D->-0.1, B->C->0


def _tuning(name, temperature, score):
    return {"key": {"algorithm": name, "settings": {"hyper": {"temperature": temperature}}}, "result": {"s": score}}


def test_exploration_rule_picks_each_learner_its_best_and_breaks_ties_towards_exploration():
    records = [_tuning("q", 0.01, 5), _tuning("q", 0.01, 7), _tuning("q", 0.1, 4),
               _tuning("c", 0.01, 3), _tuning("c", 0.1, 3)]
    chosen, means = choose_temperatures(records, lambda r: r["result"]["s"])
    assert chosen == {"q": 0.01, "c": 0.1}
    assert means["q"] == {0.01: 6.0, 0.1: 4.0}
    chosen_low, _ = choose_temperatures(records, lambda r: r["result"]["s"], higher_is_better=False)
    assert chosen_low["q"] == 0.1
    chosen_median, _ = choose_temperatures([*records, _tuning("q", 0.1, 100), _tuning("q", 0.1, 100)],
                                           lambda r: r["result"]["s"], statistic=np.median)
    assert chosen_median["q"] == 0.1


def _runs(learnt=(), censored=()):
    return ([{"censored": False, "trials_to_criterion": t, "trials": t} for t in learnt]
            + [{"censored": True, "trials_to_criterion": None, "trials": t, "stopped_by": "max_total_steps"} for t in censored])


def test_a_censored_median_is_bracketed_by_its_lower_bounds():
    """Learnt 10, 20, 30; censored after 5 and 100 trials: lower bounds 5 10 20 30 100 (median 20),
    with the censored at +inf 10 20 30 inf inf (median 30). Five runs are too few for a 95 % interval."""
    median = censored_median(_runs((10, 20, 30), (5, 100)))
    assert (median.low, median.high, median.n_censored, median.caps) == (20.0, 30.0, 2, ("max_total_steps",))
    assert not median.exact and not median.censored and (median.ci_low, median.ci_high) == (0.0, math.inf)
    assert median.text(interval=False) == "20-30 (2/5 c)"
    all_censored = censored_median(_runs((), (1000, 2000, 3000)))
    assert all_censored.censored and all_censored.low == 2000 and all_censored.text() == "≥ 2,000 (3/3 c)"


def test_median_intervals_are_the_binomial_order_statistics():
    # P(Bin(20, 1/2) <= 5) = 0.0207 <= 0.025 < P(<= 6) = 0.0577; P(Bin(10, 1/2) <= 1) = 0.0107 < 0.025 < 0.0547
    assert order_statistic_rank(20) == 6 and order_statistic_rank(10) == 2 and order_statistic_rank(5) == 0
    median = censored_median(_runs(range(1, 21)))
    assert (median.low, median.ci_low, median.ci_high) == (10.5, 6.0, 15.0) and median.exact
    with_censored = censored_median(_runs(range(1, 15), (500,) * 6))
    assert with_censored.ci_high == math.inf and with_censored.ci_low == 6.0


def test_ratios_of_censored_medians_are_bounds():
    fast, slow_censored = censored_median(_runs((10,) * 10)), censored_median(_runs((), (5000,) * 10))
    assert ratio(slow_censored, fast).text().startswith("≥ 500x")
    assert ratio(fast, slow_censored).text() == "≤ 0.00200x"
    assert ratio(slow_censored, slow_censored).text() == "unknown (both censored)"
    assert ratio(censored_median(_runs((1000,) * 10)), fast).text() == "100x [100-100]"


def test_welch_difference_by_hand():
    from benchmarks.common.stats import difference_ci

    a, b = [1.0, 2.0, 3.0], [4.0, 6.0, 8.0]
    difference, half = difference_ci(a, b)
    vx, vy = 1.0 / 3, 4.0 / 3  # sample variances 1 and 4 over n = 3
    df = int((vx + vy) ** 2 / (vx**2 / 2 + vy**2 / 2))  # 2.94 -> 2
    assert difference == -4.0
    assert half == pytest.approx(t_quantile(0.975, df) * math.sqrt(vx + vy))
    assert half > abs(difference)  # 4.303 * 1.29 > 4: the interval reaches 0

"""Known answers of the experiments' analysis: CIs, the exploration rule, the non-Markov reference
points (by hand from the reward table), censoring."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.cartpole import censored_median
from benchmarks.exploration_rule import choose_temperatures
from benchmarks.nonmarkov_reference import (
    best_memoryless_payoff,
    deterministic,
    memoryless_payoff,
    optimal_payoff,
    random_payoff,
    reference_points,
    td_fixed_point,
)
from benchmarks.stats import mean_ci, t_quantile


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


def test_censored_runs_count_as_never_learning():
    results = [{"censored": False, "trials_to_criterion": t} for t in (10, 20, 30)] + [{"censored": True}] * 2
    median, low, high = censored_median(results)
    assert (median, low) == (30.0, 20.0) and math.isinf(high)
    assert math.isinf(censored_median([{"censored": True}] * 3)[0])


def test_welch_difference_by_hand():
    from benchmarks.stats import difference_ci, verdict

    a, b = [1.0, 2.0, 3.0], [4.0, 6.0, 8.0]
    difference, half = difference_ci(a, b)
    vx, vy = 1.0 / 3, 4.0 / 3  # sample variances 1 and 4 over n = 3
    df = int((vx + vy) ** 2 / (vx**2 / 2 + vy**2 / 2))  # 2.94 -> 2
    assert difference == -4.0
    assert half == pytest.approx(t_quantile(0.975, df) * math.sqrt(vx + vy))
    assert verdict(difference, half) == "no clear difference"  # 4.303 * 1.29 > 4
    assert verdict(-4.0, 1.0) == "lower" and verdict(2.0, 1.0) == "higher"

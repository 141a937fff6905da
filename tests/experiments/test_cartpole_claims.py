"""The cart-pole claims' verdicts on made-up runs whose answers are known by construction."""

from __future__ import annotations

import pytest

from benchmarks.cartpole.claims import (
    AGREES,
    NOT_REPRODUCED,
    PARTLY,
    comparable_at_zero,
    conditions,
    hit_hardest,
    models_similar,
    orders_at_top,
    robustness_range,
)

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


def test_the_papers_orders_of_magnitude_agree_even_as_a_lower_bound():
    assert orders_at_top(_condition(_paper_pattern(1_000_000))).verdict == AGREES
    censored = orders_at_top(_condition(_paper_pattern(("censored", 2_000_000))))
    assert censored.verdict == AGREES and "QL / BOXES ≥ 1,990x" in censored.measured


def test_a_smaller_ratio_is_partly_and_ql_faster_than_boxes_is_not_reproduced():
    assert orders_at_top(_condition(_paper_pattern(50_000))).verdict == PARTLY  # 50x BOXES, 5x the others
    assert orders_at_top(_condition(_paper_pattern(500))).verdict == NOT_REPRODUCED


def test_nobody_learning_at_8_percent_is_not_reproduced():
    trials = {n: {0.0: 100, 0.08: ("censored", 200_000)} for n in LEARNERS}
    claim = orders_at_top(_condition(trials))
    assert claim.verdict == NOT_REPRODUCED and claim.measured.startswith("no learner learns at 8 %")
    assert hit_hardest(_condition(trials)).verdict == NOT_REPRODUCED


def test_hit_hardest_needs_the_largest_slowdown():
    assert hit_hardest(_condition(_paper_pattern(1_000_000))).verdict == AGREES  # 10,000x against 100x
    slow_ahc = _paper_pattern(1_000_000)
    slow_ahc["ahc"][0.08] = 5_000_000
    assert hit_hardest(_condition(slow_ahc)).verdict == NOT_REPRODUCED


@pytest.mark.parametrize("largest, verdict", [(900, AGREES), (2_500, PARTLY), (5_000, NOT_REPRODUCED)])
def test_comparable_at_zero_is_within_a_factor_of_ten(largest, verdict):
    trials = {n: {0.0: 100} for n in LEARNERS}
    trials["ahc"][0.0] = largest - 9  # seeds add 0-9: the median of 100..109 is 104.5
    claim = comparable_at_zero(_condition(trials))
    assert claim.verdict == verdict


def test_the_two_models_agree_when_their_runs_do():
    trials = _paper_pattern(1_000_000)
    one, two = _condition(trials), _condition(trials, model="normalised")
    assert models_similar(one, two).verdict == AGREES
    censored_in_one = {n: dict(levels) for n, levels in trials.items()}
    censored_in_one["qtrace"][0.08] = ("censored", 10**6)
    assert models_similar(_condition(censored_in_one), two).verdict != AGREES


def test_robustness_in_the_papers_range():
    trials = {n: {0.0: 100, 0.01: 100, 0.08: 1_000} for n in LEARNERS}
    assert robustness_range(_condition(trials, robustness=11), "low noise").verdict == AGREES
    assert robustness_range(_condition(trials, robustness=3), "low noise").verdict == PARTLY  # similar, out of range

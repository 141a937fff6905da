"""The study's numbers on hand-made records whose answers are known exactly."""

from __future__ import annotations

import pytest

from benchmarks.study4.analysis import summarise_domain, variant_name, verdicts
from benchmarks.study4.domains import DOMAINS
from benchmarks.study4.grid import SCALES, get_scale, log_grid, study_grid

STEPS = (0.01, 0.1, 1.0)


def records(domain: str, table: dict[str, list], seeds=(0, 1, 2)) -> list[dict]:
    """One record per (variant, step size, seed) with the same score for every seed."""
    out = []
    for variant, scores in table.items():
        for step, score in zip(STEPS, scores):
            settings = {"step_size": step, "episodes": 5}
            algorithm = "ctrace"
            if variant != "ctrace":
                algorithm, settings["lambda"] = "sarsa_lambda", float(variant.rstrip("a"))
                if variant.endswith("a"):
                    settings["trace"] = "accumulating"
            for seed in seeds:
                key = {"algorithm": algorithm, "domain": domain, "settings": settings, "seed": seed}
                out.append({"key": key, "result": {"score": score, "curve": [score] if score is not None else None,
                                                   "diverged": score is None, "steps": 1}})
    return out


def test_known_peaks_sensitivities_and_verdicts():
    table = {"ctrace": [-100.0, -100.0, -100.0], "0": [-300.0, -50.0, -300.0], "0.9": [-400.0] * 3}
    s = summarise_domain(records("puddle", table), DOMAINS["puddle"], bootstrap=50)
    assert s.value_range == 350.0 and s.tuned == "SARSA(λ=0)" and s.seeds == 3
    c, t = s.variants["C-Trace"], s.variants["SARSA(λ=0)"]
    assert c.peak == -100.0 and t.peak == -50.0 and t.best_step_size == 0.1
    assert c.sensitivity == 0.0
    assert t.sensitivity == pytest.approx(500 / 3 / 350)
    assert s.peak_difference == -50.0 and s.peak_difference_ci == (-50.0, -50.0)  # no seed variation
    assert s.sensitivity_difference == pytest.approx(-500 / 3 / 350)
    assert c.tolerant_share == 1.0 and t.tolerant_share == pytest.approx(1 / 3)
    assert c.tolerant_decades == pytest.approx(3.0)  # 3 grid points, one decade apart
    assert c.near_best_share == 0.0 and t.near_best_share == pytest.approx(1 / 3)  # 50/350 > 10 % off the best
    assert list(c.half_widths) == [0.0, 0.0, 0.0]
    assert verdicts(s) == {"speed": "SARSA(λ=0) faster", "sensitivity": "C-Trace much less sensitive"}


def test_a_small_sensitivity_difference_is_not_much():
    table = {"ctrace": [-100.0, -90.0, -100.0], "0": [-92.0, -80.0, -92.0]}
    s = summarise_domain(records("puddle", table), DOMAINS["puddle"], bootstrap=20)
    assert s.sensitivity_difference == pytest.approx((20 / 3 - 8) / 20)  # L: 1/3 against 0.4
    assert verdicts(s)["sensitivity"] == "C-Trace less sensitive"


def test_lower_is_better_on_the_chain_and_similar_speed():
    table = {"ctrace": [0.30, 0.11, 0.30], "0.5": [0.5, 0.10, 0.5]}
    s = summarise_domain(records("chain", table), DOMAINS["chain"], bootstrap=20)
    assert s.tuned == "SARSA(λ=0.5)"
    assert s.variants["SARSA(λ=0.5)"].peak == pytest.approx(0.10)  # reported in RMS units
    assert s.variants["SARSA(λ=0.5)"].curves[1] == [pytest.approx(0.10)]  # curves too
    assert s.peak_difference == pytest.approx(-0.01)  # performance = -RMS: C-Trace slightly worse
    assert verdicts(s)["speed"] == "similar"  # 0.01 is under 10 % of the range 0.4
    assert verdicts(s)["sensitivity"] == "C-Trace much less sensitive"  # L 0.317 against 0.667


def test_accumulating_traces_are_shown_but_not_tuned_over():
    table = {"ctrace": [-10.0] * 3, "0.9": [-20.0] * 3, "0.9a": [-1.0] * 3}
    s = summarise_domain(records("puddle", table), DOMAINS["puddle"], bootstrap=5)
    assert s.tuned == "SARSA(λ=0.9)"
    assert s.value_range == 10.0  # set by C-Trace and replacing traces only
    assert s.variants["SARSA(λ=0.9, accumulating)"].peak == -1.0


def test_a_diverged_run_counts_as_the_worst_score():
    table = {"ctrace": [-10.0, -10.0, -10.0], "0": [-20.0, -5.0, None]}
    s = summarise_domain(records("puddle", table), DOMAINS["puddle"], bootstrap=10)
    assert s.variants["SARSA(λ=0)"].means[2] == -20.0
    assert list(s.variants["SARSA(λ=0)"].diverged) == [0, 0, 3]


def test_bootstrap_interval_covers_seed_variation():
    rows = records("puddle", {"ctrace": [-1.0, -1.0, -1.0], "0": [-2.0, -2.0, -2.0]}, seeds=(0,))
    rows += records("puddle", {"ctrace": [-3.0, -3.0, -3.0], "0": [-2.0, -2.0, -2.0]}, seeds=(1,))
    s = summarise_domain(rows, DOMAINS["puddle"], bootstrap=400)
    low, high = s.variants["C-Trace"].peak_ci
    assert low == -3.0 and high == -1.0  # resamples of two seeds: means -3, -2 or -1


def test_missing_records_and_algorithms_are_errors():
    with pytest.raises(ValueError, match="run the sweep first"):
        summarise_domain([], DOMAINS["puddle"])
    with pytest.raises(ValueError, match="needs C-Trace and SARSA"):
        summarise_domain(records("puddle", {"ctrace": [-1.0, -2.0, -3.0]}), DOMAINS["puddle"], bootstrap=5)


def test_grid():
    assert log_grid(2) == (0.01, 0.0316, 0.1, 0.3162, 1.0)
    assert len(log_grid(4)) == 9
    quick = SCALES["quick"]
    keys = study_grid(quick)
    per_domain = len(quick.step_sizes) * (1 + len(quick.lambdas)) * len(quick.seeds)
    assert len(keys) == 4 * per_domain
    assert {variant_name(k) for k in keys} == {"C-Trace", "SARSA(λ=0)", "SARSA(λ=0.9)"}
    assert all("lambda" not in k["settings"] for k in keys if k["algorithm"] == "ctrace")
    with pytest.raises(ValueError, match="use one of"):
        get_scale("huge")
    assert get_scale("full") is SCALES["paper"]  # the paper scale's former name


def test_the_papers_claims_by_the_one_rule():
    from benchmarks.study4.report import claim_verdicts

    # puddle: SARSA(λ=0) 50 better at its peak (range 350: tolerance 35), C-Trace's L 0.48 lower
    table = {"ctrace": [-100.0, -100.0, -100.0], "0": [-300.0, -50.0, -300.0], "0.9": [-400.0] * 3}
    s = summarise_domain(records("puddle", table), DOMAINS["puddle"], bootstrap=50)
    judged = claim_verdicts(s)
    assert judged["speed"].verdict == "disagrees"  # ΔPeak -50 [-50, -50]: outside ±35
    assert judged["sensitivity"].verdict == "agrees"  # ΔL -0.48: below -0.1
    # a lower L by less than 0.1 of the range is "less", not "much less": the claim disagrees
    small = summarise_domain(records("puddle", {"ctrace": [-100.0, -90.0, -100.0], "0": [-92.0, -80.0, -92.0]}),
                             DOMAINS["puddle"], bootstrap=20)
    assert claim_verdicts(small)["sensitivity"].verdict == "disagrees"
    # the chain's claim is the reverse: TD(λ) markedly faster; 0.01 of a range 0.4 is not markedly
    chain = summarise_domain(records("chain", {"ctrace": [0.30, 0.11, 0.30], "0.5": [0.5, 0.10, 0.5]}),
                             DOMAINS["chain"], bootstrap=20)
    assert claim_verdicts(chain)["speed"].verdict == "disagrees"

"""The quick report says first that it is not evidence, shows no interval past what a quantity can
take, and has one claims table (hand-made records: no runs)."""

from __future__ import annotations

from benchmarks import reproduce
from benchmarks.common.stats import format_ci


def _nonmarkov(name: str, payoffs: list[float]) -> list[dict]:
    return [{"key": {"algorithm": name, "seed": seed, "settings": {"trials": 1_000}}, "elapsed_s": 1.0,
             "result": {"mean_payoff": p, "greedy_payoff": 1.0 if p > 0.5 else 0.0}} for seed, p in enumerate(payoffs)]


def _quick_report(tmp_path) -> str:
    records = [*_nonmarkov("ptrace", [0.1, 0.87]), *_nonmarkov("qlearning", [-0.2, -0.18]),
               *_nonmarkov("ctrace", [0.2, 0.3])]
    return reproduce.write_summary("quick", tmp_path, {"nonmarkov": records}, elapsed=1.0)


def test_the_quick_report_says_first_that_it_is_not_evidence(tmp_path):
    lines = _quick_report(tmp_path).splitlines()
    first = next(line for line in lines[1:] if line.strip())
    assert first.startswith("**Quick scale: a check that the pipeline runs, not evidence.**")
    paper = reproduce.write_summary("paper", tmp_path, {"nonmarkov": _nonmarkov("ptrace", [0.1, 0.2])}, elapsed=1.0)
    assert "not evidence" not in paper


def test_intervals_stop_at_what_the_payoff_can_take(tmp_path):
    # two seeds, 0.1 and 0.87: mean 0.485, Student-t half-width 4.89, past the payoff's range [-2, 1]
    assert format_ci([0.1, 0.87]) == "0.485 ± 4.892"
    assert format_ci([0.1, 0.87], within=(-2.0, 1.0)) == "0.485 [-2.000 to 1.000]"
    assert format_ci([0.1, 0.12, 0.11], within=(-2.0, 1.0)) == format_ci([0.1, 0.12, 0.11])  # inside: unchanged
    report = _quick_report(tmp_path)
    assert "| ptrace | 0.485 [-2.000 to 1.000] |" in report and "± 4.892" not in report


def test_one_claims_table(tmp_path):
    report = _quick_report(tmp_path)
    assert report.count("| claim | measured | verdict |") == 1
    assert "Counted once per claim and set of runs: " in report

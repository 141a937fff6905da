"""Experiment 2's section of REPORT.md and its rows of the claims table."""

from __future__ import annotations

from typing import Any

from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import format_ci
from benchmarks.common.verdicts import difference_interval, judge
from benchmarks.nonmarkov.protocol import GAMMA, TEMPERATURE
from benchmarks.nonmarkov.reference import PAYOFF_RANGE, reference_points


def _by_algorithm(records: list[dict[str, Any]], metric) -> dict[str, list[float]]:
    grouped: dict[str, list[float]] = {}
    for record in records:
        grouped.setdefault(record["key"]["algorithm"], []).append(metric(record))
    return grouped


def _comparison(claim: str, values: dict[str, list[float]], a: str, b: str, unit: str, digits: int = 3) -> list[str]:
    """One row of the claims table: the claim "a scores higher than b", judged on Welch's interval of
    the difference by the one rule."""
    if a not in values or b not in values:
        return [claim, f"not measured ({a} or {b} missing)", "cannot be judged (not run)", f"nonmarkov {a} {b}"]
    width = PAYOFF_RANGE[1] - PAYOFF_RANGE[0]  # a difference of two mean payoffs cannot leave ±width
    difference = difference_interval(values[a], values[b]).clipped(-width, width)
    return [claim, f"{a} − {b} = {difference.text(digits=digits)} {unit}", str(judge(difference, above=0.0)),
            f"nonmarkov {a} {b}"]


def summary(records: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    payoff = _by_algorithm(records, lambda r: r["result"]["mean_payoff"])
    optimal = _by_algorithm(records, lambda r: float(r["result"]["greedy_payoff"] == 1.0))
    refs = reference_points(TEMPERATURE, GAMMA)
    trials = records[0]["key"]["settings"]["trials"]
    seeds = sorted({r["key"]["seed"] for r in records})
    rows = [[n, format_ci(v, within=PAYOFF_RANGE), f"{int(sum(optimal[n]))}/{len(v)}"] for n, v in payoff.items()]
    lines = [
        "## 2. Non-Markov decision problem (the paper's Table 1)",
        "",
        f"{trials:,} trials per run, seeds {seeds[0]}-{seeds[-1]}, average payoff per trial including learning. "
        f"Reference points by exact enumeration: random {refs['random']:.3f}, optimal {refs['optimal']:.3f} "
        f"(a memoryless policy achieves it), best a TD learner settles on {refs['td_greedy']:.3f}; acting with "
        f"Boltzmann T = 1 at the TD fixed point gives {refs['td_behaviour']:.3f}, at P-Trace's good fixed point "
        f"{refs['ptrace_good_behaviour']:.3f}. Full table per seed: [nonmarkov/report.md](nonmarkov/report.md).",
        "",
        markdown_table(["algorithm", "payoff per trial (mean ± 95 % CI)", "runs ending on the optimal policy"], rows),
        "",
        "![non-Markov payoff](nonmarkov/payoff_curves.png)",
        "",
    ]
    claims = [
        _comparison("Non-Markov: actual returns (P-Trace) beat 1-step TD (QL)", payoff, "ptrace", "qlearning", "per trial"),
        _comparison("Non-Markov: C-Trace beats 1-step QL", payoff, "ctrace", "qlearning", "per trial"),
        _comparison("Non-Markov: pure actual returns (P-Trace) beat the TD hybrid Q-Trace (our reading of the argument)", payoff, "ptrace", "qtrace", "per trial"),
    ]
    return lines, claims

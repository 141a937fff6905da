"""Experiment 1's section of REPORT.md: the headline table of the primary grid, the count of every
claim row's verdicts (the rows themselves are in the experiment's report), and the rows of REPORT.md's
claims table."""

from __future__ import annotations

from typing import Any

from benchmarks.cartpole import report as cartpole_report
from benchmarks.cartpole.protocol import HEADLINE_LEVELS, RESTARTS, choose
from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import format_ci
from benchmarks.common.verdicts import evidence_key


def summary(records: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """Section 1: the headline learning times and robustness of the primary grid, the full claims
    table (every claim per reading, model and temperature); the main table gets the primary rows and
    each reading's "orders of magnitude at 8 %" row."""
    tuning, primary, variants, deep = cartpole_report.split(records)
    chosen = choose(tuning)[0]
    found = cartpole_report.claims(primary, variants, chosen)
    names = cartpole_report.learner_names(primary)
    rows = []
    primary_conditions = cartpole_report.primary_conditions(primary, chosen)
    for condition in primary_conditions:
        shown = [level for level in HEADLINE_LEVELS if level in condition.levels()]
        for name in names:
            medians = [condition.median(name, level) for level in shown]
            robust = [format_ci(condition.robustness(name, [level]), 1, within=(0, RESTARTS)) for level in (shown[0], shown[-1])]
            rows.append([condition.label, cartpole_report.display(name),
                         *[m.text(interval=False) if m else "-" for m in medians], *robust])
        header_levels = shown
    # the grid's own caps (a continued run has a larger step cap)
    caps = {"max_trials": primary[0]["key"]["settings"]["max_trials"],
            "max_steps": min(r["key"]["settings"]["max_steps"] for r in primary)}
    lines = [
        "## 1. Noisy pole-and-cart",
        "",
        f"{len(primary):,} primary runs: the literal reading of the noise (sensor noise and a disturbance of the true "
        f"state every step), both noise models, {cartpole_report.runs_per_cell(*primary_conditions)} seeds per cell, random start "
        f"states, caps {caps['max_trials']:,} trials or {caps['max_steps']:,} steps; {len(variants):,} variant runs "
        "(alternative readings on model 1, the zero start, the temperature). "
        + cartpole_report.CENSORED + " " + cartpole_report.censoring_summary(primary, variants)
        + " Per-level tables, the exploration rule, every variant and the SB3 baselines "
        "(an earlier protocol): [cartpole/report.md](cartpole/report.md).",
        "",
        markdown_table(["reading, model", "algorithm", *[f"median trials, {level:.0%}" for level in header_levels],
                        f"robustness {header_levels[0]:.0%}", f"robustness {header_levels[-1]:.0%}"], rows),
        "",
        "![learning time](cartpole/learning_time.png)",
        "",
        "![robustness](cartpole/robustness.png)",
        "",
    ]
    headline = [c for c in found if c.condition.startswith("literal") and "T =" not in c.condition
                and "zero start" not in c.condition or c.claim.startswith("(1) at 8 %")]
    lines += [
        f"The claims table above holds the primary grid's rows and each reading's orders-of-magnitude row; every "
        f"claim row, per reading, model, start and temperature, is in [cartpole/report.md](cartpole/report.md) "
        f"(thresholds, ours since the claims are qualitative: `benchmarks/cartpole/claims.py`). Over all "
        f"{len(found)} rows: {cartpole_report.claims_tally(found)}.",
        "",
    ]
    return lines, [[f"Cart-pole ({c.condition}): {c.claim}", c.measured, str(c.outcome), evidence_key(sorted(c.runs))]
                   for c in headline]

"""Reproduce the paper: run its three experiments and the conclusion's study at one scale and
write ``REPORT.md``.

::

    python -m benchmarks.reproduce --scale quick    # a few minutes; benchmarks/results/scratch/quick/REPORT.md
    python -m benchmarks.reproduce --scale paper    # the committed benchmarks/results/REPORT.md

Each experiment resumes from its results files, so a rerun after a kill only does missing runs,
and a rerun of a finished scale only rewrites the reports. The summary states each of the
paper's claims beside the measured comparison (Welch 95 % interval of the difference of means
over seeds); at the paper scale it appends the discussion in ``benchmarks/discussion.md``.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks import cartpole, hexapod, nonmarkov, step_size_study
from benchmarks.hexapod_physics.report import report_section as hexapod_physics_section
from benchmarks.experiment_cli import RESULTS_ROOT, SCALES, SweepOptions
from benchmarks.markdown import markdown_table
from benchmarks.nonmarkov_reference import reference_points
from benchmarks.stats import difference_ci, format_ci, verdict
from sb3_traces.common.docstrings import first_sentence

DISCUSSION = Path(__file__).resolve().parent / "discussion.md"


def _by_algorithm(records: list[dict[str, Any]], metric) -> dict[str, list[float]]:
    grouped: dict[str, list[float]] = {}
    for record in records:
        grouped.setdefault(record["key"]["algorithm"], []).append(metric(record))
    return grouped


def _comparison(claim: str, values: dict[str, list[float]], a: str, b: str, unit: str, digits: int = 3,
                lower_is_better: bool = False) -> list[str]:
    """One row of the claims table: the claim "a is better than b" against Welch's interval."""
    if a not in values or b not in values:
        return [claim, f"not measured ({a} or {b} missing)", "-"]
    difference, half = difference_ci(values[a], values[b])
    measured = f"{a} − {b} = {difference:.{digits}f} ± {half:.{digits}f} {unit}"
    outcome = verdict(difference, half)
    better, worse = ("lower", "higher") if lower_is_better else ("higher", "lower")
    label = {better: "agrees", worse: "disagrees (the other way round)"}.get(outcome, "no clear difference")
    return [claim, measured, label]


def worker_time(seconds: float) -> str:
    """A total of runs' wall times in the largest unit that reads well (hours, minutes or seconds)."""
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} worker-hours"
    if seconds >= 60:
        return f"{seconds / 60:.1f} worker-minutes"
    return f"{seconds:.1f} worker-seconds"


def nonmarkov_section(records: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    payoff = _by_algorithm(records, lambda r: r["result"]["mean_payoff"])
    optimal = _by_algorithm(records, lambda r: float(r["result"]["greedy_payoff"] == 1.0))
    refs = reference_points(nonmarkov.TEMPERATURE, nonmarkov.GAMMA)
    trials = records[0]["key"]["settings"]["trials"]
    seeds = sorted({r["key"]["seed"] for r in records})
    rows = [[n, format_ci(v), f"{int(sum(optimal[n]))}/{len(v)}"] for n, v in payoff.items()]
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


def hexapod_section(records: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """Section 3 and its claims rows, from ``hexapod.run``'s records (``hexapod_report``)."""
    from benchmarks.hexapod_report import summary

    return summary(records)


def cartpole_section(records: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """Section 1: the headline learning times and robustness of the primary grid, the full claims
    table (every claim per reading, model and temperature); the main table gets the primary rows and
    each reading's "orders of magnitude at 8 %" row."""
    from benchmarks import cartpole_report

    tuning, primary, variants, deep = cartpole_report.split(records)
    chosen = cartpole.choose(tuning)[0]
    found = cartpole_report.claims(primary, variants, chosen)
    names = cartpole_report.learner_names(primary)
    rows = []
    primary_conditions = cartpole_report.primary_conditions(primary, chosen)
    for condition in primary_conditions:
        shown = [level for level in cartpole.HEADLINE_LEVELS if level in condition.levels()]
        for name in names:
            medians = [condition.median(name, level) for level in shown]
            robust = [format_ci(condition.robustness(name, [level]), 1) for level in (shown[0], shown[-1])]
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
        "### The paper's claims, per reading, model and temperature",
        "",
        "Thresholds (ours; the claims are qualitative) in `benchmarks/cartpole_claims.py`.",
        "",
        markdown_table(["claim", "reading, model", "measured", "verdict"], [c.row() for c in found]),
        "",
    ]
    headline = [c for c in found if c.condition.startswith("literal") and "T =" not in c.condition
                and "zero start" not in c.condition or c.claim.startswith("(1) at 8 %")]
    return lines, [[f"Cart-pole ({c.condition}): {c.claim}", c.measured, c.verdict] for c in headline]


def study4_section(report: Path, out: Path) -> list[str]:
    """Section 4: the conclusion's step-size study (its own report, linked, with its headline table)."""
    text = report.read_text()
    start = text.find("| domain |")
    table = text[start:text.find("\n\n", start)] if start >= 0 else ""
    link = report.relative_to(out).as_posix()
    return [
        "## 4. The conclusion's study: C-Trace against SARSA(lambda), step-size sensitivity",
        "",
        f"Set-up, sensitivity measure, claim-by-claim verdicts and discussion: [{link}]({link}).",
        "",
        table,
        "",
        f"![score against step size]({report.parent.relative_to(out).as_posix()}/step_size_sensitivity.png)",
        "",
    ]


def write_summary(
    scale: str, out: Path, results: dict[str, list[dict[str, Any]]], elapsed: float, study4_report: Path | None = None
) -> str:
    sections, claims = [], []
    run_seconds = sum(r["elapsed_s"] for records in results.values() for r in records)
    if results.get("cartpole"):  # the continued runs' first legs were run too
        from benchmarks.cartpole_report import superseded

        run_seconds += sum(r["elapsed_s"] for r in superseded(out / "cartpole", results["cartpole"]))
    for name, section in (("cartpole", cartpole_section), ("nonmarkov", nonmarkov_section), ("hexapod", hexapod_section)):
        if results.get(name):
            lines, found = section(results[name])
            sections += lines
            claims += found
    text = [
        f"# Reproducing Pendrith & Ryan (ICML 1996): {scale} scale",
        "",
        f"Made by `python -m benchmarks.reproduce --scale {scale}` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
        f"this invocation {elapsed / 60:.1f} min, the runs {worker_time(run_seconds)} in all, measured per run on a "
        "2-core machine shared with other jobs). Every run is seeded; the raw "
        "per-run results are the `results.jsonl` files next to each experiment's report. Intervals are two-sided "
        "Student-t 95 % intervals over seeds (differences: Welch).",
        "",
        "## How these results were made",
        "",
        markdown_table(["experiment", "command (one experiment alone)", "report"], [
            ["1. noisy pole-and-cart", f"`python -m benchmarks.cartpole --scale {scale}`", "[cartpole/report.md](cartpole/report.md)"],
            ["2. non-Markov problem", f"`python -m benchmarks.nonmarkov --scale {scale}`", "[nonmarkov/report.md](nonmarkov/report.md)"],
            ["3. hexapod", f"`python -m benchmarks.hexapod --scale {scale}`", "[hexapod/report.md](hexapod/report.md)"],
            ["4. step-size study", f"`python -m benchmarks.step_size_study --scale {scale}`",
             "[study4/REPORT.md](study4/REPORT.md)"],
        ]),
        "",
        "Scales, seeds and budgets are the `SCALES` tables at the top of each module; the reports state "
        "them. `--backend ray --ray-address auto` runs the same sweep on a Ray cluster; a killed sweep resumes.",
        "",
        "## The paper's claims against the measurements",
        "",
        "Claims as the paper's abstract and text state them (its own tables are not available here; "
        "the protocols: docs/experiments.md); "
        "'agrees' = the 95 % Welch interval of the difference excludes 0 in the claimed direction.",
        "",
        markdown_table(["claim", "measured", "verdict"], claims),
        "",
        *sections,
        hexapod_physics_section(out / "hexapod_physics"),  # run on its own: python -m benchmarks.hexapod_physics
        *(study4_section(study4_report, out) if study4_report else []),
    ]
    if scale == "paper" and DISCUSSION.exists():
        text += [DISCUSSION.read_text()]
    report = "\n".join(text)
    (out / "REPORT.md").write_text(report)
    return report


def refresh_cartpole(out: Path, records: list[dict[str, Any]]) -> str:
    """Rewrite the cart-pole parts of an existing ``REPORT.md`` in ``out`` from ``records`` without
    running anything (the other experiments' sections stay as they are): section 1, the cart-pole
    rows of the claims table, and the appended discussion (as ``discussion.md`` now reads)."""
    path = out / "REPORT.md"
    text = path.read_text()
    lines, claims = cartpole_section(records)
    start, end = text.index("## 1. Noisy pole-and-cart"), text.index("## 2. ")
    text = text[:start] + "\n".join(lines) + "\n" + text[end:]
    table = [line for line in text.splitlines() if line.startswith("| Cart-pole")]
    if table:
        rows = markdown_table(["claim", "measured", "verdict"], claims).splitlines()[2:]
        first = text.index(table[0])
        last = text.index(table[-1]) + len(table[-1])
        text = text[:first] + "\n".join(rows) + text[last:]
    if DISCUSSION.exists() and "## Discussion" in text:
        text = text[:text.index("## Discussion")] + DISCUSSION.read_text()
    path.write_text(text)
    return text


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.reproduce", description=first_sentence(__doc__))
    parser.add_argument("--scale", choices=SCALES, default="quick")
    parser.add_argument("--out", type=Path, default=None, help="root folder (default: results/ or results/scratch/quick/)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ray-address", default=None)
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--only", nargs="*", choices=("cartpole", "nonmarkov", "hexapod", "study4"), default=None,
                        help="run only these experiments (the summary also covers the others' runs already in their results files)")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing; write every report from the runs already in the results files")
    args = parser.parse_args(argv)
    out = args.out or (RESULTS_ROOT if args.scale == "paper" else RESULTS_ROOT / "scratch" / args.scale)
    options = SweepOptions(args.backend, args.workers, args.ray_address, not args.no_progress, args.report_only)
    start = time.perf_counter()
    results = {}
    for name, module in (("nonmarkov", nonmarkov), ("hexapod", hexapod), ("cartpole", cartpole)):
        selected = args.only is None or name in args.only
        if selected or any((out / name).glob("*.jsonl")):
            results[name] = module.run(args.scale, out / name, options if selected else replace(options, report_only=True))
    study4_report = None
    study4_selected = args.only is None or "study4" in args.only
    if study4_selected or (out / "study4" / f"results_{args.scale}.jsonl").exists():
        study4_report = step_size_study.run(
            args.scale, out / "study4", max_workers=args.workers, progress_bar=not args.no_progress, backend=args.backend,
            ray_address=args.ray_address, report_only=args.report_only or not study4_selected
        )
    write_summary(args.scale, out, results, time.perf_counter() - start, study4_report)
    print(f"wrote {out / 'REPORT.md'}")


if __name__ == "__main__":
    main(sys.argv[1:])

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
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

from benchmarks.cartpole import summary as cartpole_summary
from benchmarks.cartpole.report import superseded
from benchmarks.cartpole.run import run as run_cartpole
from benchmarks.common.experiment_cli import RESULTS_ROOT, SCALES, SweepOptions
from benchmarks.common.markdown import markdown_table
from benchmarks.common.verdicts import tally, tally_text
from benchmarks.common.worker_time import worker_seconds, worker_time
from benchmarks.hexapod import report as hexapod_report
from benchmarks.hexapod.run import run as run_hexapod
from benchmarks.hexapod_physics.report import report_section as hexapod_physics_section
from benchmarks.nonmarkov import summary as nonmarkov_summary
from benchmarks.nonmarkov.run import run as run_nonmarkov
from benchmarks.study4 import summary as study4_summary
from benchmarks.study4.run import run as run_study4
from sb3_traces.common.docstrings import first_sentence
from sb3_traces.sweep import ResultsFile

DISCUSSION = Path(__file__).resolve().parent / "discussion.md"


@dataclass(frozen=True)
class Experiment:
    """One experiment of REPORT.md: how it runs and what it adds to the report.

    :param name: its results folder under the output root (and its ``--only`` choice)
    :param title: its row of the "How these results were made" table
    :param command: the module of ``python -m benchmarks.<command>``
    :param report: its own report, relative to its folder
    :param run: ``run(scale, folder, options) -> records``: the sweep (or, report-only, the runs on file)
    :param section: ``section(records) -> (lines, claims rows)``: its section and its rows of the claims
        table, each ``[claim, measured, verdict, evidence]`` (``evidence`` names the set of runs the
        verdict rests on: rows sharing it and the claim are counted once)
    :param extra_seconds: worker seconds its records do not hold (e.g. the first legs of continued runs)
    """

    name: str
    title: str
    command: str
    report: str
    run: Callable[[str, Path, SweepOptions], list[dict[str, Any]]]
    section: Callable[[list[dict[str, Any]]], tuple[list[str], list[list[str]]]]
    extra_seconds: Callable[[Path, list[dict[str, Any]]], float] = lambda folder, records: 0.0


def _continued_first_legs(folder: Path, records: list[dict[str, Any]]) -> float:
    return worker_seconds(superseded(folder, records))


#: the experiments with records, in the order REPORT.md shows them (a new one: one entry here)
EXPERIMENTS = (
    Experiment("cartpole", "1. noisy pole-and-cart", "cartpole", "report.md", run_cartpole, cartpole_summary.summary,
               _continued_first_legs),
    Experiment("nonmarkov", "2. non-Markov problem", "nonmarkov", "report.md", run_nonmarkov, nonmarkov_summary.summary),
    Experiment("hexapod", "3. hexapod", "hexapod", "report.md", run_hexapod, hexapod_report.summary),
)
#: at quick scale, before anything else: nothing there is evidence
QUICK_WARNING = [
    "**Quick scale: a check that the pipeline runs, not evidence.** Every run here is a few seconds to a "
    "few minutes long (budgets and seeds: the `quick` rows of each `SCALES` table), far short of the "
    "paper's; the verdicts below only show that the rule runs, and most must read *cannot be judged* or "
    "*not separable*. The paper-scale results are `benchmarks/results/REPORT.md`.",
    "",
]
#: the order they run in (shortest first)
RUN_ORDER = ("nonmarkov", "hexapod", "cartpole")
#: study 4 keeps its own report (``REPORT.md`` of its folder); REPORT.md links it and shows its headline table
STUDY4 = ("4. step-size study", "study4", "study4/REPORT.md")


def write_summary(
    scale: str, out: Path, results: dict[str, list[dict[str, Any]]], elapsed: float, study4_report: Path | None = None
) -> str:
    sections, claims, cost = [], [], {}
    for experiment in EXPERIMENTS:
        records = results.get(experiment.name)
        if records:
            cost[experiment.name] = worker_seconds(records) + experiment.extra_seconds(out / experiment.name, records)
            lines, found = experiment.section(records)
            sections += lines
            claims += found
    study4_runs = out / "study4" / f"results_{scale}.jsonl"
    if study4_report and study4_runs.exists():
        cost["study4"] = worker_seconds(ResultsFile(study4_runs).read())

    def spent(name: str) -> str:
        return worker_time(cost[name]) if name in cost else "-"

    made = [[e.title, f"`python -m benchmarks.{e.command} --scale {scale}`", f"[{e.name}/{e.report}]({e.name}/{e.report})",
             spent(e.name)] for e in EXPERIMENTS]
    made.append([STUDY4[0], f"`python -m benchmarks.{STUDY4[1]} --scale {scale}`", f"[{STUDY4[2]}]({STUDY4[2]})", spent("study4")])
    text = [
        f"# Reproducing Pendrith & Ryan (ICML 1996): {scale} scale",
        "",
        *(QUICK_WARNING if scale == "quick" else []),
        f"Made by `python -m benchmarks.reproduce --scale {scale}` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
        f"this invocation {elapsed / 60:.1f} min, the runs {worker_time(sum(cost.values()))} in all, each run's wall "
        "time summed from its record, on a 2-core machine shared with other jobs). Every run is seeded; the raw "
        "per-run results are the `results.jsonl` files next to each experiment's report. Intervals are two-sided "
        "95 % intervals over seeds: Student t for means, Welch for differences, order statistics for medians.",
        "",
        "## How these results were made",
        "",
        markdown_table(["experiment", "command (one experiment alone)", "report", "the runs' worker time"], made),
        "",
        "Scales, seeds and budgets are the `SCALES` tables of each experiment's `protocol.py`; the reports state "
        "them. `--backend ray --ray-address auto` runs the same sweep on a Ray cluster; a killed sweep resumes.",
        "",
        "## The paper's claims against the measurements",
        "",
        "Claims as the paper's abstract and text state them (its own tables are not available here; "
        "the protocols: docs/experiments.md). Every verdict follows the one rule stated in docs/experiments.md "
        "(\"How a verdict is drawn\"): *agrees* or *disagrees* when the 95 % interval of the quantity the claim is "
        "about lies wholly on one side, *not separable* when it reaches both, *cannot be judged* when the runs "
        "cannot decide.",
        "",
        markdown_table(["claim", "measured", "verdict"], [row[:3] for row in claims]),
        "",
        f"Counted once per claim and set of runs: {tally_text(tally((row[0], row[3], row[2].split(' (')[0]) for row in claims))}.",
        "",
        *sections,
        hexapod_physics_section(out / "hexapod_physics"),  # run on its own: python -m benchmarks.hexapod_physics
        *(study4_summary.summary(study4_report, out) if study4_report else []),
    ]
    if scale == "paper" and DISCUSSION.exists():
        text += [DISCUSSION.read_text()]
    report = "\n".join(text)
    (out / "REPORT.md").write_text(report)
    return report


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.reproduce", description=first_sentence(__doc__))
    parser.add_argument("--scale", choices=SCALES, default="quick")
    parser.add_argument("--out", type=Path, default=None, help="root folder (default: results/ or results/scratch/quick/)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ray-address", default=None)
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--only", nargs="*", choices=(*(e.name for e in EXPERIMENTS), "study4"), default=None,
                        help="run only these experiments (the summary also covers the others' runs already in their results files)")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing; write every report from the runs already in the results files")
    args = parser.parse_args(argv)
    out = args.out or (RESULTS_ROOT if args.scale == "paper" else RESULTS_ROOT / "scratch" / args.scale)
    options = SweepOptions(args.backend, args.workers, args.ray_address, not args.no_progress, args.report_only)
    start = time.perf_counter()
    results = {}
    by_name = {e.name: e for e in EXPERIMENTS}
    for name in RUN_ORDER:
        selected = args.only is None or name in args.only
        if selected or any((out / name).glob("*.jsonl")):
            results[name] = by_name[name].run(args.scale, out / name, options if selected else replace(options, report_only=True))
    study4_report = None
    study4_selected = args.only is None or "study4" in args.only
    if study4_selected or (out / "study4" / f"results_{args.scale}.jsonl").exists():
        study4_report = run_study4(
            args.scale, out / "study4", max_workers=args.workers, progress_bar=not args.no_progress, backend=args.backend,
            ray_address=args.ray_address, report_only=args.report_only or not study4_selected
        )
    write_summary(args.scale, out, results, time.perf_counter() - start, study4_report)
    print(f"wrote {out / 'REPORT.md'}")


if __name__ == "__main__":
    main(sys.argv[1:])

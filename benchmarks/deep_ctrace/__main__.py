"""``python -m benchmarks.deep_ctrace``: run (or resume) a scale's sweep into its results folder and
write the report (``--report-only``: from the records alone)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from benchmarks.deep_ctrace.protocol import SCALES, make_keys
from benchmarks.deep_ctrace.report import write_report
from benchmarks.deep_ctrace.run import run_deep_ctrace
from benchmarks.common.experiment_cli import RESULTS_ROOT, SweepOptions

EXPERIMENT = "deep_ctrace"


def default_output(scale: str) -> Path:
    """``results/deep_ctrace`` for the committed paper scale, ``results/scratch/<scale>/deep_ctrace`` else."""
    return RESULTS_ROOT / EXPERIMENT if scale == "paper" else RESULTS_ROOT / "scratch" / scale / EXPERIMENT


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """Run (or resume) the sweep of ``scale`` into ``out`` and write the report."""
    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_deep_ctrace, make_keys(scale), out / "results.jsonl", "deep C-Trace runs")
    write_report(records, scale, out)
    return records


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.deep_ctrace",
                                     description="C-Trace with a neural network against DQN and n-step DQN.")
    parser.add_argument("--scale", choices=tuple(SCALES), default="quick",
                        help="quick (a check of the pipeline), paper (the committed grid) or full (the larger grid)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: results/deep_ctrace for paper)")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--ray-address", default=None, help='Ray cluster ("auto" joins a running one)')
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument("--report-only", action="store_true", help="run nothing; write the report from the records")
    args = parser.parse_args(argv)
    options = SweepOptions(args.backend, args.workers, args.ray_address, not args.no_progress, args.report_only)
    out = args.out or default_output(args.scale)
    run(args.scale, out, options)
    print((out / "report.md").read_text())


if __name__ == "__main__":
    main(sys.argv[1:])

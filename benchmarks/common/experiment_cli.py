"""What every experiment script shares: its command line, its output folder, running its sweep.

``python -m benchmarks.<experiment> --scale quick|paper [--backend local|ray] [--workers N]
[--ray-address ADDR] [--out DIR]``. Paper-scale results go to ``benchmarks/results/<experiment>/``
(committed); quick-scale ones to ``benchmarks/results/scratch/quick/<experiment>/`` (git-ignored),
so a quick check never overwrites the committed paper-scale results.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from sb3_traces.common.docstrings import first_sentence
from sb3_traces.sweep import run_sweep

RESULTS_ROOT = Path(__file__).resolve().parent.parent / "results"
SCALES = ("quick", "paper")


def default_output(experiment: str, scale: str) -> Path:
    """``results/<experiment>`` for the paper scale, ``results/scratch/quick/<experiment>`` otherwise."""
    return RESULTS_ROOT / experiment if scale == "paper" else RESULTS_ROOT / "scratch" / scale / experiment


@dataclass
class SweepOptions:
    """How to run a sweep: backend, local workers, Ray address, progress bar."""

    backend: str = "local"
    workers: int = 2
    ray_address: str | None = None
    progress_bar: bool = True
    #: run nothing: the reports are written from the runs already in the results files
    report_only: bool = False

    def run(self, run_function: Callable, keys: list[dict[str, Any]], results_path: Path, description: str):
        return run_sweep(
            run_function, keys, results_path, backend=self.backend, max_workers=self.workers,
            ray_address=self.ray_address, progress_bar=self.progress_bar, description=description,
            run_missing=not self.report_only,
        )


def parse_arguments(experiment: str, argv: list[str] | None = None, description: str | None = None,
                    folder: str | None = None, aliases: dict[str, str] | None = None) -> tuple[str, Path, SweepOptions]:
    """``(scale, output folder, sweep options)`` from the command line.

    :param experiment: the module's name (``python -m benchmarks.<experiment>``)
    :param description: the ``--help`` text: the first sentence of this docstring (the module's)
    :param folder: the results folder's name, if not ``experiment``
    :param aliases: former names of the scales, still accepted (e.g. ``{"full": "paper"}``)
    """
    parser = argparse.ArgumentParser(prog=f"python -m benchmarks.{experiment}",
                                     description=first_sentence(description) or f"Run the {experiment} experiment.")
    parser.add_argument("--scale", choices=SCALES, default="quick", type=lambda name: (aliases or {}).get(name, name),
                        help="quick (a few minutes at most, a check of the pipeline) or paper (the committed results)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: see module docstring)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    parser.add_argument("--ray-address", default=None, help='Ray cluster ("auto" joins a running one)')
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing; write the report from the runs already in the results file")
    args = parser.parse_args(argv)
    out = args.out or default_output(folder or experiment, args.scale)
    return args.scale, out, SweepOptions(args.backend, args.workers, args.ray_address, not args.no_progress,
                                         args.report_only)


def experiment_main(experiment: str, run: Callable, argv: list[str] | None = None) -> None:
    """The command line of one experiment: parse, ``run(scale, out, options)``, print its report
    (``--help`` describes it by the first sentence of ``run``'s module docstring)."""
    scale, out, options = parse_arguments(experiment, argv, description=sys.modules[run.__module__].__doc__)
    run(scale, out, options)
    print((out / "report.md").read_text())

"""Study 4, the paper's conclusion: C-Trace against SARSA(lambda), learning speed and step-size sensitivity.

Performance over a fixed budget against the step size on puddle-world, mountain-car,
pole-and-cart and the 21-state random walk, mean and CIs over seeds, figures and a report
(protocol: ``docs/experiments.md``, "Step-size study").

Usage::

    python -m benchmarks.study4 --scale quick     # under a minute; results/scratch/quick/study4
    python -m benchmarks.study4 --scale paper     # the committed benchmarks/results/study4

    from benchmarks.study4.run import run
    report_path = run("quick", Path("/tmp/study4"))

The grid runs on ``sb3_traces.sweep``; finished runs are kept in ``<out>/results_<scale>.jsonl``,
so a rerun (or a killed run, restarted) only does the missing runs and rewrites the report.
The pieces are the modules beside this one.
"""

from __future__ import annotations

import os
from pathlib import Path

from benchmarks.common.experiment_cli import parse_arguments
from benchmarks.study4.analysis import summarise
from benchmarks.study4.figures import learning_curve_figure, step_size_figure
from benchmarks.study4.grid import get_scale, study_grid
from benchmarks.study4.report import write_report
from benchmarks.study4.run_one import run_one
from sb3_traces.sweep import run_sweep

FIGURES = ("step_size_sensitivity.png", "learning_curves.png")


#: paths under the repository are shown relative to it in the report
REPO_ROOT = Path(__file__).resolve().parents[2]


def run(scale: str, out_dir: Path, max_workers: int = 2, progress_bar: bool = False, backend: str = "local",
        ray_address: str | None = None, report_only: bool = False) -> Path:
    """Run (or resume) the study at ``scale`` (``"quick"`` or ``"paper"``) into ``out_dir`` and write
    its report, figures and results file there.

    :param scale: ``"quick"`` (3 seeds, short budgets, CI) or ``"paper"`` (the committed results;
        ``"full"``, its former name, still works)
    :param out_dir: folder of ``REPORT.md``, the figures and ``results_<scale>.jsonl``
    :param max_workers: processes of the sweep's local pool (1: in this process)
    :param progress_bar: show the sweep's progress bar
    :param backend: ``"local"`` (a process pool) or ``"ray"``
    :param ray_address: the Ray cluster's address (``"auto"`` joins a running one)
    :param report_only: run nothing; the report covers the runs already in the results file
    :return: the path of ``REPORT.md``
    """
    study_scale = get_scale(scale)
    scale = study_scale.name
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = study_grid(study_scale)
    records = run_sweep(
        run_one, keys, out_dir / f"results_{study_scale.name}.jsonl", backend=backend, max_workers=max_workers,
        ray_address=ray_address, progress_bar=progress_bar, description=f"study 4 ({scale})",
        run_missing=not report_only,
    )
    summaries = summarise(records)
    title = f"Study 4, {scale} scale: C-Trace vs SARSA(λ)"
    step_size_figure(summaries, out_dir / FIGURES[0], title)
    learning_curve_figure(summaries, out_dir / FIGURES[1], title)
    shown = Path(os.path.relpath(Path(out_dir).resolve(), REPO_ROOT)) if Path(out_dir).resolve().is_relative_to(REPO_ROOT) else out_dir
    command = f"python -m benchmarks.study4 --scale {scale} --out {shown.as_posix()}"
    steps = sum(r["result"]["steps"] for r in records)
    return write_report(summaries, study_scale, out_dir, FIGURES, command, len(records), steps)


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--scale quick|paper`` and the sweep options every benchmark takes
    (``benchmarks/common/experiment_cli.py``); results in ``results/study4`` (paper) or
    ``results/scratch/quick/study4``."""
    scale, out, options = parse_arguments("study4", argv, description=__doc__, folder="study4",
                                          aliases={"full": "paper"})
    print(run(scale, out, max_workers=options.workers, progress_bar=options.progress_bar, backend=options.backend,
              ray_address=options.ray_address, report_only=options.report_only))
    return 0


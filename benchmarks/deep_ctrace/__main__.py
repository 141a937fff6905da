"""``python -m benchmarks.deep_ctrace``: run (or resume) a scale's sweep into its results folder and
write the report (``--report-only``: from the records alone; ``--domain``/``--learner``: only those
runs of the scale, e.g. a new domain's CTraceDQN runs first, to measure the n its matched n-step
DQN takes before any of those runs)."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Any, Sequence

from benchmarks.deep_ctrace.analysis import learner
from benchmarks.deep_ctrace.protocol import SCALES, make_keys
from benchmarks.deep_ctrace.report import write_report
from benchmarks.deep_ctrace.run import run_deep_ctrace
from benchmarks.common.experiment_cli import RESULTS_ROOT, SweepOptions

EXPERIMENT = "deep_ctrace"


def default_output(scale: str) -> Path:
    """``results/deep_ctrace`` for the committed paper scale, ``results/scratch/<scale>/deep_ctrace`` else."""
    return RESULTS_ROOT / EXPERIMENT if scale == "paper" else RESULTS_ROOT / "scratch" / scale / EXPERIMENT


class NotInScale(ValueError):
    """A ``--domain`` or ``--learner`` the scale does not hold; the message names those it does."""


def selected(keys: list[dict[str, Any]], domains: Sequence[str], learners: Sequence[str]) -> list[dict[str, Any]]:
    """The keys on one of ``domains`` by one of ``learners`` (the report's labels, e.g. ``DQN n=3``),
    in their order; an empty list selects all. A name the keys do not hold is a :class:`NotInScale`."""
    for wanted, held, option in ((domains, [key["domain"] for key in keys], "--domain"),
                                 (learners, [learner(key) for key in keys], "--learner")):
        unknown = [name for name in wanted if name not in held]
        if unknown:
            choices = ", ".join(repr(name) for name in dict.fromkeys(held))
            raise NotInScale(f"{option} {', '.join(map(repr, unknown))} is not in this scale; choose from {choices}")
    return [key for key in keys if (not domains or key["domain"] in domains)
            and (not learners or learner(key) in learners)]


def run(scale: str, out: Path, options: SweepOptions, domains: Sequence[str] = (), learners: Sequence[str] = ()
        ) -> list[dict[str, Any]]:
    """Run (or resume) the sweep of ``scale`` into ``out``, only the runs of ``domains`` and
    ``learners`` if given, and write the report from every run of the scale in the records."""
    keys, path = make_keys(scale), out / "results.jsonl"
    chosen = selected(keys, domains, learners)  # before anything is written
    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_deep_ctrace, chosen, path, "deep C-Trace runs")
    if domains or learners:
        records = dataclasses.replace(options, report_only=True).run(run_deep_ctrace, keys, path, "deep C-Trace runs")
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
    parser.add_argument("--domain", action="append", default=[], metavar="ENV_ID",
                        help="run only this domain's runs of the scale (repeatable; e.g. LunarLander-v3)")
    parser.add_argument("--learner", action="append", default=[], metavar="LABEL",
                        help="run only this learner's runs, by its report label (repeatable; e.g. CTraceDQN, 'DQN n=3')")
    args = parser.parse_args(argv)
    options = SweepOptions(args.backend, args.workers, args.ray_address, not args.no_progress, args.report_only)
    out = args.out or default_output(args.scale)
    try:
        run(args.scale, out, options, args.domain, args.learner)
    except NotInScale as error:
        parser.error(str(error))
    print((out / "report.md").read_text())


if __name__ == "__main__":
    main(sys.argv[1:])

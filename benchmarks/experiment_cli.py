"""The former place of :mod:`benchmarks.common.experiment_cli`, kept only for ``benchmarks/deep_ctrace*.py``
until they import from ``benchmarks.common``; new code imports :mod:`benchmarks.common.experiment_cli`."""

from benchmarks.common.experiment_cli import SweepOptions, experiment_main  # noqa: F401

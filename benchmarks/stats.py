"""The former place of :mod:`benchmarks.common.stats`, kept only for ``benchmarks/deep_ctrace*.py``
until they import from ``benchmarks.common``; new code imports :mod:`benchmarks.common.stats`."""

from benchmarks.common.stats import difference_ci, format_ci, mean_ci, verdict  # noqa: F401

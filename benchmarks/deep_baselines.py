"""The former place of :mod:`benchmarks.common.deep_baselines`, kept only for ``benchmarks/deep_ctrace*.py``
until they import from ``benchmarks.common``; new code imports :mod:`benchmarks.common.deep_baselines`."""

from benchmarks.common.deep_baselines import deep_hyperparameters  # noqa: F401

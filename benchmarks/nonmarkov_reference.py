"""The former place of :mod:`benchmarks.nonmarkov.reference`, kept only for ``benchmarks/deep_ctrace*.py``
until they import from there; new code imports :mod:`benchmarks.nonmarkov.reference`."""

from benchmarks.nonmarkov.reference import deterministic, memoryless_payoff  # noqa: F401

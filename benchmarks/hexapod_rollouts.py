"""The former place of :mod:`benchmarks.hexapod.rollouts`, kept only for ``benchmarks/deep_ctrace*.py``
until they import from there; new code imports :mod:`benchmarks.hexapod.rollouts`."""

from benchmarks.hexapod.rollouts import ForwardMickeys, per_window  # noqa: F401

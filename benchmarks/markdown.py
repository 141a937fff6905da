"""The former place of :mod:`benchmarks.common.markdown`, kept only for ``benchmarks/deep_ctrace*.py``
until they import from ``benchmarks.common``; new code imports :mod:`benchmarks.common.markdown`."""

from benchmarks.common.markdown import markdown_table  # noqa: F401

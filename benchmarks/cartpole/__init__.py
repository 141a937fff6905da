"""Experiment 1, the noisy pole-and-cart: ``protocol`` (settings, scales, keys) -> ``run`` (the
sweep) -> ``analysis`` (censored medians) and ``claims`` (the paper's five claims) -> ``report`` and
``figures``; ``summary`` is its section of REPORT.md. Run with ``python -m benchmarks.cartpole``."""

"""Experiment 3, the simulated hexapod learning to walk: ``protocol`` (settings, scales, keys; the
settings rule in ``rule``) -> ``run`` (the sweep; ``rollouts``, ``gait_values``, ``best_box``,
``markov``) -> ``analysis`` and ``criteria`` -> ``report`` and ``figures`` (``report.summary`` is its
section of REPORT.md). Run with ``python -m benchmarks.hexapod``."""

"""Experiment 2, the non-Markov decision problem (the paper's Table 1): ``protocol`` -> ``run`` ->
``report``; ``reference`` holds the exact reference points, ``summary`` its section of REPORT.md.
Run with ``python -m benchmarks.nonmarkov``."""

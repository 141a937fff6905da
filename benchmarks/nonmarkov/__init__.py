"""Experiment 2, the non-Markov decision problem (the paper's Table 1): ``protocol`` -> ``run`` ->
``report``; ``reference`` holds the exact reference points, ``summary`` its section of REPORT.md.
Run with ``python -m benchmarks.nonmarkov``."""

# the names the deep benchmark (benchmarks/deep_ctrace.py) imports from here, until it imports them
# from their modules
from benchmarks.nonmarkov.protocol import BLOCK, TRIAL_STEPS  # noqa: F401
from benchmarks.nonmarkov.run import greedy_policy  # noqa: F401

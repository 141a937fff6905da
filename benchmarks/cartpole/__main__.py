"""``python -m benchmarks.cartpole``: the sweep and its report (:mod:`benchmarks.cartpole.protocol`)."""

import sys

from benchmarks.cartpole.run import run
from benchmarks.common.experiment_cli import experiment_main

experiment_main("cartpole", run, sys.argv[1:])

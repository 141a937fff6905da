"""``python -m benchmarks.hexapod``: the sweep and its report (:mod:`benchmarks.hexapod.protocol`)."""

import sys

from benchmarks.common.experiment_cli import experiment_main
from benchmarks.hexapod.run import run

experiment_main("hexapod", run, sys.argv[1:])

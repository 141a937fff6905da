"""``python -m benchmarks.nonmarkov``: the sweep and its report (:mod:`benchmarks.nonmarkov.protocol`)."""

import sys

from benchmarks.common.experiment_cli import experiment_main
from benchmarks.nonmarkov.run import run

experiment_main("nonmarkov", run, sys.argv[1:])

"""``python -m benchmarks.defaults``: what every learner's defaults reach (:mod:`benchmarks.defaults.reach`)."""

import sys

from benchmarks.defaults.reach import main

main(sys.argv[1:])

"""``python -m benchmarks.throughput``: see :mod:`benchmarks.throughput.measure`."""

import sys

from benchmarks.throughput.measure import main

main(sys.argv[1:])

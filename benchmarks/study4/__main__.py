"""``python -m benchmarks.study4``: the step-size study and its report (:mod:`benchmarks.study4.run`)."""

import sys

from benchmarks.study4.run import main

sys.exit(main(sys.argv[1:]))

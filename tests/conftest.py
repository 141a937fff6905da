"""Hypothesis profiles: deterministic by default, fresh random draws on request.

- ``ci`` (the default; ``pyproject.toml`` also fixes ``--hypothesis-seed=0``): the same examples on
  every run, no deadline (the first call of a compiled function includes its compilation), and
  the committed regression database ``tests/hypothesis-examples/`` replayed read-only, so every
  failure ever saved there is tried again.
- ``fresh``: new random draws (give a seed to reproduce one run); failures are saved into
  ``tests/hypothesis-examples/``: commit them and CI replays them from then on::

      python -m pytest -m hypothesis --hypothesis-profile=fresh --hypothesis-seed=$RANDOM
"""

from pathlib import Path

from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase, ReadOnlyDatabase

EXAMPLES = DirectoryBasedExampleDatabase(Path(__file__).parent / "hypothesis-examples")

settings.register_profile("ci", deadline=None, database=ReadOnlyDatabase(EXAMPLES), print_blob=True)
settings.register_profile("fresh", deadline=None, database=EXAMPLES, print_blob=True)
settings.load_profile("ci")


# ------------------------------------------------------------------ a hung test ends the run
import faulthandler
import os
import sys

import pytest

#: seconds one test may take before the run is ended with every thread's traceback
#: (``SB3_TRACES_TEST_TIMEOUT``; 0 turns it off). Compiled code holds the GIL, so a signal- or
#: thread-based timeout (pytest-timeout) never fires inside it; faulthandler's watchdog is a C
#: thread and needs no GIL. Generous: the slowest tests compile for minutes on a loaded machine.
HANG_TIMEOUT_S = float(os.environ.get("SB3_TRACES_TEST_TIMEOUT", "1800"))
_stderr_copy: list[int] = []  # a copy of the terminal's stderr, taken before any test captures it


def pytest_configure(config):
    _stderr_copy.append(os.dup(sys.stderr.fileno()))


def pytest_unconfigure(config):
    while _stderr_copy:
        os.close(_stderr_copy.pop())


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    if HANG_TIMEOUT_S > 0 and _stderr_copy:
        faulthandler.dump_traceback_later(HANG_TIMEOUT_S, exit=True, file=_stderr_copy[0])
    try:
        yield
    finally:
        if HANG_TIMEOUT_S > 0 and _stderr_copy:
            faulthandler.cancel_dump_traceback_later()

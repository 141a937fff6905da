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

"""A test stuck in compiled code ends the test run with a traceback instead of hanging it."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import textwrap

HUNG_TEST = textwrap.dedent(
    """
    import numba


    @numba.njit
    def spin(x):
        while x >= 0:  # never false: x stays in 0..6
            x = (x + 1) % 7
        return x


    def test_spins_in_compiled_code():
        spin(1)
    """
)


def test_a_hung_compiled_loop_ends_the_run_with_a_traceback(tmp_path):
    (tmp_path / "test_hung.py").write_text(HUNG_TEST)
    root = pathlib.Path(__file__).resolve().parents[2]
    env = {**os.environ, "SB3_TRACES_TEST_TIMEOUT": "20", "PYTHONPATH": str(root)}
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "tests.conftest", "-p", "no:cacheprovider",
         str(tmp_path / "test_hung.py")],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600,
    )
    assert result.returncode != 0
    assert "Timeout (0:00:20)!" in result.stderr, result.stderr[-2000:]
    assert "test_spins_in_compiled_code" in result.stderr, result.stderr[-2000:]

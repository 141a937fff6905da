"""``import sb3_traces`` registers the envs and loads nothing heavy, so ``sb3-traces --help`` and
argument errors answer at once: torch, Stable-Baselines3 and numba are imported only when a learner,
a policy or a compiled env is used. Each check runs in a fresh interpreter."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("torch", "stable_baselines3", "numba")

#: runs ``sb3-traces ARGS`` in-process, then prints the exit status and which heavy modules loaded
CLI = """
import json, sys
from sb3_traces.cli import main
try:
    status = main(sys.argv[1:])
except SystemExit as exit_:
    status = exit_.code
print(json.dumps({"status": status, "loaded": [m for m in %r if m in sys.modules]}))
""" % (HEAVY,)


def _cli(*args: str) -> dict:
    result = subprocess.run([sys.executable, "-c", CLI, *args], capture_output=True, text=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("args, status", [(["--help"], 0), (["train"], 2), (["enjoy", "--episodes"], 2), ([], 2)])
def test_help_and_argument_errors_import_no_torch_sb3_or_numba(args, status):
    assert _cli(*args) == {"status": status, "loaded": []}


def test_import_registers_every_env_without_the_heavy_modules():
    code = """
import json, sys
import gymnasium as gym
import sb3_traces
ours = sorted(name for name in gym.registry if name.startswith("sb3_traces/"))
print(json.dumps({"ours": ours, "loaded": [m for m in %r if m in sys.modules]}))
""" % (HEAVY,)
    result = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    assert result["loaded"] == []
    for env_id in ("Hexapod-v0", "HexapodSerial-v0", "NonMarkov-v0", "NoisyCartPoleBoxes-v0", "RandomWalk21-v0"):
        assert f"sb3_traces/{env_id}" in result["ours"]


def test_the_learners_and_the_registry_import_on_first_use():
    import sb3_traces
    from sb3_traces.registry import LEARNERS, get_algorithm

    for entry in LEARNERS:
        class_name = entry.partition(":")[2]
        cls = getattr(sb3_traces, class_name)
        assert get_algorithm(cls.name) is cls
        assert class_name in sb3_traces.__all__ and class_name in dir(sb3_traces)
    assert sb3_traces.ALGOS is sb3_traces.registry.ALGOS
    with pytest.raises(AttributeError, match="no attribute 'NoSuchLearner'"):
        sb3_traces.NoSuchLearner  # noqa: B018


def test_the_compile_cache_is_installed_when_numba_is_first_imported():
    """numba picks a function's cache locator when it is decorated: the package's own locators must
    be in place although ``import sb3_traces`` no longer imports numba."""
    code = """
import sys
import sb3_traces
assert "numba" not in sys.modules
from sb3_traces.common.traces import CONTINUING  # the first compiled module: imports numba
from sb3_traces.common import action_selection
print(type(action_selection.row_max._cache._impl.locator).__name__)
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip().startswith("Package"), result.stdout

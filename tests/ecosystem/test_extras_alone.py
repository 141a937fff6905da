"""Each optional extra works installed alone: a fresh virtual environment (no system site-packages)
gets the CPU torch, then ``pip install -e ".[EXTRA]"`` and nothing else, and runs what the extra is
for. Slow (an install per extra); run with ``-m slow``."""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXTRAS = sorted(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])

#: a two-run sweep on a local Ray instance
RAY_SWEEP = """
from sb3_traces.sweep import make_grid, run_sweep
def run_one(key):
    return {"seed_squared": key["seed"] ** 2}
records = run_sweep(run_one, make_grid(["ctrace"], ["NonMarkov-v0"], seeds=range(2)), "sweep.jsonl",
                    backend="ray", ray_init_kwargs={"num_cpus": 1, "include_dashboard": False}, progress_bar=False)
assert [record["result"]["seed_squared"] for record in records] == [0, 1], records
print("ray sweep done")
"""

#: extra -> the commands that use it (run in an empty folder with the venv's executables first on PATH)
ENTRY_POINTS: dict[str, list[list[str]]] = {
    "": [["sb3-traces", "train", "ctrace", "NonMarkov-v0", "-n", "200", "--no-progress-bar", "-v", "0"]],
    "zoo": [
        ["python", "-m", "sb3_traces.zoo", "train", "--algo", "ctrace", "--env", "NonMarkov-v0", "-n", "200", "--eval-freq", "-1"],
        ["python", "-m", "sb3_traces.zoo", "enjoy", "--algo", "ctrace", "--env", "NonMarkov-v0", "--no-render", "-n", "20"],
    ],
    "ray": [["python", "-c", RAY_SWEEP]],
    "render": [
        ["sb3-traces", "train", "qlearning", "Hexapod-v0", "-n", "100", "--save", "walker", "--no-progress-bar", "-v", "0"],
        ["sb3-traces", "enjoy", "walker.zip", "Hexapod-v0", "--episodes", "1", "--max-steps", "10", "--record", "walk.mp4"],
    ],
    "evdev": [["python", "-c", "from sb3_traces.hardware import find_mice; print('mice:', find_mice())"]],
    "box2d": [["python", "-c", "import gymnasium as gym; import sb3_traces; gym.make('LunarLander-v3').reset(seed=0); print('lunar lander ok')"]],
    "test": [["python", "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider", str(ROOT / "tests")]],
}


def test_every_extra_has_an_entry_point_here():
    assert set(ENTRY_POINTS) == {"", *EXTRAS}


def _run(command: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, f"{' '.join(command)} failed:\n{result.stdout[-2000:]}\n{result.stderr[-4000:]}"
    return result


@pytest.mark.slow
@pytest.mark.parametrize("extra", sorted(ENTRY_POINTS))
def test_the_extra_works_installed_alone(extra, tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    env = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env['PATH']}"
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet"]
    _run([*pip, "torch==2.13.0"], tmp_path, env)  # the CPU build first, as the README says
    _run([*pip, "-e", f"{ROOT}[{extra}]" if extra else str(ROOT)], tmp_path, env)
    work = tmp_path / "work"
    work.mkdir()
    for command in ENTRY_POINTS[extra]:
        _run(command, work, env)

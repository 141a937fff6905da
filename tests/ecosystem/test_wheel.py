"""``sb3-traces bench`` from an installed wheel: the wheel holds only ``sb3_traces`` (the benchmarks
are a source checkout's), so ``bench`` says in one line how to get one, and runs a checkout's
scripts given ``--dir``."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def installed_wheel(tmp_path_factory) -> Path:
    """A wheel built from a copy of the sources, installed into its own folder (no dependencies:
    they are this environment's); returns the folder (``sb3_traces/``, ``bin/sb3-traces``)."""
    pytest.importorskip("setuptools")
    root = tmp_path_factory.mktemp("wheel")
    source = root / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    shutil.copytree(REPO / "sb3_traces", source / "sb3_traces", ignore=shutil.ignore_patterns("__pycache__"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run([*pip, "wheel", str(source), "--no-deps", "--no-build-isolation", "-w", str(root / "dist")],
                   check=True, capture_output=True, timeout=300)
    (wheel,) = (root / "dist").glob("sb3_traces-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert names and all(name.startswith("sb3_traces") for name in names), "the wheel ships only the package"
    subprocess.run([*pip, "install", "--no-deps", "--target", str(root / "site"), str(wheel)],
                   check=True, capture_output=True, timeout=300)
    return root / "site"


def _bench(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    environment = {**os.environ, "PYTHONPATH": str(site)}
    return subprocess.run([str(site / "bin" / "sb3-traces"), "bench", *args], cwd=cwd, env=environment,
                          capture_output=True, text=True, timeout=300)


def test_bench_from_a_wheel_says_in_one_line_how_to_get_a_checkout(installed_wheel, tmp_path):
    check = subprocess.run([sys.executable, "-c", "import sb3_traces; print(sb3_traces.__file__)"], cwd=tmp_path,
                           env={**os.environ, "PYTHONPATH": str(installed_wheel)}, capture_output=True, text=True)
    assert Path(check.stdout.strip()).is_relative_to(installed_wheel)  # the wheel's package, not the checkout's
    result = _bench(installed_wheel, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stdout == "" and len(result.stderr.strip().splitlines()) == 1
    assert "benchmarks are not installed with the package" in result.stderr
    assert "clone the sb3-traces repository" in result.stderr and "--dir" in result.stderr


def test_bench_from_a_wheel_runs_a_checkout_s_scripts(installed_wheel, tmp_path):
    result = _bench(installed_wheel, "--dir", str(REPO / "benchmarks"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert any(line.startswith("reproduce ") for line in result.stdout.splitlines())

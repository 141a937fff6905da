"""No file of the project, outside tests, points at documents the repository does not have (the
design, algorithm and experiment notes it was built from, "the spec", a shared folder) or at a
tracker issue number: a reader has none of them. The project's own docs are docs/*.md."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
OUTSIDE = re.compile(
    r"\b(EXPERIMENTS|DESIGN|ALGORITHMS)\.md|(?i:\bthe spec\b|\bspec offers\b|shared/spec|\.\./shared|\bissues? #?\d+)"
)


def _project_files() -> list[str]:
    try:
        listed = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [name for name in listed.splitlines()
            if not name.startswith("tests/") and name.endswith((".py", ".md", ".toml", ".txt", ".yml", ".cfg"))]


def _references(name: str) -> list[str]:
    text = (REPO / name).read_text(errors="replace")
    return [f"{name}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}" for m in OUTSIDE.finditer(text)]


def test_nothing_outside_tests_points_at_documents_the_repository_does_not_have():
    found = [line for name in _project_files() for line in _references(name)]
    assert not found, "point these at docs/ or say the thing itself:\n" + "\n".join(found)


"""Every Q-table learner's ``default_relative_temperature`` is what the committed default-exploration
runs choose by the documented rule (``benchmarks/default_exploration.py``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from benchmarks.default_exploration import LEARNERS, chosen_ratios
from sb3_traces.registry import ALGOS

RESULTS = Path(__file__).resolve().parents[2] / "benchmarks" / "results" / "default_exploration" / "results.jsonl"


@pytest.fixture(scope="module")
def chosen():
    records = [json.loads(line) for line in RESULTS.read_text().splitlines() if line.strip()]
    return chosen_ratios(records)


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_the_class_default_is_the_rules_choice(chosen, name):
    ratio, successes = chosen[name]
    assert ALGOS[name].default_relative_temperature == ratio, (
        f"{name}: the committed runs choose relative_temperature {ratio} ({successes} successes)"
    )

"""The defaults are what the committed default-exploration runs choose by the documented rules
(``benchmarks/defaults/exploration.py``): every Q-table learner's own ``default_relative_temperature``
and ``default_learning_rate``, and the level the hexapod envs declare."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from benchmarks.defaults.exploration import LEARNERS, chosen_learning_rates, chosen_ratios, declared_level
from sb3_traces.envs.hexapod.env import HexapodEnv
from sb3_traces.registry import ALGOS

RESULTS = Path(__file__).resolve().parents[2] / "benchmarks" / "results" / "default_exploration" / "results.jsonl"


@pytest.fixture(scope="module")
def records():
    return [json.loads(line) for line in RESULTS.read_text().splitlines() if line.strip()]


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_the_class_default_is_the_rules_choice(records, name):
    ratio, successes = chosen_ratios(records)[name]
    assert ALGOS[name].default_relative_temperature == ratio, (
        f"{name}: the committed runs choose relative_temperature {ratio} ({successes} successes)"
    )


def test_the_hexapod_declares_the_level_its_runs_choose(records):
    assert HexapodEnv.metadata["relative_temperature"] == declared_level(records, "Hexapod-v0")


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_the_class_learning_rate_is_the_rules_choice(records, name):
    rate, successes = chosen_learning_rates(records)[name]
    assert ALGOS[name].default_learning_rate == rate, (
        f"{name}: the committed runs choose learning_rate {rate} ({successes} successes)"
    )

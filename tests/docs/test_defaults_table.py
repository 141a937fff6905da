"""docs/algorithms.md's tables of the default-exploration rules are what the committed runs give."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from benchmarks.defaults.exploration import LEARNERS, RATIOS, TASKS, chosen_ratios, online_shares, rule_tasks, successes

REPO = Path(__file__).resolve().parents[2]
NAMES = {"C-Trace": "ctrace", "Q-Trace": "qtrace", "P-Trace": "ptrace", "1-step QL": "qlearning",
         "SARSA(lambda)": "sarsa_lambda", "Q(lambda)": "q_lambda"}
TASK_NAMES = {"cart-pole": "NoisyCartPoleBoxes-v0", "non-Markov": "NonMarkov-v0", "hexapod": "Hexapod-v0"}
ROW = re.compile(r"^\| (?P<learner>[^|]+) \| (?P<task>cart-pole|non-Markov|hexapod) \| (?P<gamma>[\d.]+) \(declared\) \| "
                 r"(?P<cells>(?:\d+/\d+ \| ){%d})(?P<default>[^|]*)\|$" % len(RATIOS), re.M)


@pytest.fixture(scope="module")
def records():
    path = REPO / "benchmarks" / "results" / "default_exploration" / "results.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


@pytest.fixture(scope="module")
def text():
    return (REPO / "docs" / "algorithms.md").read_text()


def test_every_cell_and_default_of_the_table_is_measured(records, text):
    rows = list(ROW.finditer(text))
    assert len(rows) == sum(len(LEARNERS[name]["tasks"]) for name in LEARNERS)
    chosen = chosen_ratios(records)
    for row in rows:
        name, task = NAMES[row["learner"]], TASK_NAMES[row["task"]]
        assert float(row["gamma"]) == TASKS[task]["discount"]
        measured = [f"{k}/{n}" for k, n in (successes(records, name, task, r, TASKS[task]["discount"]) for r in RATIOS)]
        assert row["cells"].rstrip(" |").split(" | ") == measured, row.group(0)
        if row["default"].strip():
            ratio, total = chosen[name]
            runs = sum(successes(records, name, t, ratio, TASKS[t]["discount"])[1] for t in rule_tasks(name))
            assert row["default"].strip() == f"**{ratio:g}** ({total} of {runs})", row.group(0)


def test_the_on_line_table_is_measured(records, text):
    shares = online_shares(records, "Hexapod-v0")
    rows = list(re.finditer(r"^\| (?P<learner>[^|]+?) \| (?P<cells>(?:\d+% \| )*\d+%) \|$", text, re.M))
    assert {NAMES[m["learner"]] for m in rows} == set(shares)
    for row in rows:
        by = shares[NAMES[row["learner"]]]
        assert row["cells"].split(" | ") == [f"{by[r]:.0%}" for r in RATIOS], row.group(0)


DECLARATION_ROW = re.compile(r"^\| `(?P<env>[A-Za-z]+-v0)` \| (?P<gamma>[\d.]+) \| (?P<level>[\d.]+) \| (?P<source>[^|]+) \|$",
                             re.M)


def _declaring_ids() -> dict[str, dict]:
    """Every discrete-observation env the package registers (bare id) whose class declares a discount
    or an exploration level: id -> the class's metadata."""
    import gymnasium as gym

    import sb3_traces  # noqa: F401  (registers the envs)
    from sb3_traces.hardware import serial_env  # noqa: F401  (registers HexapodSerial-v0)

    declaring = {}
    for env_id, spec in gym.registry.items():
        if "/" in env_id or spec.kwargs.get("continuous_observation") or not isinstance(spec.entry_point, str):
            continue
        if not spec.entry_point.startswith("sb3_traces."):
            continue
        metadata = gym.envs.registration.load_env_creator(spec.entry_point).metadata
        if {"discount", "relative_temperature"} & set(metadata):
            declaring[env_id] = metadata
    return declaring


def test_every_declaring_env_has_a_row_with_its_declared_values(text):
    rows = {m["env"]: m for m in DECLARATION_ROW.finditer(text)}
    declaring = _declaring_ids()
    assert "HexapodPhysics-v0" in declaring and "HexapodSerial-v0" in declaring
    assert set(rows) == set(declaring)
    for env_id, metadata in declaring.items():
        assert float(rows[env_id]["gamma"]) == metadata["discount"], env_id
        assert float(rows[env_id]["level"]) == metadata["relative_temperature"], env_id
    assert rows["Hexapod-v0"]["source"].startswith("this env")  # where the sweeps ran
    assert all(rows[e]["source"].startswith("`Hexapod-v0`'s, carried over") for e in declaring if e != "Hexapod-v0")

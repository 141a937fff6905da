"""docs/algorithms.md's table of the default-exploration rule is what the committed runs give."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from benchmarks.default_exploration import RATIOS, TASKS, chosen_ratios, successes

REPO = Path(__file__).resolve().parents[2]
NAMES = {"C-Trace": "ctrace", "Q-Trace": "qtrace", "P-Trace": "ptrace", "1-step QL": "qlearning",
         "SARSA(lambda)": "sarsa_lambda", "Q(lambda)": "q_lambda"}
TASK_NAMES = {"cart-pole": "NoisyCartPoleBoxes-v0", "hexapod": "Hexapod-v0"}
ROW = re.compile(r"^\| (?P<learner>[^|]+) \| (?P<task>cart-pole|hexapod) \| (?P<gamma>[\d.]+) \(declared\) \| "
                 r"(?P<cells>(?:\d+/\d+ \| ){6})(?P<default>[^|]*)\|$", re.M)


@pytest.fixture(scope="module")
def records():
    path = REPO / "benchmarks" / "results" / "default_exploration" / "results.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def test_every_cell_and_default_of_the_table_is_measured(records):
    rows = list(ROW.finditer((REPO / "docs" / "algorithms.md").read_text()))
    assert len(rows) == 11  # P-Trace runs on the cart-pole only
    chosen = chosen_ratios(records)
    for row in rows:
        name, task = NAMES[row["learner"]], TASK_NAMES[row["task"]]
        assert float(row["gamma"]) == TASKS[task]["discount"]
        measured = [f"{k}/{n}" for k, n in (successes(records, name, task, r, TASKS[task]["discount"]) for r in RATIOS)]
        assert row["cells"].rstrip(" |").split(" | ") == measured, row.group(0)
        if row["default"].strip():
            ratio, total = chosen[name]
            assert row["default"].strip() == f"**{ratio:g}** ({total} of {10 if name != 'ptrace' else 5})", row.group(0)

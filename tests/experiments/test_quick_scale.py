"""Each experiment's quick scale runs end to end (as the README's main job does) and writes its
raw results, report and figures; rerunning finds every run done and does nothing twice."""

from __future__ import annotations

import json

import pytest

from benchmarks import cartpole, hexapod, nonmarkov
from benchmarks.experiment_cli import SweepOptions

SERIAL = SweepOptions(workers=1, progress_bar=False)  # in-process: no pool start-up in the test


def _lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def _is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_nonmarkov_quick(tmp_path):
    records = nonmarkov.run("quick", tmp_path, SERIAL)
    keys, _ = nonmarkov.make_keys("quick")
    assert len(records) == len(keys) == len(_lines(tmp_path / "results.jsonl"))
    report = (tmp_path / "report.md").read_text()
    assert "| random policy | -0.2750 |" in report and "| optimal policy (history-aware) | 1.0000 |" in report
    assert "**mean ± 95 % CI**" in report and _is_png(tmp_path / "payoff_curves.png")
    for record in records:
        result = record["result"]
        assert -2.0 <= result["mean_payoff"] <= 1.0 and len(result["curve"]) == 1_000 // nonmarkov.BLOCK
    assert nonmarkov.run("quick", tmp_path, SERIAL) == records  # resumed: nothing rerun


def test_hexapod_quick(tmp_path):
    records = hexapod.run("quick", tmp_path, SERIAL)
    report = (tmp_path / "report.md").read_text()
    assert "The gait under exploration" in report and "## The paper's claims" in report
    assert "How non-Markov are the boxes?" in report and "SB3 deep baselines" in report
    for figure in ("forward_mickeys.png", "sensitivity_online.png", "sensitivity_greedy.png"):
        assert _is_png(tmp_path / figure)
    by_name = {}
    for record in records:
        by_name.setdefault(record["key"]["algorithm"], []).append(record)
    gait, random = by_name["gait"], by_name["random"]
    assert min(g["result"]["online_mean"] for g in gait) > max(r["result"]["online_mean"] for r in random)
    steps = hexapod.SCALES["quick"]["steps"]
    learners = by_name["ctrace"] + by_name["qlearning"]
    assert sorted({round(r["key"]["settings"]["hyper"]["q_init"], 6) for r in learners}) == [0.0, 620.0]  # in every record
    assert {r["key"]["settings"]["protocol"] for r in learners} == {"continuing", "truncated"}
    for record in learners + gait + random + by_name["gait_boltzmann"]:
        assert len(record["result"]["curve"]) == steps // hexapod.WINDOW
    assert all(len(r["result"]["greedy"]) == len(r["key"]["settings"]["checkpoints"]) for r in learners)
    assert {"markov", "dqn", "ppo", "best_box"} <= set(by_name)
    assert hexapod.run("quick", tmp_path, SERIAL) == records  # resumed: nothing rerun


def test_cartpole_quick(tmp_path):
    records = cartpole.run("quick", tmp_path, SERIAL)
    report = (tmp_path / "report.md").read_text()
    assert "### Noise model: proportional" in report and "### Noise model: normalised" in report
    assert _is_png(tmp_path / "learning_time.png") and _is_png(tmp_path / "robustness.png")
    names = {r["key"]["algorithm"] for r in records}
    assert {"boxes", "ahc", "qlearning", "ptrace", "qtrace", "ctrace", "dqn"} <= names
    for record in records:
        result = record["result"]
        assert result["censored"] == (result["trials_to_criterion"] is None)
        assert 0 <= result["robustness"] <= cartpole.RESTARTS
        if result["censored"]:
            assert result["robustness"] == 0


@pytest.mark.slow
def test_reproduce_quick_writes_the_summary(tmp_path):
    from benchmarks import reproduce

    reproduce.main(["--scale", "quick", "--out", str(tmp_path), "--workers", "1", "--no-progress"])
    assert (tmp_path / "REPORT.md").exists()

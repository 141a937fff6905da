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
    assert "| gait |" in report and "chosen T" in report and _is_png(tmp_path / "forward_mickeys.png")
    gait = [r["result"] for r in records if r["key"]["algorithm"] == "gait"]
    random = [r["result"] for r in records if r["key"]["algorithm"] == "random"]
    assert min(g["online_mean"] for g in gait) > max(r["online_mean"] for r in random)  # the gait walks
    assert all(len(r["result"]["curve"]) == 3_000 // hexapod.WINDOW for r in records)


def test_cartpole_quick(tmp_path):
    records = cartpole.run("quick", tmp_path, SERIAL)
    report = (tmp_path / "report.md").read_text()
    assert "### literal, model 1" in report and "### literal, model 2" in report and "chosen T" in report
    for figure in ("learning_time", "robustness", "readings_learning_time", "readings_robustness"):
        assert _is_png(tmp_path / f"{figure}.png")
    names = {r["key"]["algorithm"] for r in records}
    assert {"boxes_sl", "boxes", "ahc", "qlearning", "ptrace", "qtrace", "ctrace", "dqn"} <= names
    for record in records:
        result, key = record["result"], record["key"]
        assert result["censored"] == (result["trials_to_criterion"] is None) == (result["stopped_by"] != "criterion")
        assert result["stopped_by"] in ("criterion", "max_trials", "max_total_steps")
        assert 0 <= result["robustness"] <= cartpole.RESTARTS and (result["robustness"] == 0 or not result["censored"])
        if key["domain"] == cartpole.DOMAIN:
            caps = key["settings"]
            assert {"learning_rate", "gamma", "q_init", "temperature"} <= set(caps["hyper"])  # every setting explicit
            assert result["steps"] <= caps["max_steps"] and result["trials"] <= caps["max_trials"]
            if result["stopped_by"] == "max_trials":
                assert result["trials"] == caps["max_trials"]
            if result["stopped_by"] == "max_total_steps":
                assert result["steps"] == caps["max_steps"]
    # the readings differ only in the noise: at 0 % each variant run equals its primary twin
    check = next(line for line in report.splitlines() if line.startswith("Check: at 0 %"))
    same, compared = (int(w) for w in check.split("reading is the same task; ")[1].split(" variant")[0].split(" of "))
    assert compared > 0 and same == compared
    assert cartpole.run("quick", tmp_path, SERIAL) == records  # resumed: nothing rerun


@pytest.mark.slow
def test_reproduce_quick_writes_the_summary(tmp_path):
    from benchmarks import reproduce

    reproduce.main(["--scale", "quick", "--out", str(tmp_path), "--workers", "1", "--no-progress"])
    assert (tmp_path / "REPORT.md").exists()

"""``benchmarks/deep_ctrace.py`` end to end on a tiny grid: every domain's measures, the report and
its figures, the save/load check, resuming."""

from __future__ import annotations

import json

import pytest

from benchmarks import deep_ctrace
from benchmarks.deep_ctrace import CARTPOLE, CTRACE_SB3, DQN_SB3, HEXAPOD, NOISY_CARTPOLE, NONMARKOV, PTRACE_SB3
from benchmarks.experiment_cli import SweepOptions

TINY = {
    "steps": {CARTPOLE: 400, NOISY_CARTPOLE: 300, NONMARKOV: 200, HEXAPOD: 1_000},
    "grid": [(CARTPOLE, [DQN_SB3, CTRACE_SB3], range(2)), (NONMARKOV, [DQN_SB3, PTRACE_SB3], range(1)),
             (HEXAPOD, [CTRACE_SB3], range(1)), (NOISY_CARTPOLE, [CTRACE_SB3], range(1))],
    "noise_levels": (0.0, 0.08),
}


@pytest.fixture
def tiny_scale(monkeypatch):
    monkeypatch.setitem(deep_ctrace.SCALES, "quick", TINY)
    monkeypatch.setattr(deep_ctrace, "EVAL_EPISODES", 2)


def test_tiny_grid_end_to_end(tmp_path, tiny_scale):
    serial = SweepOptions(workers=1, progress_bar=False)
    records = deep_ctrace.run("quick", tmp_path, serial)
    assert len(records) == 4 + 2 + 1 + 3 == len((tmp_path / "results.jsonl").read_text().splitlines())
    report = (tmp_path / "report.md").read_text()
    for title in ("CartPole-v1 (the must-show)", "Noisy pole-and-cart", "Non-Markov", "Hexapod"):
        assert f"## {title}" in report
    assert "CTraceDQN (SB3 defaults) − DQN (SB3 defaults)" in report and "4/4 models" in report
    for figure in ("cartpole_v1.png", "noisy_cartpole_noise.png", "noisy_cartpole_curves.png", "nonmarkov.png", "hexapod.png"):
        assert (tmp_path / figure).read_bytes()[:4] == b"\x89PNG"
    cartpole = [r["result"] for r in records if r["key"]["domain"] == CARTPOLE]
    assert all(len(r["curve"]) == deep_ctrace.CURVE_BINS and len(r["greedy_returns"]) == 2 for r in cartpole)
    nonmarkov = [r["result"] for r in records if r["key"]["domain"] == NONMARKOV]
    assert all(len(r["greedy_policy"]) == 4 and len(r["curve"]) == 1 for r in nonmarkov)
    assert deep_ctrace.run("quick", tmp_path, serial) == records  # resumed: nothing rerun
    (tmp_path / "report.md").unlink()
    deep_ctrace.main(["--scale", "quick", "--out", str(tmp_path), "--report-only", "--no-progress"])  # records alone
    assert (tmp_path / "report.md").read_text() == report


def test_binned_curve_means_the_episodes_ending_in_each_bin():
    assert deep_ctrace.binned_curve([2, 3, 5, 10], [2.0, 3.0, 5.0, 10.0], steps=20, bins=4) == [2.5, 5.0, None, 10.0]


def test_level_zero_runs_once():
    cells = deep_ctrace.noise_settings((0.0, 0.04))
    assert cells == [{"noise_model": "proportional", "noise_level": 0.0}, {"noise_model": "proportional", "noise_level": 0.04},
                     {"noise_model": "normalised", "noise_level": 0.04}]


def test_paper_grid_runs_the_must_show_first_and_fits_its_keys():
    keys = deep_ctrace.make_keys("paper")
    assert {k["domain"] for k in keys[:40]} == {CARTPOLE} and len({json.dumps(k, sort_keys=True) for k in keys}) == len(keys)


def test_each_block_runs_seed_by_seed():
    """A sweep stopped at its budget leaves every noisy cell and learner with the same seeds."""
    noisy = [k for k in deep_ctrace.make_keys("paper") if k["domain"] == NOISY_CARTPOLE]
    cells = len(deep_ctrace.noise_settings(deep_ctrace.NOISE_LEVELS)) * len(deep_ctrace.MAIN)
    assert [k["seed"] for k in noisy] == sorted(k["seed"] for k in noisy)
    first = {(k["algorithm"], k["settings"]["hyper"], json.dumps(k["settings"]["env"])) for k in noisy[:cells]}
    assert len(first) == cells == 20 and {k["seed"] for k in noisy[:cells]} == {0}


def test_pooled_noise_rows_pair_cells_and_seeds():
    """Hand-made records: DQN loses 300 of its noiseless 500 in every noisy run, CTraceDQN 100 of
    its 500; the row pairs the 2 noisy cells x 2 seeds and says so."""
    from benchmarks.deep_ctrace_report import pooled_noise_rows

    def record(algorithm, level, model, seed, greedy):
        env = {"noise_model": model, "noise_level": level}
        key = {"algorithm": algorithm, "domain": NOISY_CARTPOLE, "seed": seed,
               "settings": {"steps": 10, "hyper": "zoo", "kwargs": {}, "env": env}}
        return {"key": key, "result": {"greedy_mean": greedy, "online_mean": greedy / 2}}

    records = []
    for seed in (0, 1):
        for algorithm, noisy in (("dqn", 200.0 + seed), ("ctrace_dqn", 400.0 - seed)):
            records.append(record(algorithm, 0.0, "proportional", seed, 500.0))
            records += [record(algorithm, 0.08, model, seed, noisy) for model in ("proportional", "normalised")]
    (row,) = pooled_noise_rows(records, digits=1)
    assert row[:2] == ["CTraceDQN (rl-zoo3 CartPole) − DQN (rl-zoo3 CartPole)", 4]
    assert row[2].startswith("+199.0 ± ") and row[3].startswith("+99.5 ± ") and row[4].startswith("-199.0 ± ")
    assert row[5].startswith("299.5 ± ") and row[6].startswith("100.5 ± ")
